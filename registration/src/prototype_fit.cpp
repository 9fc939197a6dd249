#include "varen/registration/prototype_fit.h"

#include "varen/model/error.h"
#include "varen/model/joint_dependencies.h"
#include "varen/model/stopwatch.h"
#include "varen/registration/rigid_alignment.h"

#include "fit_stages.h"

namespace varen::registration {

FitResult fit_prototype(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                        const Schedule& schedule, const FitOptions& options, const model::Params* initial) {
  const model::Stopwatch started;
  if (scan.empty()) throw Error("fit: the scan has no points");
  check_landmarks(model, landmarks);
  model::Params start = initial ? *initial : model::Params::zero(model);
  if (options.rigid_initialisation)
    start =
        landmarks.size() >= 3 ? align_to_landmarks(model, start, landmarks) : align_principal_axes(model, start, scan);
  const ScanIndex index(scan.points, scan.has_normals() ? scan.normals : Eigen::MatrixX3d());
  const FitContext fit{model,
                       scan,
                       index,
                       landmarks,
                       schedule,
                       options,
                       Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3),
                       false,
                       model::vertex_joint_dependencies(model, options.correctives)};
  return run_stages(fit, start, started);
}

}  // namespace varen::registration
