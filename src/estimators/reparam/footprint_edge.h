#pragma once
// The one straight edge a pixel's filter footprint holds, found from the pixel's probes (pixel_integral.h).
//
// The camera rays' rotation follows a point of the occluder (§4.3), so it moves the whole footprint with that
// point's image-space velocity v. Only v's component along the edge's normal is needed to make the edge
// static; the component along the edge moves nothing that matters, yet its ∂W = ∇K · v / K is large and of
// both signs over the footprint. It integrates to zero along the edge, but one sample at a time it does not:
// an emitter's border sliding along itself got zero-mean noise up to 0.15 of the gradient's peak at 1024 spp.
// Where the probes show one straight edge, the rotation keeps only the normal component (rotation.h,
// rotation_following_along), which is the same change of variables for that edge and has no tangential part.
//
// The probes form an n × n grid over the support. Between each pair of neighbouring probes that see
// different objects (or one sees nothing), bisection finds where the edge crosses; at least three crossings
// must lie on one line, within `tolerance` pixels, split the probes into the two objects, show a depth step,
// and a denser grid of rays must agree. Otherwise (a corner, a curved silhouette, two edges, three objects,
// two surfaces meeting) there is no single edge and the full velocity is kept. The caller adds that each side
// lies on one plane: a crease of the occluder (two faces shaded differently) moves with it along the edge
// too, and dropping that motion lost 0.76 of the peak on a pixel of fig3_sharp.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "core/vec3.h"

namespace vg {

struct FootprintEdgeSettings {
  int bisection_steps = 6;  ///< halvings of a probe spacing per crossing
  double tolerance = 0.03;  ///< largest distance of a crossing from the fitted line, pixels
  int check_side = 9;       ///< the grid of rays that must agree with the line: check_side² over the support
  double contact = 1e-2;    ///< relative depth step below which two surfaces meet at the edge (no silhouette)
  /// footprint_silhouette: largest relative spread of the distances at which the probes saw the occluder
  /// (a smooth object's limb over a 3-pixel footprint: 2 % at 64×64, 4–5 % at 32×32)
  double one_surface = 0.1;
};

/// What one camera ray through the footprint saw: the object (−1: nothing) and how far.
struct FootprintHit {
  int id = -1;
  double distance = 0;
};

/// A straight edge in a pixel's footprint: its unit normal and a point of it, in pixel offsets (dx, dy).
struct FootprintEdge {
  Vec2d normal, point;
  /// Which side of the edge the offset (x, y) is on.
  bool positive_side(double x, double y) const {
    return (x - point.x) * normal.x + (y - point.y) * normal.y > 0;
  }
};

/// Offset k of an n × n grid of probes over [−reach, reach], both ends included.
inline double footprint_probe_offset(int k, int n, double reach) {
  return (double(k) / (n - 1) * 2 - 1) * reach;
}

/// Whether the n × n probes saw at most two objects (nothing counting as one).
inline bool at_most_two_objects(const FootprintHit* probes, int n) {
  for (int k = 1, other = probes[0].id; k < n * n; ++k) {
    if (probes[k].id == probes[0].id) continue;
    if (other != probes[0].id && probes[k].id != other) return false;
    other = probes[k].id;
  }
  return true;
}

/// Where the segment between two offsets that saw different objects crosses from one to the other: its two
/// ends after bisection, lo on the side of the first object and hi on the other's, and what each saw.
struct FootprintBracket {
  Vec2d lo, hi;
  FootprintHit at_lo, at_hi;
  /// Whether the two sides are a silhouette over what lies behind it (or over nothing), not two surfaces
  /// meeting (the depth continuous across the edge, within `contact` of the larger distance).
  bool depth_step(double contact) const {
    return at_lo.id < 0 || at_hi.id < 0 ||
           std::abs(at_lo.distance - at_hi.distance) >= contact * std::max(at_lo.distance, at_hi.distance);
  }
};

/// Bisects the segment from lo (which saw at_lo) to hi (which saw at_hi, another object) `steps` times with
/// hit_at; none where a ray between them saw a third object.
template <class HitAt>
std::optional<FootprintBracket> bisect_crossing(Vec2d lo, FootprintHit at_lo, Vec2d hi, FootprintHit at_hi,
                                                const HitAt& hit_at, int steps) {
  const int id0 = at_lo.id, id1 = at_hi.id;
  for (int s = 0; s < steps; ++s) {
    const Vec2d mid{0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y)};
    const FootprintHit h = hit_at(mid.x, mid.y);
    if (h.id == id0)
      lo = mid, at_lo = h;
    else if (h.id == id1)
      hi = mid, at_hi = h;
    else
      return std::nullopt;
  }
  return FootprintBracket{lo, hi, at_lo, at_hi};
}

