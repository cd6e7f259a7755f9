thermomap_add_shader_library(thermomap_shaders
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
  SHADERS
    project_depth_int64.comp
    project_depth_min32.comp
    project_depth_index32.comp
    image_stats_partial_subgroup.comp
    image_stats_partial_shared.comp
    image_stats_merge.comp
    test_fill_index.comp
    test_scale.comp)
