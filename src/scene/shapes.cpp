#include "scene/shapes.h"

#include <cmath>
#include <map>
#include <stdexcept>

namespace vg {

ShapeData make_rectangle() {
  ShapeData s;
  s.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  s.normals.assign(4, Vec3d(0, 0, 1));
  s.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  s.normals.clear();  // flat: the geometric normal is exact
  return s;
}

ShapeData make_disk(int segments, int rings) {
  ShapeData s;
  s.positions.push_back({0, 0, 0});
  s.uvs.push_back({0, 0});
  for (int r = 1; r <= rings; ++r)
    for (int k = 0; k < segments; ++k) {
      double radius = double(r) / rings, phi = 2 * kPi * k / segments;
      s.positions.push_back({radius * std::cos(phi), radius * std::sin(phi), 0});
      s.uvs.push_back({radius, double(k) / segments});
    }
  auto ring_vertex = [&](int r, int k) { return uint32_t(1 + (r - 1) * segments + (k % segments)); };
  for (int k = 0; k < segments; ++k) s.triangles.push_back({0, ring_vertex(1, k), ring_vertex(1, k + 1)});
  for (int r = 1; r < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      uint32_t a = ring_vertex(r, k), b = ring_vertex(r, k + 1), c = ring_vertex(r + 1, k),
               d = ring_vertex(r + 1, k + 1);
      s.triangles.push_back({a, c, d});
      s.triangles.push_back({a, d, b});
    }
  return s;
}

ShapeData make_cube() {
  ShapeData s;
  for (int i = 0; i < 8; ++i)
    s.positions.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0});
  // Faces as quads (counter-clockwise seen from outside), split into two triangles each.
  const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.triangles.push_back({q[0], q[1], q[2]});
    s.triangles.push_back({q[0], q[2], q[3]});
  }
  return s;
}

namespace {

struct Icosahedron {
  std::vector<Vec3d> v;
  std::vector<std::array<uint32_t, 3>> f;
};

Icosahedron unit_icosahedron() {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3d> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = normalize(p);
  std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  return {v, f};
}

}  // namespace

ShapeData make_icosphere(int subdivisions) {
  ShapeData s;
  Icosahedron ico = unit_icosahedron();  // named, not a structured binding: lambdas capture it (clang 14)
  std::vector<Vec3d>& v = ico.v;
  std::vector<std::array<uint32_t, 3>>& f = ico.f;
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoint;
    auto mid = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back(normalize((v[a] + v[b]) * 0.5));
      return midpoint[key] = uint32_t(v.size() - 1);
    };
    std::vector<std::array<uint32_t, 3>> next;
    next.reserve(f.size() * 4);
    for (const auto& tri : f) {
      uint32_t a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f.swap(next);
  }
  s.positions = v;
  s.normals = v;
  s.triangles = f;
  return s;
}

ShapeData make_geodesic_sphere(int frequency) {
  const Icosahedron ico = unit_icosahedron();
  const std::vector<Vec3d>& corner = ico.v;
  const std::vector<std::array<uint32_t, 3>>& faces = ico.f;
  const int n = frequency;
  ShapeData s;
  s.positions = corner;
  // Vertices on an icosahedron edge are shared by its two faces: key them by (lower corner, upper corner,
  // steps from the lower one) and compute them from that key, so both faces get the same bits.
  std::map<std::array<uint32_t, 3>, uint32_t> on_edge;
  auto edge_vertex = [&](uint32_t a, uint32_t b, int k) {  // k steps from a towards b, 0 < k < n
    if (a > b) std::swap(a, b), k = n - k;
    const std::array<uint32_t, 3> key{a, b, uint32_t(k)};
    auto it = on_edge.find(key);
    if (it != on_edge.end()) return it->second;
    s.positions.push_back(normalize(corner[a] * double(n - k) + corner[b] * double(k)));
    return on_edge[key] = uint32_t(s.positions.size() - 1);
  };
  for (const auto& tri : faces) {
    // Grid point (i, j): barycentric weights (n − i − j, i, j) over the corners (A, B, C).
    std::vector<uint32_t> id((n + 1) * (n + 1));
    auto at = [&](int i, int j) -> uint32_t& { return id[i * (n + 1) + j]; };
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const int w = n - i - j;
        if (w == n)
          at(i, j) = tri[0];
        else if (i == n)
          at(i, j) = tri[1];
        else if (j == n)
          at(i, j) = tri[2];
        else if (j == 0)
          at(i, j) = edge_vertex(tri[0], tri[1], i);
        else if (i == 0)
          at(i, j) = edge_vertex(tri[0], tri[2], j);
        else if (w == 0)
          at(i, j) = edge_vertex(tri[1], tri[2], j);
        else {
          s.positions.push_back(normalize(corner[tri[0]] * double(w) + corner[tri[1]] * double(i) +
                                          corner[tri[2]] * double(j)));
          at(i, j) = uint32_t(s.positions.size() - 1);
        }
      }
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        s.triangles.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
        if (i + j + 1 < n) s.triangles.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
  }
  s.normals = s.positions;
  return s;
}

