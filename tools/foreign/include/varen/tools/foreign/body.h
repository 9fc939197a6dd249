#pragma once
// The skin of a foreign horse as an implicit surface: its own primitives laid along its own
// skeleton (foreign_skeleton.h) and sized from its anatomy, in metres, in the skeleton's frame.
// The primitives are tapered elliptical segments and ellipsoids blended smoothly, clipped by the
// ground so the soles are flat; the layout and proportions are the foreign anatomy's, not the
// default model's recipe.

#include <vector>

#include "varen/tools/builder/implicit_body.h"
#include "varen/tools/foreign/anatomy.h"
#include "varen/tools/foreign/skeleton.h"

namespace varen::tools {

// The skin primitives, in an order where every blended primitive follows what it blends into.
std::vector<SkinPrimitive> foreign_skin_primitives(const ForeignAnatomy& anatomy, const ForeignSkeleton& skeleton);

// The implicit body of those primitives with the ground clip (blend radius in metres).
ImplicitBody foreign_implicit_body(const ForeignAnatomy& anatomy, const ForeignSkeleton& skeleton,
                                   double ground_blend = 0.01);

}  // namespace varen::tools
