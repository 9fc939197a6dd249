#include "varen/cleaning/handler_removal.h"

#include <pcl/kdtree/kdtree_flann.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

#include "pcl_bridge.h"
#include "varen/model/error.h"
#include "varen/model/parallel_for.h"
#include "varen/model/stopwatch.h"
#include "voxel_grid.h"

namespace varen::cleaning {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Edge {
  int to;
  double length;
};

// What each analysis voxel is.
enum class Role : char { Horse, Body, Free };

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(static_cast<std::size_t>(n)) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int x) {
    while (parent_[static_cast<std::size_t>(x)] != x) {
      parent_[static_cast<std::size_t>(x)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(x)])];
      x = parent_[static_cast<std::size_t>(x)];
    }
    return x;
  }
  void join(int a, int b) { parent_[static_cast<std::size_t>(find(a))] = find(b); }

 private:
  std::vector<int> parent_;
};

// Labels the connected components of the voxels with include[v], linked by `adjacency`.
// Returns the label of each voxel (-1 where not included) and sets `count`.
std::vector<int> components(const std::vector<std::vector<Edge>>& adjacency, const std::vector<char>& include,
                            int& count) {
  const int n = static_cast<int>(adjacency.size());
  UnionFind sets(n);
  for (int v = 0; v < n; ++v) {
    if (!include[static_cast<std::size_t>(v)]) continue;
    for (const Edge& e : adjacency[static_cast<std::size_t>(v)])
      if (include[static_cast<std::size_t>(e.to)]) sets.join(v, e.to);
  }
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  std::vector<int> root_label(static_cast<std::size_t>(n), -1);
  count = 0;
  for (int v = 0; v < n; ++v) {
    if (!include[static_cast<std::size_t>(v)]) continue;
    const int r = sets.find(v);
    if (root_label[static_cast<std::size_t>(r)] < 0) root_label[static_cast<std::size_t>(r)] = count++;
    label[static_cast<std::size_t>(v)] = root_label[static_cast<std::size_t>(r)];
  }
  return label;
}

// Shortest path lengths through Free voxels from the voxels with role `source`: a Free voxel
// adjacent to a source starts at the length of that edge.
std::vector<double> distances_from(const std::vector<std::vector<Edge>>& adjacency, const std::vector<Role>& role,
                                   Role source) {
  const std::size_t n = adjacency.size();
  std::vector<double> distance(n, kInfinity);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (std::size_t v = 0; v < n; ++v) {
    if (role[v] != Role::Free) continue;
    for (const Edge& e : adjacency[v])
      if (role[static_cast<std::size_t>(e.to)] == source && e.length < distance[v]) distance[v] = e.length;
    if (distance[v] < kInfinity) queue.emplace(distance[v], static_cast<int>(v));
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[static_cast<std::size_t>(v)]) continue;
    for (const Edge& e : adjacency[static_cast<std::size_t>(v)]) {
      const std::size_t w = static_cast<std::size_t>(e.to);
      if (role[w] != Role::Free) continue;
      const double candidate = d + e.length;
      if (candidate < distance[w]) {
        distance[w] = candidate;
        queue.emplace(candidate, e.to);
      }
    }
  }
  return distance;
}

// Line through `points`: centroid, unit axis, and the median distance of the points to it.
struct Cylinder {
  Eigen::Vector3d centre;
  Eigen::Vector3d axis;
  double radius = 0.0;
};

Cylinder fit_cylinder(const std::vector<Eigen::Vector3d>& points) {
  Cylinder c;
  c.centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) c.centre += p;
  c.centre /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) covariance += (p - c.centre) * (p - c.centre).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  c.axis = solver.eigenvectors().col(2).normalized();
  std::vector<double> radial;
  radial.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - c.centre;
    radial.push_back((d - d.dot(c.axis) * c.axis).norm());
  }
  // The scanner sees one side of a rope, so the axis through the points' centroid is off the
  // rope's own axis towards the pods; the median radial distance then underestimates the
  // radius. The 90th percentile spans the visible half-tube from side to side.
  const auto high = radial.begin() + static_cast<std::ptrdiff_t>((radial.size() * 9) / 10);
  std::nth_element(radial.begin(), high, radial.end());
  c.radius = *high;
  return c;
}