/// The one straight edge between the probes' objects, or none.
/// probes[j · n + i] is what the probe at offset (o_i, o_j) saw, o_k = footprint_probe_offset(k, n, reach);
/// hit_at(dx, dy) traces one more camera ray through the offset and returns what it saw. An edge where
/// two surfaces meet (a cube resting on a floor: the depth continuous across it) is not taken either: the
/// full motion there keeps the shading points beside the contact moving with the occluder, whose contact
/// shadow the emitter integral follows poorly otherwise (stab_contact_shadow: 0.070 → 0.078 MAE_rel).
template <class HitAt>
std::optional<FootprintEdge> footprint_edge(const FootprintHit* probes, int n, double reach,
                                            const HitAt& hit_at, const FootprintEdgeSettings& settings = {}) {
  if (n < 2) return std::nullopt;
  auto offset = [&](int k) { return footprint_probe_offset(k, n, reach); };
  auto id = [&](int i, int j) { return probes[j * n + i].id; };
  // Two objects at most: a and b.
  if (!at_most_two_objects(probes, n)) return std::nullopt;
  const int a = probes[0].id;
  int b = a;
  for (int k = 0; k < n * n && b == a; ++k) b = probes[k].id;
  if (b == a) return std::nullopt;  // one object over the whole footprint: no edge

  std::vector<Vec2d> crossings;
  auto cross = [&](int i0, int j0, int i1, int j1) -> bool {
    if (id(i0, j0) == id(i1, j1)) return true;
    const std::optional<FootprintBracket> b =
        bisect_crossing({offset(i0), offset(j0)}, probes[j0 * n + i0], {offset(i1), offset(j1)},
                        probes[j1 * n + i1], hit_at, settings.bisection_steps);
    if (!b || !b->depth_step(settings.contact)) return false;
    crossings.push_back({0.5 * (b->lo.x + b->hi.x), 0.5 * (b->lo.y + b->hi.y)});
    return true;
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i + 1 < n && !cross(i, j, i + 1, j)) return std::nullopt;
      if (j + 1 < n && !cross(i, j, i, j + 1)) return std::nullopt;
    }
  // Two crossings always lie on a line: a corner cutting the footprint would pass for an edge.
  if (crossings.size() < 3) return std::nullopt;

  // The line through the crossings (least squares, perpendicular distances): its normal is the eigenvector
  // of the crossings' covariance with the smaller eigenvalue.
  Vec2d mean;
  for (const Vec2d& c : crossings) mean.x += c.x, mean.y += c.y;
  mean.x /= double(crossings.size()), mean.y /= double(crossings.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const Vec2d& c : crossings) {
    const double dx = c.x - mean.x, dy = c.y - mean.y;
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
  }
  const double half_trace = 0.5 * (sxx + syy);
  const double smaller = half_trace - std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  Vec2d normal = std::abs(sxy) > 1e-300 ? Vec2d{sxy, smaller - sxx} : (sxx < syy ? Vec2d{1, 0} : Vec2d{0, 1});
  const double len = std::hypot(normal.x, normal.y);
  normal.x /= len, normal.y /= len;
  for (const Vec2d& c : crossings)
    if (std::abs((c.x - mean.x) * normal.x + (c.y - mean.y) * normal.y) > settings.tolerance)
      return std::nullopt;
  // The line must split the probes by object: a's on one side, b's on the other.
  int side_a = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double d = (offset(i) - mean.x) * normal.x + (offset(j) - mean.y) * normal.y;
      const int side = (d > 0 ? 1 : -1) * (id(i, j) == a ? 1 : -1);
      if (side_a == 0) side_a = side;
      if (side != side_a) return std::nullopt;
    }
  // The probes are a pixel and more apart (r 1.5: 1 px): a corner or a sliver between them would pass for
  // the edge. A denser grid of rays must agree with the line too.
  for (int j = 0; j < settings.check_side; ++j)
    for (int i = 0; i < settings.check_side; ++i) {
      const double x = footprint_probe_offset(i, settings.check_side, reach),
                   y = footprint_probe_offset(j, settings.check_side, reach);
      const double d = (x - mean.x) * normal.x + (y - mean.y) * normal.y;
      if (std::abs(d) < 2 * settings.tolerance) continue;
      const int id = hit_at(x, y).id;
      if (id != a && id != b) return std::nullopt;
      if ((d > 0 ? 1 : -1) * (id == a ? 1 : -1) != side_a) return std::nullopt;
    }
  return FootprintEdge{normal, mean};
}