ShapeData make_uv_sphere(int segments, int rings) {
  ShapeData s;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= segments; ++i) {
      const double u = double(i) / segments, v = double(j) / rings;
      // The seam's second column and the poles repeat positions exactly (sin π is not 0 in floating
      // point), so that welding finds them: no open edge at the seam or at a pole.
      const double phi = 2 * kPi * ((i == segments ? 0.0 : u) - 0.5), theta = kPi * v;
      const Vec3d p = j == 0       ? Vec3d(0, 0, 1)
                      : j == rings ? Vec3d(0, 0, -1)
                                   : Vec3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                           std::cos(theta));
      s.positions.push_back(p);
      s.normals.push_back(p);
      s.uvs.push_back({u, v});
    }
  auto at = [&](int i, int j) { return uint32_t(j * (segments + 1) + i); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      // Counter-clockwise seen from outside; the quads touching a pole are triangles.
      if (j > 0) s.triangles.push_back({a, d, b});
      if (j + 1 < rings) s.triangles.push_back({b, d, c});
    }
  return s;
}

ShapeData make_cylinder(int segments, bool capped) {
  ShapeData s;
  for (int k = 0; k < segments; ++k) {
    double phi = 2 * kPi * k / segments;
    Vec3d n(std::cos(phi), std::sin(phi), 0);
    s.positions.push_back({n.x, n.y, -1});
    s.positions.push_back({n.x, n.y, 1});
    s.normals.push_back(n);
    s.normals.push_back(n);
    s.uvs.push_back({double(k) / segments, 0});
    s.uvs.push_back({double(k) / segments, 1});
  }
  for (int k = 0; k < segments; ++k) {
    uint32_t a = 2 * k, b = 2 * k + 1, c = 2 * ((k + 1) % segments), d = c + 1;
    s.triangles.push_back({a, c, d});
    s.triangles.push_back({a, d, b});
  }
  if (capped)
    for (int side = 0; side < 2; ++side) {
      double z = side ? 1.0 : -1.0;
      uint32_t centre = uint32_t(s.positions.size());
      s.positions.push_back({0, 0, z});
      s.normals.push_back({0, 0, z});
      s.uvs.push_back({0.5, 0.5});
      for (int k = 0; k < segments; ++k) {
        double phi = 2 * kPi * k / segments;
        s.positions.push_back({std::cos(phi), std::sin(phi), z});
        s.normals.push_back({0, 0, z});
        s.uvs.push_back({0.5 + 0.5 * std::cos(phi), 0.5 + 0.5 * std::sin(phi)});
      }
      for (int k = 0; k < segments; ++k) {
        uint32_t a = centre + 1 + k, b = centre + 1 + (k + 1) % segments;
        if (side)
          s.triangles.push_back({centre, a, b});
        else
          s.triangles.push_back({centre, b, a});
      }
    }
  return s;
}

ShapeData make_heightfield(int nx, int ny, const std::vector<double>& heights) {
  if (nx < 2 || ny < 2 || heights.size() != size_t(nx) * ny)
    throw std::invalid_argument("heightfield needs nx, ny >= 2 and nx * ny heights");
  ShapeData s;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double u = double(i) / (nx - 1), v = double(j) / (ny - 1);
      s.positions.push_back({2 * u - 1, 2 * v - 1, heights[size_t(j) * nx + i]});
      s.uvs.push_back({u, v});
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      uint32_t a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      s.triangles.push_back({a, b, d});
      s.triangles.push_back({a, d, c});
    }
  set_smooth_normals(s);
  return s;
}

void set_smooth_normals(ShapeData& s) {
  // The cross product's length is twice the triangle's area: summing it weights each face by its area.
  s.normals.assign(s.positions.size(), Vec3d(0.0));
  for (const auto& t : s.triangles) {
    Vec3d n = cross(s.positions[t[1]] - s.positions[t[0]], s.positions[t[2]] - s.positions[t[0]]);
    for (uint32_t i : t) s.normals[i] += n;
  }
  for (auto& n : s.normals) n = normalize(n);
}

}  // namespace vg
