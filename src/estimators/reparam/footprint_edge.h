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
// different objects (or one sees nothing), bisection finds where the edge crosses; the crossings must lie on
// one line, within `tolerance` pixels, and split the probes into the two objects. Otherwise (a corner, a
// curved silhouette, two edges, three objects) there is no single edge and the full velocity is kept.
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "core/vec3.h"

namespace vg {

struct FootprintEdgeSettings {
  int bisection_steps = 6;  ///< halvings of a probe spacing per crossing
  double tolerance = 0.03;  ///< largest distance of a crossing from the fitted line, pixels
};

/// The unit normal, in pixel offsets (dx, dy), of the one straight edge between the probes' objects, or none.
/// ids[j · n + i] is what the probe at offset (o_i, o_j) saw (−1: nothing), o_k = (k / (n − 1) · 2 − 1) ·
/// reach; id_at(dx, dy) traces one more camera ray through the offset and returns what it saw.
template <class IdAt>
std::optional<Vec2d> footprint_edge_normal(const int* ids, int n, double reach, const IdAt& id_at,
                                           const FootprintEdgeSettings& settings = {}) {
  if (n < 2) return std::nullopt;
  auto offset = [&](int k) { return (double(k) / (n - 1) * 2 - 1) * reach; };
  // Two objects at most: a and b.
  const int a = ids[0];
  int b = a;
  for (int k = 0; k < n * n; ++k) {
    if (ids[k] == a) continue;
    if (b != a && ids[k] != b) return std::nullopt;
    b = ids[k];
  }
  if (b == a) return std::nullopt;  // one object over the whole footprint: no edge

  std::vector<Vec2d> crossings;
  auto cross = [&](int i0, int j0, int i1, int j1) -> bool {
    const int id0 = ids[j0 * n + i0], id1 = ids[j1 * n + i1];
    if (id0 == id1) return true;
    Vec2d lo{offset(i0), offset(j0)}, hi{offset(i1), offset(j1)};
    for (int s = 0; s < settings.bisection_steps; ++s) {
      const Vec2d mid{0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y)};
      const int id = id_at(mid.x, mid.y);
      if (id == id0)
        lo = mid;
      else if (id == id1)
        hi = mid;
      else
        return false;  // a third object between two probes
    }
    crossings.push_back({0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y)});
    return true;
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i + 1 < n && !cross(i, j, i + 1, j)) return std::nullopt;
      if (j + 1 < n && !cross(i, j, i, j + 1)) return std::nullopt;
    }
  if (crossings.size() < 2) return std::nullopt;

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
      const int side = (d > 0 ? 1 : -1) * (ids[j * n + i] == a ? 1 : -1);
      if (side_a == 0) side_a = side;
      if (side != side_a) return std::nullopt;
    }
  return normal;
}

}  // namespace vg
