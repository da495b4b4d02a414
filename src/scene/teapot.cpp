#include "scene/teapot.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vg {

std::vector<BezierPatch> parse_bezier_patches(std::string_view text) {
  std::vector<BezierPatch> patches;
  int expected = -1, line_no = 0, points = 16;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("Bézier patch data, line " + std::to_string(line_no) + ": " + what);
  };
  for (size_t pos = 0; pos < text.size();) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    std::istringstream in{std::string(text.substr(pos, end - pos))};
    pos = end + 1;
    ++line_no;
    std::string word;
    if (!(in >> word) || word[0] == '#') continue;
    if (word == "patches") {
      if (expected >= 0 || !(in >> expected) || expected < 1) fail("expected one \"patches N\" (N >= 1)");
    } else if (word == "patch") {
      if (expected < 0) fail("\"patch\" before \"patches N\"");
      if (points != 16) fail("the previous patch has " + std::to_string(points) + " points, not 16");
      patches.emplace_back();
      points = 0;
    } else {
      if (patches.empty() || points == 16) fail("a point outside a patch");
      std::istringstream xyz{in.str()};
      Vec3d& p = patches.back()[points++];
      std::string rest;
      if (!(xyz >> p.x >> p.y >> p.z) || (xyz >> rest) || !std::isfinite(p.x + p.y + p.z))
        fail("expected three finite numbers \"x y z\"");
    }
  }
  if (points != 16) fail("the last patch has " + std::to_string(points) + " points, not 16");
  if (int(patches.size()) != expected)
    fail("\"patches " + std::to_string(expected) + "\" but " + std::to_string(patches.size()) + " patches");
  return patches;
}

namespace {

// Exactly {1, 0, 0, 0} at t = 0 and {0, 0, 0, 1} at t = 1, so patch borders reproduce their control curve's
// arithmetic bit for bit wherever two patches run the same way along it.
std::array<double, 4> bernstein(double t) {
  const double s = 1 - t;
  return {s * s * s, 3 * t * s * s, 3 * t * t * s, t * t * t};
}

// Merges border vertices closer than `tol`, looking in the 27 grid cells (of size tol) around each point.
// Only borders can coincide: where patches meet, and where a border row collapses to a pole.
class Welder {
 public:
  explicit Welder(double tol) : tol_(tol) {}
  uint32_t add(const Vec3d& x, std::vector<Vec3d>& positions) {
    const std::array<int64_t, 3> c = {int64_t(std::floor(x.x / tol_)), int64_t(std::floor(x.y / tol_)),
                                      int64_t(std::floor(x.z / tol_))};
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells_.end()) continue;
          for (uint32_t i : it->second)
            if (length(positions[i] - x) <= tol_) return i;
        }
    positions.push_back(x);
    cells_[c].push_back(uint32_t(positions.size() - 1));
    return uint32_t(positions.size() - 1);
  }

 private:
  double tol_;
  std::map<std::array<int64_t, 3>, std::vector<uint32_t>> cells_;
};

