#include "varen/registration/fit_acceptance.h"

#include <cmath>
#include <cstdio>

namespace varen::registration {
namespace {

bool params_finite(const model::Params& params) {
  return params.betas.allFinite() && params.global_orient.allFinite() && params.transl.allFinite() &&
         params.body_pose.allFinite();
}

// "<what> <value> mm<relation> acceptance.<key> <bound> (<source>)".
std::string beyond(const std::string& what, double value, const char* relation, const char* key, double bound,
                   const std::string& source) {
  char text[160];
  std::snprintf(text, sizeof text, " %.1f mm%s acceptance.%s %g (", value, relation, key, bound);
  return what + text + source + ")";
}

}  // namespace

std::string fit_rejection(const FitResult& result, const FitAcceptance& acceptance, const std::string& source) {
  const double scan_to_mesh = result.metrics.scan_to_mesh.mean;
  if (!params_finite(result.params) || !std::isfinite(scan_to_mesh) || !std::isfinite(result.metrics.mesh_to_scan.mean))
    return "the fit produced non-finite parameters or distances";
  if (scan_to_mesh > acceptance.max_scan_to_mesh_mm)
    return beyond("mean scan-to-mesh distance", scan_to_mesh, " exceeds", "max_scan_to_mesh_mm",
                  acceptance.max_scan_to_mesh_mm, source);
  const std::string* farthest = nullptr;
  double largest = 0.0;
  for (const auto& [name, distance] : result.metrics.landmark_distance_mm) {
    if (!std::isfinite(distance)) return "landmark '" + name + "' ends at a non-finite position";
    if (distance > largest) {
      largest = distance;
      farthest = &name;
    }
  }
  if (farthest && largest > acceptance.max_landmark_distance_mm)
    return beyond("landmark '" + *farthest + "' ends", largest, " from its annotation, beyond",
                  "max_landmark_distance_mm", acceptance.max_landmark_distance_mm, source);
  return "";
}

}  // namespace varen::registration
