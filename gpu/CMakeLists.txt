thermomap_add_library(thermomap_gpu
  SOURCES
    src/error.cpp
    src/device_info.cpp
    src/context.cpp
    src/buffer.cpp
    src/kernel.cpp
    src/stream.cpp
    src/indirect.cpp
    src/gpu_types.cpp
    src/depth_projector.cpp
    src/image_stats.cpp
    src/thermal_deblur.cpp
    src/thermal_fusion.cpp
    src/voxel_map.cpp
    src/voxel_store.cpp
    src/colouriser.cpp
    src/renderer.cpp
  PUBLIC_DEPS thermomap_core glm::glm
  PRIVATE_DEPS thermomap_shaders Vulkan::Vulkan)
# Vulkan's C structs are initialised as `VkFoo info{VK_STRUCTURE_TYPE_FOO}`: the remaining
# members are value-initialised (zero) on purpose.
target_compile_options(thermomap_gpu PRIVATE -Wno-missing-field-initializers)
