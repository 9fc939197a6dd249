#pragma once
// A small articulated horse for the capture simulator's tests and benchmarks: the VAREN joint
// names and tree with joint positions like the default horse's recipe, one capsule per bone,
// rigid skinning (each capsule follows the bone's parent joint), parts keyed by joint name,
// a 4-dimensional smooth shape space and the seven VAREN landmarks. Model frame: x forward,
// y up, z to the horse's right.

#include "varen/model/body_model.h"

namespace varen::testing {

// `segments` vertices around each capsule: 16 gives about 14k vertices (the size of VAREN).
model::BodyModel make_capsule_horse_model(int segments = 16);

}  // namespace varen::testing