// Flips per patch so that every border edge shared by two patches is traversed in opposite directions
// (consistent orientation); `component` numbers the shells of patches joined by shared edges. `id` holds each
// patch's welded (n+1)² grid. The directed border edges are those of the triangles (a, b, c), (a, c, d) of
// the quads a = (i, j), b = (i, j+1), c = (i+1, j+1), d = (i+1, j).
std::vector<bool> orient_patches(const std::vector<std::vector<uint32_t>>& id, int n,
                                 std::vector<int>& component) {
  const size_t side = n + 1;
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<int, bool>>> users;  // edge -> (patch, a < b)
  for (int p = 0; p < int(id.size()); ++p) {
    auto at = [&](int i, int j) { return id[p][i * side + j]; };
    auto add = [&](uint32_t a, uint32_t b) {
      if (a != b) users[std::minmax(a, b)].push_back({p, a < b});
    };
    for (int k = 0; k < n; ++k) {
      add(at(0, k), at(0, k + 1));
      add(at(k, n), at(k + 1, n));
      add(at(n, k + 1), at(n, k));
      add(at(k + 1, 0), at(k, 0));
    }
  }
  std::vector<std::vector<std::pair<int, bool>>> next(id.size());  // (neighbour, must flip relative to it)
  for (const auto& [edge, u] : users) {
    if (u.size() > 2) throw std::runtime_error("Bézier patches: an edge shared by more than two patches");
    if (u.size() == 2 && u[0].first != u[1].first) {
      next[u[0].first].push_back({u[1].first, u[0].second == u[1].second});
      next[u[1].first].push_back({u[0].first, u[0].second == u[1].second});
    }
  }
  std::vector<int> flip(id.size(), -1);
  component.assign(id.size(), -1);
  int shells = 0;
  for (size_t root = 0; root < id.size(); ++root) {
    if (flip[root] >= 0) continue;
    std::queue<int> todo;
    todo.push(int(root));
    flip[root] = 0;
    component[root] = shells;
    for (; !todo.empty(); todo.pop())
      for (auto [q, relative] : next[todo.front()]) {
        const int want = flip[todo.front()] ^ int(relative);
        if (flip[q] >= 0 && flip[q] != want)
          throw std::runtime_error("Bézier patches: the surface cannot be oriented consistently");
        if (flip[q] < 0) flip[q] = want, component[q] = shells, todo.push(q);
      }
    ++shells;
  }
  return std::vector<bool>(flip.begin(), flip.end());
}

// Shells that touch at a point only must not share that vertex: it would be non-manifold (no edge sampling,
// no subdivision), and so would welding it back by position, as edge extraction does. In the teapot the
// handle's lower end passes through the body's seam vertex (−2, 0, 0.9). The shell with fewer patches gets
// its own copy, moved by `shift` towards the other shell's control-point centroid (into the body).
void separate_touching_shells(const std::vector<BezierPatch>& patches, const std::vector<int>& component,
                              int n, double shift, std::vector<std::vector<uint32_t>>& id,
                              std::vector<Vec3d>& positions) {
  const int shells = 1 + *std::max_element(component.begin(), component.end());
  std::vector<int> patch_count(shells, 0);
  std::vector<Vec3d> centre(shells, Vec3d(0.0));
  for (size_t p = 0; p < patches.size(); ++p) {
    ++patch_count[component[p]];
    for (const Vec3d& q : patches[p]) centre[component[p]] += q;
  }
  for (int c = 0; c < shells; ++c) centre[c] = centre[c] / (16.0 * patch_count[c]);
  const size_t side = n + 1;
  auto on_border = [&](size_t k) {
    return k / side == 0 || k % side == 0 || k / side == side - 1 || k % side == side - 1;
  };
  std::map<uint32_t, int> owner;  // border vertex -> the shell with most patches among its users
  for (size_t p = 0; p < patches.size(); ++p)
    for (size_t k = 0; k < side * side; ++k) {
      if (!on_border(k)) continue;
      auto [it, fresh] = owner.emplace(id[p][k], component[p]);
      if (!fresh && patch_count[component[p]] > patch_count[it->second]) it->second = component[p];
    }
  std::map<std::pair<uint32_t, int>, uint32_t> copy;  // (vertex, shell) -> that shell's own vertex
  for (size_t p = 0; p < patches.size(); ++p)
    for (size_t k = 0; k < side * side; ++k) {
      const uint32_t v = id[p][k];
      if (!on_border(k) || owner[v] == component[p]) continue;
      auto it = copy.find({v, component[p]});
      if (it == copy.end()) {
        const Vec3d moved = positions[v] + normalize(centre[owner[v]] - positions[v]) * shift;
        positions.push_back(moved);
        it = copy.emplace(std::pair{v, component[p]}, uint32_t(positions.size() - 1)).first;
      }
      id[p][k] = it->second;
    }
}