// Where a sagging rope meets the head its last centimetres bend away from the fitted stub
// axis: rounds of growth from the removed rope points take the `candidates` (points near the
// bridge's end) within `stub_growth_radius` of the points removed in the round before. Few rounds
// of a radius below the rope's diameter follow the rope but stop within centimetres on the head.
void grow_stub(const model::PointCloud& cluster, const HandlerOptions& options, const std::vector<int>& candidates,
               std::vector<Eigen::Vector3d> frontier, std::vector<char>& point_removed, int& removed) {
  const double radius2 = options.stub_growth_radius * options.stub_growth_radius;
  for (int round = 0; round < options.stub_growth_rounds && !frontier.empty(); ++round) {
    std::vector<Eigen::Vector3d> next;
    for (int i : candidates) {
      if (point_removed[static_cast<std::size_t>(i)]) continue;
      const Eigen::Vector3d p = cluster.points.row(i).transpose();
      for (const Eigen::Vector3d& q : frontier) {
        if ((p - q).squaredNorm() > radius2) continue;
        point_removed[static_cast<std::size_t>(i)] = 1;
        ++removed;
        next.push_back(p);
        break;
      }
    }
    frontier = std::move(next);
  }
}

// Per group: 1 when it touches neither the horse nor a body and no voxel of it comes within
// `max_gap` of a horse voxel. Such a group is a whole piece of the cluster on its own: near the
// horse it is horse a sparse scan cut off (a hoof or ear tip behind a gap); far from it, a piece
// of the handler the cluster step linked through points the voxel graph does not (a leg the
// torso hid from the pods) or an outlier.
std::vector<char> detached_groups(const Eigen::MatrixX3d& centroids, const std::vector<Role>& role,
                                  const std::vector<int>& group, int group_count,
                                  const std::vector<char>& touches_horse, const std::vector<char>& touches_body,
                                  double max_gap) {
  std::vector<char> detached(static_cast<std::size_t>(group_count), 0);
  std::vector<int> horse_voxels;
  for (std::size_t v = 0; v < role.size(); ++v)
    if (role[v] == Role::Horse) horse_voxels.push_back(static_cast<int>(v));
  if (horse_voxels.empty()) return detached;
  Eigen::MatrixX3d horse_centroids(static_cast<Eigen::Index>(horse_voxels.size()), 3);
  for (std::size_t k = 0; k < horse_voxels.size(); ++k)
    horse_centroids.row(static_cast<Eigen::Index>(k)) = centroids.row(horse_voxels[k]);
  const auto horse_cloud = detail::to_pcl(horse_centroids);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(horse_cloud);
  std::vector<double> gap(static_cast<std::size_t>(group_count), kInfinity);
  std::vector<int> ids(1);
  std::vector<float> d2(1);
  for (std::size_t v = 0; v < role.size(); ++v) {
    const int g = group[v];
    if (g < 0 || touches_horse[static_cast<std::size_t>(g)] || touches_body[static_cast<std::size_t>(g)]) continue;
    const Eigen::Vector3d c = centroids.row(static_cast<Eigen::Index>(v)).transpose();
    const pcl::PointXYZ query(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
    if (tree.nearestKSearch(query, 1, ids, d2) > 0)
      gap[static_cast<std::size_t>(g)] =
          std::min(gap[static_cast<std::size_t>(g)], std::sqrt(static_cast<double>(d2[0])));
  }
  for (int g = 0; g < group_count; ++g) {
    const std::size_t s = static_cast<std::size_t>(g);
    detached[s] = !touches_horse[s] && !touches_body[s] && gap[s] > max_gap;
  }
  return detached;
}

// What becomes of an analysis voxel's points.
enum class VoxelFate : unsigned char { Keep, Body, Bridge, Detached };

using CentroidCloud = pcl::PointCloud<pcl::PointXYZ>;

// The shape of each voxel's neighbourhood and the voxel adjacency graph.
struct VoxelGraph {
  std::vector<std::vector<Edge>> adjacency;  // Per voxel: the voxels within adjacency_radius.
  std::vector<char> thin;                    // Per voxel: 1 when its neighbourhood is a line.
};

VoxelGraph analyse_neighbourhoods(const detail::VoxelGrid& grid, const CentroidCloud::Ptr& centroids,
                                  const HandlerOptions& options, int threads) {
  const int nv = grid.num_voxels();
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(centroids);
  VoxelGraph graph;
  graph.adjacency.resize(static_cast<std::size_t>(nv));
  graph.thin.assign(static_cast<std::size_t>(nv), 0);
  const double adjacency2 = options.adjacency_radius * options.adjacency_radius;
  model::parallel_for(nv, threads, [&](int v) {
    std::vector<int> ids;
    std::vector<float> d2;
    tree.radiusSearch((*centroids)[static_cast<std::size_t>(v)], options.shape_radius, ids, d2);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int id : ids) mean += grid.centroids().row(id).transpose();
    mean /= static_cast<double>(std::max<std::size_t>(1, ids.size()));
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const Eigen::Vector3d d = grid.centroids().row(ids[k]).transpose() - mean;
      covariance += d * d.transpose();
      if (ids[k] != v && d2[k] <= adjacency2)
        graph.adjacency[static_cast<std::size_t>(v)].push_back({ids[k], std::sqrt(static_cast<double>(d2[k]))});
    }
    if (ids.size() < 4) {
      graph.thin[static_cast<std::size_t>(v)] = 1;
      return;
    }
    covariance /= static_cast<double>(ids.size());
    const Eigen::Vector3d eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance, Eigen::EigenvaluesOnly).eigenvalues();
    const double sigma1 = std::sqrt(std::max(0.0, eigenvalues[2]));
    const double sigma2 = std::sqrt(std::max(0.0, eigenvalues[1]));
    graph.thin[static_cast<std::size_t>(v)] = sigma2 < options.thin_ratio * sigma1 && sigma2 < options.thin_width;
  });
  return graph;
}

