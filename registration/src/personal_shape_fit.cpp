#include "varen/registration/personal_shape_fit.h"

#include "varen/model/personal_shape.h"

namespace varen::registration {

PersonalShapeResult fit_personal_shape(const model::BodyModel& model, const model::Params& params,
                                       const model::PointCloud& scan, const RefineOptions& options) {
  PersonalShapeResult result;
  result.refinement = refine_registration(model, params, scan, options);
  result.displacements = model::rest_displacements(model, params, result.refinement.vertices, options.correctives);
  return result;
}

}  // namespace varen::registration
