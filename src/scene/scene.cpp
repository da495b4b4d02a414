#include "scene/scene.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <stdexcept>

namespace vg {

namespace {
template <class Items>
int find_by_name(const Items& items, const std::string& name) {
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return int(i);
  return -1;
}
// Shortest round-trip text of a number (0.5, not 0.500000).
std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  for (int digits = 1; digits <= 17; ++digits) {
    char shorter[32];
    std::snprintf(shorter, sizeof shorter, "%.*g", digits, x);
    if (std::strtod(shorter, nullptr) == x) return shorter;
  }
  return buf;
}
}  // namespace

std::string FilterSpec::describe() const {
  switch (type) {
    case FilterType::kBox:
      return "box";
    case FilterType::kTent:
      return "tent (radius " + number_text(radius) + ")";
    case FilterType::kGaussian:
      return "gaussian (stddev " + number_text(stddev) + ", radius " + number_text(radius) + ")";
  }
  return "";
}

int Scene::find_mesh(const std::string& name) const { return find_by_name(meshes, name); }
int Scene::find_material(const std::string& name) const { return find_by_name(materials, name); }

int Scene::require_mesh(const std::string& name) const {
  const int m = find_mesh(name);
  if (m < 0) throw std::runtime_error(path + ": no object '" + name + "'");
  return m;
}

int Scene::require_material(const std::string& name) const {
  const int m = find_material(name);
  if (m < 0) throw std::runtime_error(path + ": no material '" + name + "'");
  return m;
}
int Scene::find_emitter(const std::string& name) const { return find_by_name(emitters, name); }

size_t Scene::triangle_count() const {
  size_t n = 0;
  for (const auto& m : meshes) n += m.triangles.size();
  return n;
}

std::vector<uint32_t> weld_coincident_vertices(const std::vector<Vec3d>& P) {
  // Sorting the indices by position finds every group in O(n log n), with no node allocations.
  std::vector<uint32_t> order(P.size()), rep(P.size());
  for (uint32_t i = 0; i < P.size(); ++i) order[i] = i;
  auto key = [&](uint32_t i) { return std::array<double, 3>{P[i].x, P[i].y, P[i].z}; };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const auto ka = key(a), kb = key(b);
    return ka != kb ? ka < kb : a < b;
  });
  for (size_t k = 0; k < order.size(); ++k)
    rep[order[k]] = (k > 0 && key(order[k]) == key(order[k - 1])) ? rep[order[k - 1]] : order[k];
  return rep;
}

size_t Scene::edge_count() const {
  size_t count = 0;
  std::vector<uint64_t> keys;
  for (const Mesh& m : meshes) {
    const std::vector<uint32_t> rep = weld_coincident_vertices(m.positions);
    keys.clear();
    keys.reserve(3 * m.triangles.size());
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const uint64_t a = rep[t[k]], b = rep[t[(k + 1) % 3]];
        if (a != b) keys.push_back(std::min(a, b) << 32 | std::max(a, b));
      }
    std::sort(keys.begin(), keys.end());
    count += size_t(std::unique(keys.begin(), keys.end()) - keys.begin());
  }
  return count;
}

void prepare_emitters(Scene& scene) {
  for (auto& e : scene.emitters) {
    if (!e.is_area()) continue;
    const Mesh& mesh = scene.meshes.at(e.mesh);
    e.triangle_cdf.clear();
    double sum = 0;
    for (const auto& t : mesh.triangles) {
      const Vec3d &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
      sum += 0.5 * length(cross(b - a, c - a));
      e.triangle_cdf.push_back(sum);
    }
    if (!(sum > 0)) throw std::runtime_error("emitter '" + e.name + "' has zero area");
    for (double& v : e.triangle_cdf) v /= sum;
    e.total_area = sum;
  }
}

void apply_size(Scene& scene, const std::string& size) {
  if (size.empty()) return;
  std::smatch m;
  if (!std::regex_match(size, m, std::regex(R"((\d{1,5})x(\d{1,5}))")))
    throw std::runtime_error("--size: expected WxH, e.g. 64x64, got '" + size + "'");
  int w = std::stoi(m[1]), h = std::stoi(m[2]);
  if (w < 1 || h < 1 || w > 8192 || h > 8192)
    throw std::runtime_error("--size: width and height must be between 1 and 8192, got '" + size + "'");
  scene.camera.width = w, scene.camera.height = h;
}

}  // namespace vg