// Per voxel: 1 when its centroid lies within prior_margin of the prior's surface.
std::vector<char> voxels_near_prior(const CentroidCloud& centroids, const PriorSurface& prior,
                                    const HandlerOptions& options, int threads) {
  const int nv = static_cast<int>(centroids.size());
  const Eigen::MatrixX3d samples = sample_surface(prior, options.prior_margin / 4);
  auto prior_cloud = detail::to_pcl(samples);
  pcl::KdTreeFLANN<pcl::PointXYZ> prior_tree;
  prior_tree.setInputCloud(prior_cloud);
  std::vector<char> near_prior(static_cast<std::size_t>(nv), 0);
  const double margin2 = options.prior_margin * options.prior_margin;
  model::parallel_for(nv, threads, [&](int v) {
    std::vector<int> ids(1);
    std::vector<float> d2(1);
    if (prior_tree.nearestKSearch(centroids[static_cast<std::size_t>(v)], 1, ids, d2) > 0)
      near_prior[static_cast<std::size_t>(v)] = d2[0] <= margin2;
  });
  return near_prior;
}

// The thick voxels' components, and what every voxel is.
struct VoxelRoles {
  std::vector<int> thick_label;  // Per voxel: its thick component, -1 for a thin voxel.
  int thick_count = 0;
  std::vector<Role> role;  // Per voxel.
};

