#include "varen/tools/builder/horse_muscles.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <set>
#include <tuple>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/tools/builder/bone_scaling.h"
#include "varen/tools/geometry/ray_caster.h"
#include "varen/tools/geometry/scene_mesh.h"

namespace varen::tools {
namespace {

const std::string kKey = "muscles";

struct Seed {
  int joint = 0;
  double along = 0.5;
  Eigen::Vector3d direction;  // Model frame.
};

struct Region {
  std::string name;
  std::vector<Seed> seeds;
  std::set<int> allowed_parts;  // Joint indices whose parts the muscle may claim: its seeds' parts and the extras.
};

// L <-> R for joint names of a pair ("LFLeg1" <-> "RFLeg1"); other names unchanged.
std::string mirrored_name(const model::BodyModel& rig, const std::string& name) {
  if (name.size() < 2 || (name[0] != 'L' && name[0] != 'R')) return name;
  const std::string other = std::string(1, name[0] == 'L' ? 'R' : 'L') + name.substr(1);
  for (const std::string& joint : rig.joint_names) {
    if (joint == other) return other;
  }
  return name;
}

// +1 when the rig's left joints have larger z than their right twins, -1 otherwise.
double left_side_sign(const model::BodyModel& rig, const Eigen::MatrixX3d& joints) {
  double sum = 0.0;
  for (int j = 0; j < rig.num_joints(); ++j) {
    const std::string& name = rig.joint_names[j];
    if (name.size() < 2 || name[0] != 'L') continue;
    const std::string twin = mirrored_name(rig, name);
    if (twin != name) sum += joints(j, 2) - joints(rig.joint_index(twin), 2);
  }
  return sum < 0.0 ? -1.0 : 1.0;
}

int joint_at(const model::BodyModel& rig, const std::string& name, const std::string& path, const std::string& source) {
  try {
    return rig.joint_index(name);
  } catch (const Error& error) {
    throw key_error(source, path, error.what());
  }
}

// The recipe's regions against the rig: joint names to indices, a paired region into its left and
// right muscles, seed directions into the model frame.
std::vector<Region> resolve_regions(const model::BodyModel& rig, const std::vector<MuscleRegionRecipe>& recipes,
                                    double left_sign, const std::string& source) {
  std::vector<Region> out;
  for (size_t r = 0; r < recipes.size(); ++r) {
    const MuscleRegionRecipe& recipe = recipes[r];
    const std::string at = kKey + ".regions[" + std::to_string(r) + "]";
    for (int side = 0; side < (recipe.paired ? 2 : 1); ++side) {
      const bool right = side == 1;
      Region region;
      region.name = recipe.paired ? recipe.name + (right ? "_right" : "_left") : recipe.name;
      for (size_t s = 0; s < recipe.seeds.size(); ++s) {
        const MuscleSeedRecipe& seed_recipe = recipe.seeds[s];
        const std::string joint_key = at + ".seeds[" + std::to_string(s) + "][0]";
        Seed seed;
        seed.joint =
            joint_at(rig, right ? mirrored_name(rig, seed_recipe.joint) : seed_recipe.joint, joint_key, source);
        seed.along = seed_recipe.along;
        const Eigen::Vector3d& d = seed_recipe.direction;
        const double lateral = (right ? -1.0 : 1.0) * left_sign * d(2);
        seed.direction = Eigen::Vector3d(d(0), d(1), lateral);
        seed.direction.normalize();
        region.seeds.push_back(seed);
      }
      for (const std::string& part : recipe.parts) {
        region.allowed_parts.insert(joint_at(rig, right ? mirrored_name(rig, part) : part, at + ".parts", source));
      }
      out.push_back(region);
    }
  }
  return out;
}

struct Adjacency {
  std::vector<std::vector<std::pair<int, double>>> neighbours;  // (vertex, edge length)
};

Adjacency mesh_adjacency(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  std::set<std::pair<int, int>> edges;
  for (int f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = faces(f, k), b = faces(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  Adjacency adjacency;
  adjacency.neighbours.resize(vertices.rows());
  for (const auto& [a, b] : edges) {
    const double length = (vertices.row(a) - vertices.row(b)).norm();
    adjacency.neighbours[a].push_back({b, length});
    adjacency.neighbours[b].push_back({a, length});
  }
  return adjacency;
}

// Multi-source Dijkstra: every source carries a label; a label spreads only to vertices that
// `allowed(label, vertex)` accepts. Returns the label of each vertex (-1 unreached) and its distance.
void grow_labels(const Adjacency& adjacency, const std::vector<std::pair<int, int>>& sources,
                 const std::function<bool(int, int)>& allowed, Eigen::VectorXi& labels, Eigen::VectorXd& distance) {
  const int V = static_cast<int>(adjacency.neighbours.size());
  labels = Eigen::VectorXi::Constant(V, -1);
  distance = Eigen::VectorXd::Constant(V, std::numeric_limits<double>::infinity());
  using Entry = std::tuple<double, int, int>;  // distance, label, vertex: ties broken by label, then vertex
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (const auto& [vertex, label] : sources) queue.push({0.0, label, vertex});
  while (!queue.empty()) {
    const auto [d, label, v] = queue.top();
    queue.pop();
    if (labels(v) >= 0) continue;
    labels(v) = label;
    distance(v) = d;
    for (const auto& [w, length] : adjacency.neighbours[v]) {
      if (labels(w) < 0 && allowed(label, w)) queue.push({d + length, label, w});
    }
  }
}

Eigen::MatrixX3d vertex_normals(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(vertices.rows(), 3);
  for (int f = 0; f < faces.rows(); ++f) {
    const Eigen::RowVector3d n = (vertices.row(faces(f, 1)) - vertices.row(faces(f, 0)))
                                     .cross(vertices.row(faces(f, 2)) - vertices.row(faces(f, 0)));
    for (int k = 0; k < 3; ++k) normals.row(faces(f, k)) += n;
  }
  for (int v = 0; v < normals.rows(); ++v) {
    const double length = normals.row(v).norm();
    if (length > 0.0) normals.row(v) /= length;
  }
  return normals;
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Falloff of region `label` over `list`: smoothstep of the border distance over falloff_width,
// then Jacobi averaging with the border held at 0 (vertices outside the region count as 0), which
// rounds the ridges a distance field has; rescaled so its peak is the unsmoothed one. A region
// narrower than twice the width never reaches 1: stretching its ramp to full strength would make
// it rise from 0 to the peak across an edge or two, a step where it meets its neighbours.
Eigen::VectorXd region_falloff(const Adjacency& adjacency, const Eigen::VectorXi& labels,
                               const Eigen::VectorXd& border_distance, int label, const std::vector<int>& list,
                               double falloff_width, int iterations) {
  const double width = falloff_width;
  std::map<int, int> row;
  for (size_t r = 0; r < list.size(); ++r) row[list[r]] = static_cast<int>(r);
  Eigen::VectorXd falloff(list.size());
  for (size_t r = 0; r < list.size(); ++r) falloff(r) = smoothstep(border_distance(list[r]) / width);
  for (int iteration = 0; iteration < iterations; ++iteration) {
    Eigen::VectorXd next = falloff;
    for (size_t r = 0; r < list.size(); ++r) {
      if (falloff(r) == 0.0) continue;  // the border stays at zero
      double sum = 0.0;
      for (const auto& neighbour : adjacency.neighbours[list[r]]) {
        const int w = neighbour.first;
        if (labels(w) == label && row.count(w)) sum += falloff(row[w]);
      }
      next(r) = 0.5 * falloff(r) + 0.5 * sum / adjacency.neighbours[list[r]].size();
    }
    falloff = next;
  }
  double unsmoothed_peak = 0.0;
  for (int v : list) unsmoothed_peak = std::max(unsmoothed_peak, smoothstep(border_distance(v) / width));
  const double peak = falloff.maxCoeff();
  if (peak > 0.0) falloff *= unsmoothed_peak / peak;
  return falloff;
}

}  // namespace

void add_horse_muscles(model::BodyModel& rig, const nlohmann::json& recipe, HorseMusclesReport* report,
                       const std::string& source) {
  add_horse_muscles(rig, parse_horse_muscle_recipe(model::JsonField(recipe, source)[kKey].value(), source), report,
                    source);
}

void add_horse_muscles(model::BodyModel& rig, const HorseMuscleRecipe& recipe, HorseMusclesReport* report,
                       const std::string& source) {
  const int V = rig.num_vertices(), J = rig.num_joints();
  const Eigen::MatrixX3d joints = rig.J_regressor * rig.v_template;
  const double amplitude = recipe.amplitude_at_45_degrees;
  const double falloff_width = recipe.falloff_width;
  const double influence_radius = recipe.influence_radius;
  const double max_total_influence = recipe.max_total_influence;
  const int smoothing_iterations = recipe.falloff_smoothing_iterations;

  // Part (joint index) of every vertex, from rig.parts.
  Eigen::VectorXi part_of = Eigen::VectorXi::Constant(V, -1);
  for (const auto& [name, ids] : rig.parts) {
    const int joint = joint_at(rig, name, "parts", "rig");
    for (int v : ids) part_of(v) = joint;
  }
  std::vector<bool> muscle_part(J, false);
  for (const std::string& name : recipe.parts) muscle_part[joint_at(rig, name, kKey + ".parts", source)] = true;
  std::vector<Region> regions = resolve_regions(rig, recipe.regions, left_side_sign(rig, joints), source);
  const int M = static_cast<int>(regions.size());

  // Seeds: where the ray from the bone point leaves the skin (the first hit on the closed mesh),
  // snapped to the nearest corner of the face it meets. A seed lies in that vertex's part, so the
  // recipe names a bone and a direction, not which part the skin there happens to belong to.
  const std::vector<Eigen::Matrix3d> frames = bone_frames(rig, joints);
  const std::vector<int> main = main_children(rig.parents);
  std::vector<std::vector<int>> part_vertices(J);
  for (int v = 0; v < V; ++v) {
    if (part_of(v) >= 0) part_vertices[part_of(v)].push_back(v);
  }
  SceneMesh skin;
  append_to_scene(skin, rig.v_template, rig.faces, PointLabel::Horse);
  const RayCaster caster(skin);
  auto in_muscle_part = [&](int v) { return part_of(v) >= 0 && muscle_part[part_of(v)]; };
  std::vector<std::pair<int, int>> sources;
  std::vector<std::string> misses;  // Every bad seed, reported together: one recipe edit fixes them all.
  for (int m = 0; m < M; ++m) {
    for (const Seed& seed : regions[m].seeds) {
      const Eigen::Vector3d start = joints.row(seed.joint).transpose();
      Eigen::Vector3d end;
      if (main[seed.joint] >= 0) {
        end = joints.row(main[seed.joint]).transpose();
      } else {  // Leaves and ties: as far along the bone as the part reaches.
        double reach = 0.0;
        for (int v : part_vertices[seed.joint]) {
          reach = std::max(reach, (rig.v_template.row(v).transpose() - start).dot(frames[seed.joint].col(0)));
        }
        end = start + reach * frames[seed.joint].col(0);
      }
      const Eigen::Vector3d origin = start + seed.along * (end - start);
      const std::string where = "muscle '" + regions[m].name + "': the seed ray from joint '" +
                                rig.joint_names[seed.joint] + "' at " + std::to_string(seed.along) + " along its bone";
      const std::optional<RayHit> hit = caster.first_hit(origin, seed.direction);
      if (!hit || hit->horse_face < 0) {
        misses.push_back(where + " meets no skin");
        continue;
      }
      const Eigen::Vector3d point = origin + hit->distance * seed.direction;
      int best = -1;
      for (int k = 0; k < 3; ++k) {
        const int v = rig.faces(hit->horse_face, k);
        if (best < 0 || (rig.v_template.row(v).transpose() - point).squaredNorm() <
                            (rig.v_template.row(best).transpose() - point).squaredNorm()) {
          best = v;
        }
      }
      if (!in_muscle_part(best)) {
        misses.push_back(where + " meets the skin in part '" +
                         (part_of(best) >= 0 ? rig.joint_names[part_of(best)] : std::string("none")) +
                         "', which is not in muscles.parts");
        continue;
      }
      regions[m].allowed_parts.insert(part_of(best));
      sources.push_back({best, m});
    }
  }
  if (!misses.empty()) {
    std::string message;
    for (const std::string& miss : misses) message += (message.empty() ? "" : "; ") + miss;
    throw key_error(source, kKey + ".regions", message);
  }

  // Regions: restricted growth, then unclaimed muscle-part vertices join their nearest region.
  const Adjacency adjacency = mesh_adjacency(rig.v_template, rig.faces);
  Eigen::VectorXi labels;
  Eigen::VectorXd distance;
  grow_labels(
      adjacency, sources,
      [&](int m, int v) { return in_muscle_part(v) && regions[m].allowed_parts.count(part_of(v)) > 0; }, labels,
      distance);
  std::vector<std::pair<int, int>> claimed;
  for (int v = 0; v < V; ++v) {
    if (labels(v) >= 0) claimed.push_back({v, labels(v)});
  }
  grow_labels(
      adjacency, claimed, [&](int, int v) { return in_muscle_part(v); }, labels, distance);

  // Falloff from each region's border (vertices with a neighbour of another label).
  std::vector<std::pair<int, int>> border;
  for (int v = 0; v < V; ++v) {
    if (labels(v) < 0) continue;
    for (const auto& [w, length] : adjacency.neighbours[v]) {
      if (labels(w) != labels(v)) {
        border.push_back({v, labels(v)});
        break;
      }
    }
  }
  Eigen::VectorXi same_labels;
  Eigen::VectorXd border_distance;
  grow_labels(
      adjacency, border, [&](int m, int v) { return labels(v) == m; }, same_labels, border_distance);

  std::vector<std::vector<int>> lists(M);
  for (int v = 0; v < V; ++v) {
    if (labels(v) >= 0 && in_muscle_part(v)) lists[labels(v)].push_back(v);
  }
  const Eigen::MatrixX3d normals = vertex_normals(rig.v_template, rig.faces);
  const int P = 4 * (J - 1) + 2;
  model::MuscleDeformer deformer;
  deformer.A = Eigen::MatrixXd::Zero(M, P);
  deformer.W_m = Eigen::MatrixXd::Zero(M, P);
  deformer.vertex_lists = lists;
  deformer.decoders.resize(M);
  const double gain = amplitude / std::sin(M_PI / 8.0);
  for (int m = 0; m < M; ++m) {
    const std::vector<int>& list = lists[m];
    if (list.empty()) throw key_error(source, kKey + ".regions", "muscle '" + regions[m].name + "' has no vertices");
    const Eigen::VectorXd falloff =
        region_falloff(adjacency, labels, border_distance, m, list, falloff_width, smoothing_iterations);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), mean_normal = Eigen::Vector3d::Zero();
    std::set<int> parts;
    for (size_t r = 0; r < list.size(); ++r) {
      centroid += rig.v_template.row(list[r]).transpose();
      mean_normal += falloff(r) * normals.row(list[r]).transpose();
      parts.insert(part_of(list[r]));
    }
    centroid /= static_cast<double>(list.size());
    if (mean_normal.norm() > 0.0) mean_normal.normalize();

    // Joints that flex around the muscle: its parts, their parents and their children.
    std::set<int> neighbourhood;
    for (int part : parts) {
      neighbourhood.insert(part);
      if (rig.parents[part] >= 0) neighbourhood.insert(rig.parents[part]);
      for (int c = part + 1; c < J; ++c) {
        if (rig.parents[c] == part) neighbourhood.insert(c);
      }
    }
    neighbourhood.erase(0);  // the root's rotation is global_orient, not a feature
    std::map<int, double> influence;
    double strongest = 0.0, total = 0.0;
    for (int k : neighbourhood) {
      influence[k] = std::exp(-std::pow((centroid - joints.row(k).transpose()).norm() / influence_radius, 2));
      strongest = std::max(strongest, influence[k]);
    }
    for (auto& entry : influence) total += (entry.second /= strongest);
    const double cap = std::min(1.0, max_total_influence / total);
    Eigen::MatrixXd decoder = Eigen::MatrixXd::Zero(3 * list.size(), P);
    for (int k : neighbourhood) {
      const int column = 4 * (k - 1);
      deformer.A.block(m, column, 1, 4).setOnes();
      deformer.W_m.block(m, column + 1, 1, 3).setConstant(cap * influence[k]);
      const Eigen::Vector3d bone = frames[k].col(0);
      for (int a = 0; a < 3; ++a) {
        const double response = mean_normal.dot(Eigen::Vector3d::Unit(a).cross(bone));
        for (size_t r = 0; r < list.size(); ++r) {
          decoder.block<3, 1>(3 * r, column + 1 + a) = gain * falloff(r) * response * normals.row(list[r]).transpose();
        }
      }
    }
    deformer.decoders[m] = std::move(decoder);
  }

  rig.muscle_labels = labels;
  rig.muscles = std::move(deformer);
  if (report) {
    report->muscle_names.clear();
    for (const Region& region : regions) report->muscle_names.push_back(region.name);
    report->labelled_vertices = static_cast<int>((labels.array() >= 0).count());
    report->muscle_vertices = 0;
    for (const auto& list : lists) report->muscle_vertices += static_cast<int>(list.size());
  }
}

}  // namespace varen::tools
