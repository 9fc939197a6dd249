#pragma once
// Rigid placements of the model on a scan: only global_orient and transl change. They start the
// prototype fit (prototype_fit.h) and a sequence's first or slipped frame (tracking.h).
// Units: metres and radians, in the scan's frame.

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"
#include "varen/registration/landmarks.h"

namespace varen::registration {

// The rigid motion taking the model's landmark vertices (posed by `params`) onto `landmarks`
// (Umeyama, no scale), applied to global_orient and transl. Throws varen::Error with fewer than 3.
model::Params align_to_landmarks(const model::BodyModel& model, const model::Params& params,
                                 const Landmarks& landmarks);

// Coarse rigid alignment without landmarks: the model's principal axes onto the scan's, trying
// the four proper rotations that flip the body axis and the second axis (so both rolls of the
// body), each refined by rigid ICP (trimmed closest pairs both ways, Umeyama without scale);
// keeps the one whose symmetric mean distance (each distance capped at 10 cm) is smallest.
model::Params align_principal_axes(const model::BodyModel& model, const model::Params& params,
                                   const model::PointCloud& scan);

// A rigid placement of `params` on `scan` when its current one cannot be trusted (the first frame
// of a sequence, a frame that slipped): align_to_landmarks with >= 3 landmarks, else the best of
// the principal-axes candidates and `params` as it is, each refined by rigid ICP.
model::Params place_rigidly(const model::BodyModel& model, const model::Params& params, const model::PointCloud& scan,
                            const Landmarks& landmarks);

}  // namespace varen::registration
