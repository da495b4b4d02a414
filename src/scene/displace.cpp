#include "scene/displace.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/rng.h"

namespace vg {

ShapeData displace_along_normals(ShapeData s, double amplitude, uint64_t seed) {
  if (!(amplitude >= 0 && amplitude < 1))
    throw std::invalid_argument("displacement amplitude must be in [0, 1) (object units)");
  if (s.normals.empty()) set_smooth_normals(s);
  // Group vertices by exact position: sort their indices lexicographically, then runs of equal points share
  // the run's smallest index (stable sort) as their representative.
  std::vector<uint32_t> order(s.positions.size());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t i) {
    return std::array<double, 3>{s.positions[i].x, s.positions[i].y, s.positions[i].z};
  };
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  std::vector<Vec3d> moved = s.positions;
  for (size_t begin = 0; begin < order.size();) {
    size_t end = begin + 1;
    while (end < order.size() && key(order[end]) == key(order[begin])) ++end;
    Vec3d n(0.0);
    for (size_t k = begin; k < end; ++k) n += s.normals[order[k]];
    const double u = 2 * hash_uniform(seed, order[begin], 0) - 1;
    const Vec3d offset = length(n) > 0 ? normalize(n) * (amplitude * u) : Vec3d(0.0);
    for (size_t k = begin; k < end; ++k) moved[order[k]] = s.positions[order[k]] + offset;
    begin = end;
  }
  s.positions = std::move(moved);
  set_smooth_normals(s);
  return s;
}

}  // namespace vg