/// The occluding side of the footprint's silhouette nearest its centre, as a pixel offset: of the pairs of
/// neighbouring probes that saw different objects, nearest (0, 0) first, the first whose bisection shows a
/// depth step; the end of its bracket (within 2^−bisection_steps of a probe spacing of the edge) on the side
/// that saw the nearer object, or the only one that saw any. None where no pair qualifies, and where the
/// probes saw three objects or more (counting nothing as one): two outlines in one footprint (a still
/// occluder's over a moving plate's border) move differently, and following either one's point drags the
/// other (the plate's border sliding along itself got noise up to 0.050 of the peak, against 0.03). None
/// either where the probes saw the occluder's object at distances more than `one_surface` apart: many small
/// pieces of one mesh at different depths (a tree's leaves) have outlines that turn at different rates, and
/// following the one at the bracket made fig10_tree's gradient noisier than App. C's choice does.
///
/// Why (results/README.md § Reparam on local deformations): the camera rays' rotation follows one point of
/// the occluder, and a camera ray d pixels inside a curved outline r pixels across meets the surface about
/// √(2d/r) radians from the limb, where a local deformation (one control of a displacement map) moves the
/// surface less than it moves the outline. The point this bracket gives lies at the outline.
template <class HitAt>
std::optional<Vec2d> footprint_silhouette(const FootprintHit* probes, int n, double reach,
                                          const HitAt& hit_at, const FootprintEdgeSettings& settings = {}) {
  struct Pair {
    int k0, k1;
    double distance2;  ///< of the pair's midpoint from the centre
  };
  if (!at_most_two_objects(probes, n)) return std::nullopt;
  auto offset = [&](int k) { return footprint_probe_offset(k, n, reach); };
  std::vector<Pair> pairs;
  auto consider = [&](int i0, int j0, int i1, int j1) {
    const int k0 = j0 * n + i0, k1 = j1 * n + i1;
    if (probes[k0].id == probes[k1].id) return;
    const double x = 0.5 * (offset(i0) + offset(i1)), y = 0.5 * (offset(j0) + offset(j1));
    pairs.push_back({k0, k1, x * x + y * y});
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i + 1 < n) consider(i, j, i + 1, j);
      if (j + 1 < n) consider(i, j, i, j + 1);
    }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.distance2 < b.distance2; });
  for (const Pair& pair : pairs) {
    const Vec2d at0{offset(pair.k0 % n), offset(pair.k0 / n)}, at1{offset(pair.k1 % n), offset(pair.k1 / n)};
    const std::optional<FootprintBracket> b =
        bisect_crossing(at0, probes[pair.k0], at1, probes[pair.k1], hit_at, settings.bisection_steps);
    if (!b || !b->depth_step(settings.contact)) continue;
    const bool lo_occludes = b->at_hi.id < 0 || (b->at_lo.id >= 0 && b->at_lo.distance < b->at_hi.distance);
    const FootprintHit& occluder = lo_occludes ? b->at_lo : b->at_hi;
    for (int k = 0; k < n * n; ++k)
      if (probes[k].id == occluder.id &&
          std::abs(probes[k].distance - occluder.distance) > settings.one_surface * occluder.distance)
        return std::nullopt;
    return lo_occludes ? b->lo : b->hi;
  }
  return std::nullopt;
}

}  // namespace vg