// The horse is the largest thick component, or with a prior every component mostly near it;
// the other components of at least min_body_fraction of the horse's voxels are bodies.
VoxelRoles classify_thick_components(const VoxelGraph& graph, const std::vector<char>& near_prior, bool used_prior,
                                     const HandlerOptions& options) {
  const int nv = static_cast<int>(graph.adjacency.size());
  std::vector<char> is_thick(static_cast<std::size_t>(nv));
  for (int v = 0; v < nv; ++v) is_thick[static_cast<std::size_t>(v)] = !graph.thin[static_cast<std::size_t>(v)];
  VoxelRoles roles;
  roles.thick_label = components(graph.adjacency, is_thick, roles.thick_count);
  const int thick_count = roles.thick_count;
  const std::vector<int>& thick_label = roles.thick_label;
  std::vector<int> thick_size(static_cast<std::size_t>(thick_count), 0);
  std::vector<int> thick_near_prior(static_cast<std::size_t>(thick_count), 0);
  for (int v = 0; v < nv; ++v) {
    const int c = thick_label[static_cast<std::size_t>(v)];
    if (c < 0) continue;
    ++thick_size[static_cast<std::size_t>(c)];
    if (!near_prior.empty() && near_prior[static_cast<std::size_t>(v)]) ++thick_near_prior[static_cast<std::size_t>(c)];
  }
  std::vector<char> component_is_horse(static_cast<std::size_t>(thick_count), 0);
  if (thick_count > 0) {
    const int largest = static_cast<int>(std::max_element(thick_size.begin(), thick_size.end()) - thick_size.begin());
    bool any = false;
    if (used_prior)
      for (int c = 0; c < thick_count; ++c)
        if (2 * thick_near_prior[static_cast<std::size_t>(c)] >= thick_size[static_cast<std::size_t>(c)] &&
            thick_near_prior[static_cast<std::size_t>(c)] > 0) {
          component_is_horse[static_cast<std::size_t>(c)] = 1;
          any = true;
        }
    if (!any) component_is_horse[static_cast<std::size_t>(largest)] = 1;
  }
  int horse_voxels = 0;
  for (int c = 0; c < thick_count; ++c)
    if (component_is_horse[static_cast<std::size_t>(c)]) horse_voxels += thick_size[static_cast<std::size_t>(c)];
  roles.role.assign(static_cast<std::size_t>(nv), Role::Free);
  for (int v = 0; v < nv; ++v) {
    const int c = thick_label[static_cast<std::size_t>(v)];
    if (c < 0) continue;
    if (component_is_horse[static_cast<std::size_t>(c)])
      roles.role[static_cast<std::size_t>(v)] = Role::Horse;
    else if (thick_size[static_cast<std::size_t>(c)] >= options.min_body_fraction * horse_voxels)
      roles.role[static_cast<std::size_t>(v)] = Role::Body;
  }
  return roles;
}

// Bodies joined to the horse by short thin paths along a wide contact are horse (a leg behind a
// thin ring). A handler's hand can come as close, but its short path is a rope: the body voxels
// it reaches span about the rope's width.
void merge_bodies_in_contact(const VoxelGraph& graph, const Eigen::MatrixX3d& centroids, const HandlerOptions& options,
                             VoxelRoles& roles) {
  const int nv = static_cast<int>(graph.adjacency.size());
  std::vector<Role>& role = roles.role;
  for (bool merged = true; merged;) {
    merged = false;
    const std::vector<double> from_horse = distances_from(graph.adjacency, role, Role::Horse);
    std::vector<Eigen::AlignedBox3d> contact(static_cast<std::size_t>(roles.thick_count));
    for (int v = 0; v < nv; ++v) {
      if (role[static_cast<std::size_t>(v)] != Role::Body) continue;
      for (const Edge& e : graph.adjacency[static_cast<std::size_t>(v)]) {
        const Role r = role[static_cast<std::size_t>(e.to)];
        const double d = r == Role::Horse  ? 0.0
                         : r == Role::Free ? from_horse[static_cast<std::size_t>(e.to)] + e.length
                                           : kInfinity;
        if (d < options.min_bridge_length) {
          contact[static_cast<std::size_t>(roles.thick_label[static_cast<std::size_t>(v)])].extend(
              centroids.row(v).transpose());
          break;
        }
      }
    }
    for (int v = 0; v < nv; ++v) {
      if (role[static_cast<std::size_t>(v)] != Role::Body) continue;
      const Eigen::AlignedBox3d& box =
          contact[static_cast<std::size_t>(roles.thick_label[static_cast<std::size_t>(v)])];
      if (!box.isEmpty() && box.diagonal().norm() >= options.min_contact_width) {
        role[static_cast<std::size_t>(v)] = Role::Horse;
        merged = true;
      }
    }
  }
}

