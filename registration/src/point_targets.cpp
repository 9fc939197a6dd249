#include "varen/registration/point_targets.h"

#include <algorithm>
#include <iterator>
#include <map>
#include <string>

#include "varen/model/error.h"

namespace varen::registration {

PointTarget PointTarget::vertex(int id, const Eigen::Vector3d& target, double scale) {
  PointTarget t;
  t.corners = Eigen::Vector3i::Constant(id);
  t.target = target;
  t.scale = scale;
  return t;
}

namespace {

// Merging slack of group_point_targets, in joints (1 and 3 measured slower than 2 on the
// tracking bench: fewer blocks against more zero columns).
constexpr size_t kExtraJoints = 2;

}  // namespace

std::vector<PointTargetGroup> group_point_targets(const model::BodyModel& model,
                                                  const std::vector<std::vector<int>>& dependencies,
                                                  std::vector<PointTarget> targets, int max_targets) {
  if (max_targets <= 0) throw Error("group_point_targets: max_targets must be positive");
  if (dependencies.size() != static_cast<size_t>(model.num_vertices()))
    throw Error("group_point_targets: " + std::to_string(dependencies.size()) + " dependency lists for a model of " +
                std::to_string(model.num_vertices()) + " vertices");
  std::map<std::vector<int>, std::vector<size_t>> by_joints;
  std::vector<int> joints;
  for (size_t t = 0; t < targets.size(); ++t) {
    joints.clear();
    for (int k = 0; k < 3; ++k) {
      const std::vector<int>& of_corner = dependencies.at(static_cast<size_t>(targets[t].corners[k]));
      joints.insert(joints.end(), of_corner.begin(), of_corner.end());
    }
    std::sort(joints.begin(), joints.end());
    joints.erase(std::unique(joints.begin(), joints.end()), joints.end());
    by_joints[joints].push_back(t);
  }
  // Few large blocks: each block pays the skeleton and the muscle lookups once per Evaluate. So,
  // largest sets first, a set joins the bin whose union with it has the fewest joints beyond the
  // smaller of the two, when that is at most kExtraJoints (a few zero columns in the Jacobian).
  struct Bin {
    std::vector<int> joints;
    std::vector<size_t> members;
  };
  std::vector<std::pair<std::vector<int>, std::vector<size_t>>> sets(by_joints.begin(), by_joints.end());
  std::stable_sort(sets.begin(), sets.end(),
                   [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
  std::vector<Bin> bins;
  std::vector<int> merged;
  for (auto& [joints_of_set, members] : sets) {
    Bin* best = nullptr;
    size_t best_extra = kExtraJoints + 1;
    for (Bin& bin : bins) {
      merged.clear();
      std::set_union(bin.joints.begin(), bin.joints.end(), joints_of_set.begin(), joints_of_set.end(),
                     std::back_inserter(merged));
      const size_t extra = merged.size() - std::min(bin.joints.size(), joints_of_set.size());
      if (extra < best_extra) best = &bin, best_extra = extra;
    }
    if (!best) {
      bins.push_back({joints_of_set, {}});
      best = &bins.back();
    }
    merged.clear();
    std::set_union(best->joints.begin(), best->joints.end(), joints_of_set.begin(), joints_of_set.end(),
                   std::back_inserter(merged));
    best->joints = merged;
    best->members.insert(best->members.end(), members.begin(), members.end());
  }
  std::vector<PointTargetGroup> groups;
  for (Bin& bin : bins) {
    std::sort(bin.members.begin(), bin.members.end());
    std::vector<int> blocks = {0, 1};  // global_orient, transl.
    for (int k : bin.joints)
      if (k > 0) blocks.push_back(1 + k);
    if (model.num_betas() > 0) blocks.push_back(model.num_joints() + 1);
    for (size_t first = 0; first < bin.members.size(); first += static_cast<size_t>(max_targets)) {
      PointTargetGroup group;
      group.blocks = blocks;
      const size_t last = std::min(bin.members.size(), first + static_cast<size_t>(max_targets));
      for (size_t m = first; m < last; ++m) group.targets.push_back(std::move(targets[bin.members[m]]));
      groups.push_back(std::move(group));
    }
  }
  return groups;
}

}  // namespace varen::registration
