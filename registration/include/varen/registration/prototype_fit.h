#pragma once
// The prototype fit (paper section 3.1): shape and pose of the model to one scan.
// Units: metres and radians, in the scan's frame.

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/model_fit.h"
#include "varen/registration/schedule.h"

namespace varen::registration {

// Prototype fit of shape and pose from `initial` (usually Params::zero): rigid initialisation
// (FitOptions::rigid_initialisation: align_to_landmarks with >= 3 landmarks, else
// align_principal_axes), then the stages. The pose prior pulls towards zero. Throws varen::Error
// when the scan is empty or a landmark name is not one of the model's.
FitResult fit_prototype(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                        const Schedule& schedule, const FitOptions& options = {},
                        const model::Params* initial = nullptr);

}  // namespace varen::registration