// The flux of (x − centroid) through a closed shell is 3 × its volume, positive when the normals point out.
// The teapot's shells are open (rim, lid, the tubes' ends) but close enough for the sign: flip a shell whose
// flux is negative.
void orient_shells_outwards(const std::vector<int>& shell_of, ShapeData& s) {
  const int shells = 1 + *std::max_element(shell_of.begin(), shell_of.end());
  std::vector<Vec3d> centroid(shells, Vec3d(0.0));
  std::vector<double> area(shells, 0.0), flux(shells, 0.0);
  auto corners = [&](const std::array<uint32_t, 3>& t) {
    return std::array<Vec3d, 3>{s.positions[t[0]], s.positions[t[1]], s.positions[t[2]]};
  };
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const auto [a, b, c] = corners(s.triangles[t]);
    const double w = length(cross(b - a, c - a));
    centroid[shell_of[t]] += (a + b + c) * (w / 3);
    area[shell_of[t]] += w;
  }
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const auto [a, b, c] = corners(s.triangles[t]);
    const Vec3d centre = centroid[shell_of[t]] / area[shell_of[t]];
    flux[shell_of[t]] += dot((a + b + c) / 3.0 - centre, cross(b - a, c - a));
  }
  for (size_t t = 0; t < s.triangles.size(); ++t)
    if (flux[shell_of[t]] < 0) std::swap(s.triangles[t][1], s.triangles[t][2]);
}

}  // namespace

Vec3d eval_bezier_patch(const BezierPatch& p, double u, double v) {
  const auto bu = bernstein(u), bv = bernstein(v);
  Vec3d x(0.0);
  for (int r = 0; r < 4; ++r) {
    Vec3d row(0.0);
    for (int c = 0; c < 4; ++c) row += p[4 * r + c] * bv[c];
    x += row * bu[r];
  }
  return x;
}

ShapeData tessellate_bezier_patches(const std::vector<BezierPatch>& patches, int n) {
  if (n < 1) throw std::invalid_argument("Bézier tessellation needs at least one quad per patch side");
  Vec3d lo(1e300), hi(-1e300);
  for (const auto& patch : patches)
    for (const Vec3d& q : patch)
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], q[c]), hi[c] = std::max(hi[c], q[c]);
  // Far above the rounding of the evaluation (~1e-16 relative), far below the shortest edge of the teapot at
  // n = 256 (~1e-5 of its size, next to the poles).
  const double size = length(hi - lo);
  Welder welder(1e-9 * size);
  ShapeData s;
  const size_t side = n + 1;
  std::vector<std::vector<uint32_t>> id(patches.size(), std::vector<uint32_t>(side * side));
  for (size_t p = 0; p < patches.size(); ++p)
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const Vec3d x = eval_bezier_patch(patches[p], double(i) / n, double(j) / n);
        if (i == 0 || j == 0 || i == n || j == n) {
          id[p][i * side + j] = welder.add(x, s.positions);
        } else {
          s.positions.push_back(x);
          id[p][i * side + j] = uint32_t(s.positions.size() - 1);
        }
      }
  std::vector<int> component;
  const std::vector<bool> flip = orient_patches(id, n, component);
  separate_touching_shells(patches, component, n, 1e-7 * size, id, s.positions);
  std::vector<int> shell_of;  // per triangle
  for (size_t p = 0; p < patches.size(); ++p)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const uint32_t a = id[p][i * side + j], b = id[p][i * side + j + 1],
                       c = id[p][(i + 1) * side + j + 1], d = id[p][(i + 1) * side + j];
        for (std::array<uint32_t, 3> t :
             {std::array<uint32_t, 3>{a, b, c}, std::array<uint32_t, 3>{a, c, d}}) {
          if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // collapsed onto a pole
          if (flip[p]) std::swap(t[1], t[2]);
          s.triangles.push_back(t);
          shell_of.push_back(component[p]);
        }
      }
  orient_shells_outwards(shell_of, s);
  set_smooth_normals(s);
  return s;
}

ShapeData make_teapot(int resolution) {
  static const std::vector<BezierPatch> patches = parse_bezier_patches(teapot_patch_text());
  return tessellate_bezier_patches(patches, resolution);
}

}  // namespace vg
