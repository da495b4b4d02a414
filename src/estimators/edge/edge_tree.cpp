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

// A diffuse surface weighs what it sees by cos θ about its normal: an upper bound of cos θ over a ball of
// that radius whose centre lies at to_centre (distance d) from x, kept at least 0.05 so that a loose bound
// cannot make a pdf tiny. cos max(θ − β, 0) for θ the angle to the centre and β = asin(radius / d), expanded
// as cos θ cos β + sin θ sin β: the sampling loop evaluates it for every node it visits, and acos, asin and
// cos were a third of the secondary-edge pass.
double cosine_weight(const Vec3d& normal, const Vec3d& to_centre, double d, double radius) {
  if (d <= radius) return 1;
  const double cos_t = std::clamp(dot(normal, to_centre) / d, -1.0, 1.0);
  const double sin_b = radius / d, cos_b = std::sqrt(1 - sin_b * sin_b);
  if (cos_t >= cos_b) return 1;  // θ ≤ β
  return std::max(cos_t * cos_b + std::sqrt(1 - cos_t * cos_t) * sin_b, 0.05);
}

// cos min(α + h, π) and cos max(α − h, 0) from cos α and h's cosine and sine (α, h in [0, π]).
double cos_sum_clamped(double cos_a, double sin_a, double cos_h, double sin_h) {
  if (cos_a <= -cos_h) return -1;  // α + h ≥ π
  return cos_a * cos_h - sin_a * sin_h;
}
double cos_difference_clamped(double cos_a, double sin_a, double cos_h, double sin_h) {
  if (cos_a >= cos_h) return 1;  // α ≤ h
  return cos_a * cos_h + sin_a * sin_h;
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
  // Each mesh's edges contiguous (Hilbert order within it), so that no node mixes, say, a floor's few long
  // edges with an object's many short ones: its box would then be near every shading point.
  std::stable_sort(order_.begin(), order_.end(),
                   [&](int a, int b) { return set.edges[a].mesh < set.edges[b].mesh; });
  nodes_.reserve(2 * n / kBucket + 2);
  build(0, int(n), -1, 0);
}

void EdgeTree::bound(Node& node, int begin, int end) const {
  // Box, length and flags first; the cone and plane offsets need the box centre.
  bool first = true;
  Vec3d sum(0.0);
  for (int i = begin; i < end; ++i) {
    const MeshEdge& e = set_.edges[order_[i]];
    const Mesh& mesh = scene_.meshes[e.mesh];
    const Vec3d &a = mesh.positions[e.v0], &b = mesh.positions[e.v1];
    const CGAL::Bbox_3 box(std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z), std::max(a.x, b.x),
                           std::max(a.y, b.y), std::max(a.z, b.z));
    node.box = first ? box : node.box + box;
    first = false;
    node.length += length(b - a);
    ++node.edges;
    node.has_boundary = node.has_boundary || e.boundary;
    node.has_crease = node.has_crease || e.crease;
    if (!e.boundary) sum += e.n0 + e.n1;
  }
  const Vec3d lo(node.box.xmin(), node.box.ymin(), node.box.zmin()),
      hi(node.box.xmax(), node.box.ymax(), node.box.zmax());
  node.centre = (lo + hi) * 0.5, node.half_extent = (hi - lo) * 0.5, node.diagonal = length(hi - lo);
  if (node.has_boundary || !(length(sum) > 1e-9 * node.edges)) {
    node.half_angle = kPi;  // boundary edges are always silhouettes; no cone culls them
    return;
  }
  // The cone around the mean face normal holding every face normal, and the range of the faces' plane
  // offsets n · (v − o) about the box centre o: together they bound n · (x − v) for any x (see importance()).
  node.axis = normalize(sum);
  const Vec3d& o = node.centre;
  node.offset_lo = 1e300, node.offset_hi = -1e300;
  for (int i = begin; i < end; ++i) {
    const MeshEdge& e = set_.edges[order_[i]];
    const Vec3d v = scene_.meshes[e.mesh].positions[e.v0] - o;
    for (const Vec3d& n : {e.n0, e.n1}) {
      node.half_angle = std::max(node.half_angle, angle_between(node.axis, n));
      node.offset_lo = std::min(node.offset_lo, dot(n, v));
      node.offset_hi = std::max(node.offset_hi, dot(n, v));
    }
  }
  node.cos_half = std::cos(node.half_angle), node.sin_half = std::sin(node.half_angle);
}