// Thick components with at least one Body voxel.
int count_bodies(const VoxelRoles& roles) {
  int bodies = 0;
  std::vector<char> seen(static_cast<std::size_t>(roles.thick_count), 0);
  for (std::size_t v = 0; v < roles.role.size(); ++v) {
    if (roles.role[v] != Role::Body) continue;
    const std::size_t c = static_cast<std::size_t>(roles.thick_label[v]);
    if (seen[c]) continue;
    seen[c] = 1;
    ++bodies;
  }
  return bodies;
}

// The connected groups of the Free voxels, classified by what they touch.
struct FreeGroups {
  std::vector<int> group;  // Per voxel: its group, -1 for a Horse or Body voxel.
  int count = 0;
  // Per voxel: shortest path length through Free voxels from the horse and from a body (metres;
  // infinity where none leads).
  std::vector<double> from_horse, from_body;
  std::vector<double> shortest_bridge;            // Per group: its shortest horse-to-body path.
  std::vector<char> touches_horse, touches_body;  // Per group.

  bool is_bridge(int g) const {
    return touches_body[static_cast<std::size_t>(g)] && touches_horse[static_cast<std::size_t>(g)];
  }
};

FreeGroups group_free_voxels(const VoxelGraph& graph, const std::vector<Role>& role) {
  const int nv = static_cast<int>(graph.adjacency.size());
  FreeGroups groups;
  groups.from_horse = distances_from(graph.adjacency, role, Role::Horse);
  groups.from_body = distances_from(graph.adjacency, role, Role::Body);
  std::vector<char> is_free(static_cast<std::size_t>(nv));
  for (int v = 0; v < nv; ++v) is_free[static_cast<std::size_t>(v)] = role[static_cast<std::size_t>(v)] == Role::Free;
  groups.group = components(graph.adjacency, is_free, groups.count);
  groups.shortest_bridge.assign(static_cast<std::size_t>(groups.count), kInfinity);
  groups.touches_horse.assign(static_cast<std::size_t>(groups.count), 0);
  groups.touches_body.assign(static_cast<std::size_t>(groups.count), 0);
  for (int v = 0; v < nv; ++v) {
    const int g = groups.group[static_cast<std::size_t>(v)];
    if (g < 0) continue;
    const double dh = groups.from_horse[static_cast<std::size_t>(v)],
                 db = groups.from_body[static_cast<std::size_t>(v)];
    if (dh < kInfinity) groups.touches_horse[static_cast<std::size_t>(g)] = 1;
    if (db < kInfinity) groups.touches_body[static_cast<std::size_t>(g)] = 1;
    groups.shortest_bridge[static_cast<std::size_t>(g)] =
        std::min(groups.shortest_bridge[static_cast<std::size_t>(g)], dh + db);
  }
  return groups;
}

// Body voxels, and the Free voxels of groups that touch only bodies, go with the bodies; a
// bridge loses the voxels near its shortest path and those nearer a body than the horse; a
// detached group goes whole.
std::vector<VoxelFate> voxel_fates(const std::vector<Role>& role, const FreeGroups& groups,
                                   const std::vector<char>& detached, double path_slack) {
  std::vector<VoxelFate> fate(role.size(), VoxelFate::Keep);
  for (std::size_t s = 0; s < role.size(); ++s) {
    if (role[s] == Role::Body) {
      fate[s] = VoxelFate::Body;
      continue;
    }
    if (role[s] == Role::Horse) continue;
    const std::size_t g = static_cast<std::size_t>(groups.group[s]);
    if (detached[g]) {
      fate[s] = VoxelFate::Detached;
    } else if (groups.touches_body[g] && !groups.touches_horse[g]) {
      fate[s] = VoxelFate::Body;
    } else if (groups.touches_body[g] && groups.touches_horse[g]) {
      const bool on_path = groups.from_horse[s] + groups.from_body[s] <= groups.shortest_bridge[g] + path_slack;
      if (on_path || groups.from_body[s] < groups.from_horse[s]) fate[s] = VoxelFate::Bridge;
    }
  }
  return fate;
}

