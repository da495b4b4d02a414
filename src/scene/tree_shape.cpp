#include "scene/tree_shape.h"

#include <cmath>
#include <vector>

#include "core/rng.h"

namespace vg {

namespace {

struct Branch {
  Vec3d base, dir;  // dir: unit axis
  double length, r0, r1;
};

// A right-handed orthonormal frame (t1, t2, n) around the unit vector n.
std::pair<Vec3d, Vec3d> frame_around(const Vec3d& n) {
  const Vec3d helper = std::abs(n.z) < 0.9 ? Vec3d(0, 0, 1) : Vec3d(1, 0, 0);
  const Vec3d t1 = normalize(cross(helper, n));
  return {t1, cross(n, t1)};
}

Vec3d uniform_direction(double u0, double u1) {
  const double z = 1 - 2 * u0, r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * u1;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Breadth first, so branch b's children are kTreeChildren · b + 1 … and the last kTreeTips are the tips.
std::vector<Branch> grow_branches(uint64_t seed) {
  std::vector<Branch> branches = {{Vec3d(0.0), Vec3d(0, 0, 1), 0.9, 0.06, 0.04}};
  for (size_t b = 0; branches.size() < size_t(kTreeBranches); ++b) {
    const Branch parent = branches[b];
    const auto [t1, t2] = frame_around(parent.dir);
    for (int k = 0; k < kTreeChildren; ++k) {
      const uint64_t id = branches.size();
      auto u = [&](uint32_t d) { return hash_uniform(seed, id, d); };
      // Children spread over the upper part of the parent and around it, tilted 30–60° outwards, and bent
      // towards the sky a little, as trees grow towards light.
      const double along = 0.55 + 0.45 * (k + u(0)) / kTreeChildren;
      const double phi = 2 * kPi * (k + 0.5 * u(1)) / kTreeChildren + 2.4 * double(b);
      const double tilt = deg_to_rad(30 + 30 * u(2));
      const Vec3d side = t1 * std::cos(phi) + t2 * std::sin(phi);
      const Vec3d dir = normalize(parent.dir * std::cos(tilt) + side * std::sin(tilt) + Vec3d(0, 0, 0.25));
      const double r_at = parent.r0 + (parent.r1 - parent.r0) * along;
      branches.push_back({parent.base + parent.dir * (parent.length * along), dir,
                          parent.length * (0.6 + 0.15 * u(3)), 0.7 * r_at, 0.45 * r_at});
    }
  }
  return branches;
}

void add_tube(const Branch& br, ShapeData& s) {
  const auto [t1, t2] = frame_around(br.dir);
  const uint32_t first = uint32_t(s.positions.size());
  const Vec3d top = br.base + br.dir * br.length;
  for (int k = 0; k < kTreeSegments; ++k) {
    const double phi = 2 * kPi * k / kTreeSegments;
    const Vec3d radial = t1 * std::cos(phi) + t2 * std::sin(phi);
    // Normal of the cone frustum: perpendicular to its slanted side.
    const Vec3d n = normalize(radial * br.length - br.dir * (br.r1 - br.r0));
    s.positions.push_back(br.base + radial * br.r0);
    s.positions.push_back(top + radial * br.r1);
    s.normals.push_back(n);
    s.normals.push_back(n);
  }
  for (int k = 0; k < kTreeSegments; ++k) {
    const uint32_t a = first + 2 * k, b = a + 1, c = first + 2 * ((k + 1) % kTreeSegments), d = c + 1;
    s.triangles.push_back({a, c, d});  // outwards, since (t1, t2, dir) is right-handed
    s.triangles.push_back({a, d, b});
  }
}

void add_leaf(const Branch& tip, uint64_t seed, uint64_t leaf, ShapeData& s) {
  // Leaf numbers live above the branch numbers in the same hash, so no leaf reuses a branch's numbers.
  auto u = [&](uint32_t d) { return hash_uniform(seed, (uint64_t(1) << 40) + leaf, d); };
  const double r = 0.2 * std::cbrt(u(0));
  const Vec3d centre =
      tip.base + tip.dir * (tip.length * (0.3 + 0.7 * u(1))) + uniform_direction(u(2), u(3)) * r;
  const Vec3d n = uniform_direction(u(4), u(5));
  const auto [t1, t2] = frame_around(n);
  const double psi = 2 * kPi * u(6);
  const Vec3d along = (t1 * std::cos(psi) + t2 * std::sin(psi)) * 0.025, across = cross(n, along) * 0.5;
  const uint32_t first = uint32_t(s.positions.size());
  for (const Vec3d& p : {centre - along, centre - across, centre + along, centre + across}) {
    s.positions.push_back(p);
    s.normals.push_back(n);  // (−along, −across, +along) turn counter-clockwise about n
  }
  s.triangles.push_back({first, first + 1, first + 2});
  s.triangles.push_back({first, first + 2, first + 3});
}

}  // namespace

ShapeData make_tree(int leaves, uint64_t seed) {
  const std::vector<Branch> branches = grow_branches(seed);
  ShapeData s;
  const size_t vertices = size_t(2 * kTreeSegments) * kTreeBranches + 4 * size_t(leaves);
  s.positions.reserve(vertices);
  s.normals.reserve(vertices);
  s.triangles.reserve(size_t(2 * kTreeSegments) * kTreeBranches + 2 * size_t(leaves));
  for (const Branch& b : branches) add_tube(b, s);
  for (int k = 0; k < leaves; ++k) add_leaf(branches[kTreeBranches - kTreeTips + k % kTreeTips], seed, k, s);
  return s;
}

}  // namespace vg
