#pragma once
#include "drivers/yaml_section.hpp"  // moved to the public headers (the pipeline YAML uses it too)
