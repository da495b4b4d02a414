#include "estimators/edge/edge_tree.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/hilbert_sort.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vg {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;

double angle_between(const Vec3d& a, const Vec3d& b) { return std::acos(std::clamp(dot(a, b), -1.0, 1.0)); }

// The smallest cone holding two cones (axis, half-angle).
void merge_cones(Vec3d& axis, double& half, const Vec3d& axis2, double half2) {
  if (half >= kPi || half2 >= kPi) {
    half = kPi;
    return;
  }
  const double d = angle_between(axis, axis2);
  if (d + half2 <= half) return;
  if (d + half <= half2) {
    axis = axis2, half = half2;
    return;
  }
  const double merged = (half + d + half2) / 2;
  if (merged >= kPi) {
    half = kPi;
    return;
  }
  // Rotate axis towards axis2 by (merged − half).
  const Vec3d ortho = axis2 - axis * dot(axis, axis2);
  const double len = length(ortho);
  if (len < 1e-12) {
    half = kPi;  // opposite axes
    return;
  }
  const double t = merged - half;
  axis = normalize(axis * std::cos(t) + (ortho / len) * std::sin(t));
  half = merged;
}

}  // namespace

EdgeTree::EdgeTree(const Scene& scene, const EdgeSet& set) : scene_(scene), set_(set) {
  const size_t n = set.edges.size();
  leaf_of_.assign(n, -1);
  if (n == 0) return;
  // Hilbert order of the edge midpoints (CGAL spatial sorting), then a balanced split of that order.
  std::vector<Kernel::Point_3> mid(n);
  for (size_t i = 0; i < n; ++i) {
    const MeshEdge& e = set.edges[i];
    const Vec3d m = (scene.meshes[e.mesh].positions[e.v0] + scene.meshes[e.mesh].positions[e.v1]) * 0.5;
    mid[i] = Kernel::Point_3(m.x, m.y, m.z);
  }
  std::vector<std::size_t> order_index(n);
  std::iota(order_index.begin(), order_index.end(), 0);
  using Traits =
      CGAL::Spatial_sort_traits_adapter_3<Kernel, CGAL::Pointer_property_map<Kernel::Point_3>::type>;
  CGAL::hilbert_sort(order_index.begin(), order_index.end(), Traits(CGAL::make_property_map(mid)));
  order_.assign(order_index.begin(), order_index.end());
  nodes_.reserve(2 * n / kBucket + 2);
  build(order_, 0, int(n), -1, 0);
}

int EdgeTree::build(std::vector<int>& order, int begin, int end, int parent, int level) {
  depth_ = std::max(depth_, level);
  const int id = int(nodes_.size());
  nodes_.push_back(Node{});
  nodes_[id].parent = parent;
  if (end - begin <= kBucket) {
    Node& leaf = nodes_[id];
    leaf.first = begin, leaf.count = end - begin;
    bool first_edge = true;
    for (int i = begin; i < end; ++i) {
      const int ei = order[i];
      const MeshEdge& e = set_.edges[ei];
      const Mesh& mesh = scene_.meshes[e.mesh];
      const Vec3d &a = mesh.positions[e.v0], &b = mesh.positions[e.v1];
      const CGAL::Bbox_3 box(std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z), std::max(a.x, b.x),
                             std::max(a.y, b.y), std::max(a.z, b.z));
      Vec3d axis;
      double half;
      if (e.boundary) {
        axis = e.n0, half = 0;
      } else {
        const Vec3d s = e.n0 + e.n1;
        axis = length(s) > 1e-12 ? normalize(s) : e.n0;
        half = length(s) > 1e-12 ? angle_between(e.n0, e.n1) / 2 : kPi;
      }
      if (first_edge)
        leaf.box = box, leaf.axis = axis, leaf.half_angle = half;
      else
        leaf.box = leaf.box + box, merge_cones(leaf.axis, leaf.half_angle, axis, half);
      first_edge = false;
      leaf.length += length(b - a);
      leaf.has_boundary = leaf.has_boundary || e.boundary;
      leaf.has_flat = leaf.has_flat || mesh.normals.empty();
      leaf_of_[ei] = id;
    }
    return id;
  }
  const int middle = (begin + end) / 2;
  const int left = build(order, begin, middle, id, level + 1);
  const int right = build(order, middle, end, id, level + 1);
  Node& node = nodes_[id];
  const Node &l = nodes_[left], &r = nodes_[right];
  node.left = left, node.right = right;
  node.box = l.box + r.box;
  node.length = l.length + r.length;
  node.has_boundary = l.has_boundary || r.has_boundary;
  node.has_flat = l.has_flat || r.has_flat;
  node.axis = l.axis, node.half_angle = l.half_angle;
  merge_cones(node.axis, node.half_angle, r.axis, r.half_angle);
  return id;
}

