#version 460
// Fusion stage 1 (fusion_radiometric.glsl); with kMoments, the group's partial by a shared-memory tree.
#extension GL_GOOGLE_include_directive : require
#include "fusion_radiometric.glsl"
