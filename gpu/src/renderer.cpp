#include "gpu/voxel_map.hpp"