// Extends bridge `g`'s end into the horse: a cylinder fitted to its last stub_fit_length, then
// rounds of growth (grow_stub). Marks the points it takes in `point_removed` and counts them.
void remove_stub(const model::PointCloud& cluster, const detail::VoxelGrid& grid, const FreeGroups& groups,
                 const std::vector<VoxelFate>& fate, int g, const HandlerOptions& options,
                 std::vector<char>& point_removed, int& removed) {
  const int nv = grid.num_voxels();
  const std::vector<double>& from_horse = groups.from_horse;
  std::vector<Eigen::Vector3d> end_points;
  int end_voxel = -1;
  for (int v = 0; v < nv; ++v) {
    const std::size_t s = static_cast<std::size_t>(v);
    if (groups.group[s] != g || fate[s] != VoxelFate::Bridge || from_horse[s] > options.stub_fit_length) continue;
    if (end_voxel < 0 || from_horse[s] < from_horse[static_cast<std::size_t>(end_voxel)]) end_voxel = v;
    for (int m = grid.member_offsets()[s]; m < grid.member_offsets()[s + 1]; ++m)
      end_points.emplace_back(cluster.points.row(grid.members()[static_cast<std::size_t>(m)]).transpose());
  }
  if (end_points.size() < 6 || end_voxel < 0) return;
  Cylinder rope = fit_cylinder(end_points);
  const Eigen::Vector3d end = grid.centroids().row(end_voxel).transpose();
  if (rope.axis.dot(end - rope.centre) < 0) rope.axis = -rope.axis;
  double t_end = -kInfinity;
  for (const auto& p : end_points) t_end = std::max(t_end, rope.axis.dot(p - rope.centre));
  const double reach = options.shape_radius + options.voxel_size;
  const double radius = rope.radius + options.stub_margin;
  const double near2 = std::pow(t_end + reach + radius + options.voxel_size, 2);
  // The bridge's end and the stub seed the growth; the points near them that stayed may follow.
  std::vector<Eigen::Vector3d> frontier = end_points;
  std::vector<int> candidates;
  for (int v = 0; v < nv; ++v) {
    const std::size_t s = static_cast<std::size_t>(v);
    if (fate[s] != VoxelFate::Keep || (grid.centroids().row(v).transpose() - rope.centre).squaredNorm() > near2)
      continue;
    for (int m = grid.member_offsets()[s]; m < grid.member_offsets()[s + 1]; ++m) {
      const int i = grid.members()[static_cast<std::size_t>(m)];
      const Eigen::Vector3d d = cluster.points.row(i).transpose() - rope.centre;
      const double t = d.dot(rope.axis);
      const bool in_stub =
          t >= t_end - options.stub_fit_length && t <= t_end + reach && (d - t * rope.axis).norm() <= radius;
      if (in_stub && !point_removed[static_cast<std::size_t>(i)]) {
        point_removed[static_cast<std::size_t>(i)] = 1;
        ++removed;
        frontier.push_back(cluster.points.row(i).transpose());
      } else {
        candidates.push_back(i);
      }
    }
  }
  grow_stub(cluster, options, candidates, frontier, point_removed, removed);
}

// Why each point goes (its voxel's fate first, then the stubs, then the prior), with the counts.
void assign_removals(const detail::VoxelGrid& grid, const std::vector<VoxelFate>& fate,
                     const std::vector<char>& point_removed, const std::vector<char>& near_prior,
                     HandlerResult& result) {
  const int n = static_cast<int>(point_removed.size());
  result.removal.assign(static_cast<std::size_t>(n), HandlerRemoval::None);
  for (int i = 0; i < n; ++i) {
    const std::size_t v = static_cast<std::size_t>(grid.voxel_of(i));
    HandlerRemoval& why = result.removal[static_cast<std::size_t>(i)];
    if (fate[v] == VoxelFate::Body) {
      why = HandlerRemoval::Body;
      ++result.removed_bodies;
    } else if (fate[v] == VoxelFate::Bridge) {
      why = HandlerRemoval::Bridge;
      ++result.removed_bridges;
    } else if (fate[v] == VoxelFate::Detached) {
      why = HandlerRemoval::Detached;
      ++result.removed_detached;
    } else if (point_removed[static_cast<std::size_t>(i)]) {
      why = HandlerRemoval::Stub;
    } else if (result.used_prior && !near_prior[v]) {
      why = HandlerRemoval::Prior;
      ++result.removed_by_prior;
    } else {
      result.kept.push_back(i);
    }
  }
}

}  // namespace