double EdgeTree::importance(const Node& n, const Vec3d& x, const Vec3d* above) const {
  const Vec3d lo(n.box.xmin(), n.box.ymin(), n.box.zmin()), hi(n.box.xmax(), n.box.ymax(), n.box.zmax());
  if (above) {  // culled when every corner is on or below the surface's plane
    double top = -1e300;
    for (int c = 0; c < 8; ++c) {
      const Vec3d corner(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z);
      top = std::max(top, dot(*above, corner - x));
    }
    if (top <= 1e-9 * (1 + length(hi - lo))) return 0;
  }
  const Vec3d centre = (lo + hi) * 0.5;
  const double radius = 0.5 * length(hi - lo);
  const double dist = length(centre - x);
  // Normal-cone test (faces seen from x): n · (x − v) has one sign over the whole node when the cone of
  // directions from the box to x, widened by the normal cone, stays within one hemisphere of the cone's axis.
  if (!n.has_boundary && n.half_angle < kPi && dist > radius) {
    const double spread = n.half_angle + std::asin(std::min(1.0, radius / dist));
    const double a = angle_between(n.axis, (x - centre) / dist);
    const bool all_front = a + spread<kPi / 2, all_back = a - spread> kPi / 2;
    if (all_back || (all_front && !n.has_flat)) return 0;
  }
  // Length over squared distance to the box, clamped for points inside or near it.
  Vec3d nearest(std::clamp(x.x, lo.x, hi.x), std::clamp(x.y, lo.y, hi.y), std::clamp(x.z, lo.z, hi.z));
  const double d2 = std::max(length_squared(nearest - x), 1e-4 * (1e-6 + length_squared(hi - lo)));
  return n.length / d2;
}

double EdgeTree::bucket_arcs(const Node& leaf, const Vec3d& x, const Vec3d* above, double* arcs) const {
  double total = 0;
  for (int i = 0; i < leaf.count; ++i) {
    const MeshEdge& e = set_.edges[order_[leaf.first + i]];
    const Mesh& mesh = scene_.meshes[e.mesh];
    const Vec3d d0 = mesh.positions[e.v0] - x, d1 = mesh.positions[e.v1] - x;
    const double l0 = length(d0), l1 = length(d1);
    arcs[i] = 0;
    if (!(l0 > 1e-9 && l1 > 1e-9)) continue;
    if (!is_discontinuity(e, mesh.positions[e.v0], x, mesh.normals.empty())) continue;
    if (above && std::max(dot(*above, d0) / l0, dot(*above, d1) / l1) <= 1e-9) continue;
    if (!(length(cross(d0, d1)) > 1e-12 * l0 * l1)) continue;
    arcs[i] = angle_between(d0 / l0, d1 / l1);
    total += arcs[i];
  }
  return total;
}

EdgeTree::Pick EdgeTree::sample(const Vec3d& x, const Vec3d* above, double u) const {
  Pick p;
  if (nodes_.empty() || importance(nodes_[0], x, above) <= 0) return p;
  int id = 0;
  double pdf = 1;
  while (nodes_[id].count == 0) {
    const double il = importance(nodes_[nodes_[id].left], x, above);
    const double ir = importance(nodes_[nodes_[id].right], x, above);
    if (!(il + ir > 0)) return p;
    const double pl = il / (il + ir);
    if (u < pl) {
      u = u / pl;
      pdf *= pl;
      id = nodes_[id].left;
    } else {
      u = (u - pl) / (1 - pl);
      pdf *= 1 - pl;
      id = nodes_[id].right;
    }
    u = std::clamp(u, 0.0, std::nextafter(1.0, 0.0));
  }
  // In the bucket: exactly by arc length among its discontinuity edges.
  const Node& leaf = nodes_[id];
  double arcs[kBucket];
  const double total = bucket_arcs(leaf, x, above, arcs);
  if (!(total > 0)) return p;
  double acc = 0;
  for (int i = 0; i < leaf.count; ++i) {
    acc += arcs[i];
    if (arcs[i] > 0 && (u * total < acc || i == leaf.count - 1)) {
      p.edge = order_[leaf.first + i];
      p.pdf = pdf * arcs[i] / total;
      return p;
    }
  }
  return p;
}

double EdgeTree::pdf(const Vec3d& x, const Vec3d* above, int e) const {
  int id = leaf_of_.at(e);
  if (importance(nodes_[0], x, above) <= 0) return 0;
  const Node& leaf = nodes_[id];
  double arcs[kBucket];
  const double total = bucket_arcs(leaf, x, above, arcs);
  double pdf = 0;
  for (int i = 0; i < leaf.count; ++i)
    if (order_[leaf.first + i] == e) pdf = total > 0 ? arcs[i] / total : 0;
  if (pdf == 0) return 0;
  while (nodes_[id].parent >= 0) {
    const Node& parent = nodes_[nodes_[id].parent];
    const double il = importance(nodes_[parent.left], x, above),
                 ir = importance(nodes_[parent.right], x, above);
    const double mine = id == parent.left ? il : ir;
    if (!(il + ir > 0) || mine <= 0) return 0;
    pdf *= mine / (il + ir);
    id = nodes_[id].parent;
  }
  return pdf;
}

}  // namespace vg