int EdgeTree::build(int begin, int end, int parent, int level) {
  depth_ = std::max(depth_, level);
  const int id = int(nodes_.size());
  nodes_.push_back(Node{});
  nodes_[id].parent = parent;
  bound(nodes_[id], begin, end);
  const auto mesh_of = [&](int i) { return set_.edges[order_[i]].mesh; };
  const bool one_mesh = mesh_of(begin) == mesh_of(end - 1);
  nodes_[id].several_meshes = !one_mesh;
  if (end - begin <= kBucket && one_mesh) {
    nodes_[id].first = begin, nodes_[id].count = end - begin;
    for (int i = begin; i < end; ++i) leaf_of_[order_[i]] = id;
    return id;
  }
  // Split in the middle, or at the mesh boundary closest to it.
  int middle = (begin + end) / 2;
  if (!one_mesh) {
    int lo = middle, hi = middle;
    while (lo > begin + 1 && mesh_of(lo - 1) == mesh_of(lo)) --lo;
    while (hi < end - 1 && mesh_of(hi - 1) == mesh_of(hi)) ++hi;
    const bool lo_is_boundary = mesh_of(lo - 1) != mesh_of(lo);
    const bool hi_is_boundary = mesh_of(hi - 1) != mesh_of(hi);
    middle = lo_is_boundary && (!hi_is_boundary || middle - lo <= hi - middle) ? lo : hi;
  }
  const int left = build(begin, middle, id, level + 1);
  const int right = build(middle, end, id, level + 1);
  nodes_[id].left = left, nodes_[id].right = right;
  return id;
}

double EdgeTree::importance(const Node& n, const Vec3d& x, const Vec3d* above, bool cosine,
                            Memo& memo) const {
  const int id = int(&n - nodes_.data());
  if (n.count > 0 || n.several_meshes)
    if (const Memo::Entry* e = memo.find(id)) return e->value;
  // A leaf's importance is exact: the arc length its discontinuity edges subtend at x. No descent can end
  // in a leaf that holds nothing to sample.
  if (n.count > 0) {
    Memo::Entry* e = memo.add(id);
    double local[kBucket];
    const double total = bucket_arcs(n, x, above, cosine, e ? e->arcs : local);
    if (e) e->value = total;
    return total;
  }
  // Above the meshes' own subtrees, a node's importance is that of its children: one bound over a floor's
  // long edges and an object's short ones would be near every point and say little.
  if (n.several_meshes) {
    const double sum = importance(nodes_[n.left], x, above, cosine, memo) +
                       importance(nodes_[n.right], x, above, cosine, memo);
    if (Memo::Entry* e = memo.add(id)) e->value = sum;
    return sum;
  }
  const Vec3d to_x = x - n.centre;
  if (above) {  // culled when the box lies on or below the surface's plane: its highest corner is at
                // above · (o − x) + Σ |above_i| e_i (o the centre, e the half-extents)
    const Vec3d& a = *above;
    const double top = -dot(a, to_x) + std::abs(a.x) * n.half_extent.x + std::abs(a.y) * n.half_extent.y +
                       std::abs(a.z) * n.half_extent.z;
    if (top <= 1e-9 * (1 + n.diagonal)) return 0;
  }
  const double d = length(to_x);
  // Every face f below has n_f · (x − v_f) = n_f · (x − o) − n_f · (v_f − o); the first term lies within
  // d·cos(α ± half) (α: angle between the cone axis and x − o), the second within the stored offsets. When
  // all are positive (every face towards x) or all negative, no edge below is a silhouette.
  double straddle = 1;
  if (n.half_angle < kPi) {
    // α is the angle between the axis and x − o (π/2 when x is at o).
    const double cos_a = d > 0 ? std::clamp(dot(n.axis, to_x) / d, -1.0, 1.0) : 0.0;
    const double sin_a = std::sqrt(1 - cos_a * cos_a);
    const double least = d * cos_sum_clamped(cos_a, sin_a, n.cos_half, n.sin_half) - n.offset_hi;
    const double most = d * cos_difference_clamped(cos_a, sin_a, n.cos_half, n.sin_half) - n.offset_lo;
    const double tolerance = 1e-9 * (1 + d + n.diagonal);
    const bool all_front = least > tolerance, all_back = most < -tolerance;
    if (all_back || (all_front && !n.has_crease)) return 0;
    // How far the node straddles the condition (a heuristic weight, never zero: the pdf stays exact).
    if (!n.has_crease && most > least)
      straddle = std::clamp(4 * std::min(most, -least) / (most - least), 0.02, 1.0);
  }
  // An estimate of the arc length its discontinuities subtend (only positivity matters for unbiasedness):
  // the shorter of the edges' total length and of a silhouette curve across the box (1.6 × its diagonal),
  // over the distance from x to the box; at most π per edge.
  const Vec3d outside(std::max(std::abs(to_x.x) - n.half_extent.x, 0.0),
                      std::max(std::abs(to_x.y) - n.half_extent.y, 0.0),
                      std::max(std::abs(to_x.z) - n.half_extent.z, 0.0));
  const double arc_bound = std::min(std::min(n.length, 1.6 * n.diagonal) / length(outside), kPi * n.edges);
  const double weight = above && cosine ? cosine_weight(*above, -to_x, d, 0.5 * n.diagonal) : 1;
  return straddle * weight * arc_bound;
}

