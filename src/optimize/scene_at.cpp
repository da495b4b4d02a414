#include "optimize/scene_at.h"

#include <cstdio>
#include <stdexcept>

#include "core/hash.h"
#include "scene/scene_loader.h"

namespace vg {

void check_fit_parameter(const Parameter& p) {
  if (p.kind != ParamKind::kObjectTranslate && p.kind != ParamKind::kObjectRotate &&
      p.kind != ParamKind::kObjectScale && p.kind != ParamKind::kHeightControl &&
      p.kind != ParamKind::kDisplaceControl && p.kind != ParamKind::kAlbedoTexel)
    throw std::runtime_error("parameter '" + p.name +
                             "': optimize fits object poses (<object>.translate.*, .rotate.*, .scale), "
                             "heightfield and displacement controls (<object>.height.*, .displace.*) and "
                             "albedo texels (<material>.albedo.<i>.<j>) only");
}

Scene scene_at(const Scene& base, const std::vector<Parameter>& ps, const std::vector<double>& x) {
  if (ps.size() != x.size()) throw std::invalid_argument("scene_at: one value per parameter");
  SceneState<double> state = lift<double>(base);
  apply_parameters(base, ps, x, state);
  Scene s = base;
  for (size_t m = 0; m < s.meshes.size(); ++m) {
    s.meshes[m].positions = state.positions[m];
    if (!s.meshes[m].normals.empty()) s.meshes[m].normals = state.normals[m];
  }
  for (size_t i = 0; i < s.materials.size(); ++i) {
    Material& m = s.materials[i];
    const MaterialState<double>& ms = state.materials[i];
    m.albedo = ms.albedo, m.specular = ms.specular, m.roughness = ms.roughness, m.ior = ms.ior;
    if (!ms.texels.empty()) m.texture.texels = ms.texels;
  }
  for (size_t i = 0; i < s.emitters.size(); ++i) {
    s.emitters[i].radiance = state.emitters[i].radiance;
    s.emitters[i].position = state.emitters[i].position;
  }
  const Vec3d camera_move = state.camera.origin - s.camera.origin;  // a translation: the view keeps its aim
  s.camera.origin += camera_move, s.camera.target += camera_move;
  for (size_t i = 0; i < ps.size(); ++i)
    if (ps[i].kind == ParamKind::kObjectTranslate) s.meshes[ps[i].target].centre[ps[i].axis] += x[i];
  // Another scene: cached references of the base must not be read for it (reference_key hashes this).
  std::string moved;
  for (size_t i = 0; i < ps.size(); ++i) moved += ps[i].name + "=" + std::to_string(x[i]) + ";";
  char exact[32];
  for (double v : x) std::snprintf(exact, sizeof exact, "%a;", v), moved += exact;
  if (!ps.empty()) s.content_hash = fnv1a(moved, base.content_hash);
  prepare_emitters(s);
  return s;
}

}  // namespace vg
