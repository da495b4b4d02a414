#include "scene/scene.h"

#include <algorithm>
#include <stdexcept>

namespace vg {

namespace {
template <class Items>
int find_by_name(const Items& items, const std::string& name) {
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return int(i);
  return -1;
}
}  // namespace

int Scene::find_mesh(const std::string& name) const { return find_by_name(meshes, name); }
int Scene::find_material(const std::string& name) const { return find_by_name(materials, name); }
int Scene::find_emitter(const std::string& name) const { return find_by_name(emitters, name); }

size_t Scene::triangle_count() const {
  size_t n = 0;
  for (const auto& m : meshes) n += m.triangles.size();
  return n;
}

size_t Scene::edge_count() const {
  size_t count = 0;
  std::vector<uint64_t> keys;
  for (const Mesh& m : meshes) {
    keys.clear();
    keys.reserve(3 * m.triangles.size());
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const uint64_t a = t[k], b = t[(k + 1) % 3];
        keys.push_back(std::min(a, b) << 32 | std::max(a, b));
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

}  // namespace vg