double EdgeTree::bucket_arcs(const Node& leaf, const Vec3d& x, const Vec3d* above, bool cosine,
                             double* arcs) const {
  double total = 0;
  for (int i = 0; i < leaf.count; ++i) {
    const MeshEdge& e = set_.edges[order_[leaf.first + i]];
    const Mesh& mesh = scene_.meshes[e.mesh];
    arcs[i] = discontinuity_arc(e, mesh, x, above);
    if (arcs[i] <= 0) continue;
    const Vec3d d0 = mesh.positions[e.v0] - x, d1 = mesh.positions[e.v1] - x;
    if (above && cosine) {
      const Vec3d to_middle = (d0 + d1) * 0.5;
      arcs[i] *= cosine_weight(*above, to_middle, length(to_middle), 0.5 * length(d1 - d0));
    }
    total += arcs[i];
  }
  return total;
}

double EdgeTree::leaf_arcs(int id, const Vec3d& x, const Vec3d* above, bool cosine, const Memo& memo,
                           double* arcs) const {
  if (const Memo::Entry* e = memo.find(id)) {
    std::copy(e->arcs, e->arcs + nodes_[id].count, arcs);
    return e->value;
  }
  return bucket_arcs(nodes_[id], x, above, cosine, arcs);
}

EdgeTree::Pick EdgeTree::sample(const Vec3d& x, const Vec3d* above, double u, bool cosine) const {
  Pick p;
  Memo memo;
  if (nodes_.empty() || importance(nodes_[0], x, above, cosine, memo) <= 0) return p;
  int id = 0;
  double pdf = 1;
  while (nodes_[id].count == 0) {
    const double il = importance(nodes_[nodes_[id].left], x, above, cosine, memo);
    const double ir = importance(nodes_[nodes_[id].right], x, above, cosine, memo);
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
  // In the bucket: exactly by (weighted) arc length among its discontinuity edges.
  const Node& leaf = nodes_[id];
  double arcs[kBucket];
  const double total = leaf_arcs(id, x, above, cosine, memo, arcs);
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

double EdgeTree::pdf(const Vec3d& x, const Vec3d* above, int e, bool cosine) const {
  int id = leaf_of_.at(e);
  Memo memo;
  if (importance(nodes_[0], x, above, cosine, memo) <= 0) return 0;
  const Node& leaf = nodes_[id];
  double arcs[kBucket];
  const double total = leaf_arcs(id, x, above, cosine, memo, arcs);
  double pdf = 0;
  for (int i = 0; i < leaf.count; ++i)
    if (order_[leaf.first + i] == e) pdf = total > 0 ? arcs[i] / total : 0;
  if (pdf == 0) return 0;
  while (nodes_[id].parent >= 0) {
    const Node& parent = nodes_[nodes_[id].parent];
    const double il = importance(nodes_[parent.left], x, above, cosine, memo),
                 ir = importance(nodes_[parent.right], x, above, cosine, memo);
    const double mine = id == parent.left ? il : ir;
    if (!(il + ir > 0) || mine <= 0) return 0;
    pdf *= mine / (il + ir);
    id = nodes_[id].parent;
  }
  return pdf;
}

}  // namespace vg