Eigen::MatrixX3d sample_surface(const PriorSurface& surface, double spacing) {
  const Eigen::Index v = surface.vertices.rows();
  std::vector<Eigen::Vector3d> samples;
  samples.reserve(static_cast<std::size_t>(v));
  for (Eigen::Index i = 0; i < v; ++i) samples.emplace_back(surface.vertices.row(i).transpose());
  for (Eigen::Index f = 0; f < surface.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (surface.faces(f, k) < 0 || surface.faces(f, k) >= v)
        throw Error("prior surface: face " + std::to_string(f) + " has vertex index " +
                    std::to_string(surface.faces(f, k)) + " outside [0, " + std::to_string(v) + ")");
    const Eigen::Vector3d a = surface.vertices.row(surface.faces(f, 0)).transpose();
    const Eigen::Vector3d b = surface.vertices.row(surface.faces(f, 1)).transpose();
    const Eigen::Vector3d c = surface.vertices.row(surface.faces(f, 2)).transpose();
    const double longest = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
    const int steps = static_cast<int>(std::ceil(longest / spacing));
    for (int i = 0; i <= steps; ++i)
      for (int j = 0; i + j <= steps; ++j) {
        const int k = steps - i - j;
        if (i == steps || j == steps || k == steps) continue;  // the corners are vertices already
        samples.emplace_back((i * a + j * b + k * c) / steps);
      }
  }
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(samples.size()), 3);
  for (std::size_t i = 0; i < samples.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = samples[i].transpose();
  return out;
}

HandlerResult remove_handler(const model::PointCloud& cluster, const HandlerOptions& options, const PriorSurface* prior,
                             int threads) {
  const model::Stopwatch start;
  HandlerResult result;
  const int n = static_cast<int>(cluster.size());
  if (n == 0) return result;

  const detail::VoxelGrid grid(cluster.points, options.voxel_size);
  result.voxels = grid.num_voxels();
  const auto centroids = detail::to_pcl(grid.centroids());
  const VoxelGraph graph = analyse_neighbourhoods(grid, centroids, options, threads);
  result.thin_voxels = static_cast<int>(std::count(graph.thin.begin(), graph.thin.end(), 1));

  std::vector<char> near_prior;
  if (prior && prior->vertices.rows() > 0) {
    result.used_prior = true;
    near_prior = voxels_near_prior(*centroids, *prior, options, threads);
  }

  VoxelRoles roles = classify_thick_components(graph, near_prior, result.used_prior, options);
  merge_bodies_in_contact(graph, grid.centroids(), options, roles);
  result.bodies = count_bodies(roles);

  const FreeGroups groups = group_free_voxels(graph, roles.role);
  const std::vector<char> detached =
      detached_groups(grid.centroids(), roles.role, groups.group, groups.count, groups.touches_horse,
                      groups.touches_body, options.detached_distance);
  const std::vector<VoxelFate> fate = voxel_fates(roles.role, groups, detached, options.path_slack);

  std::vector<char> point_removed(static_cast<std::size_t>(n), 0);
  for (int g = 0; g < groups.count; ++g) {
    if (!groups.is_bridge(g)) continue;
    ++result.bridges;
    remove_stub(cluster, grid, groups, fate, g, options, point_removed, result.removed_stubs);
  }

  assign_removals(grid, fate, point_removed, near_prior, result);
  result.seconds = start.seconds();
  return result;
}

}  // namespace varen::cleaning
