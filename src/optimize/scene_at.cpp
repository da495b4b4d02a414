#include "optimize/scene_at.h"

#include <stdexcept>

namespace vg {

namespace {
// The order scene_at applies parameters in: shape, then rotation and scale, then translation.
int stage_of(const Parameter& p) {
  return p.kind == ParamKind::kHeightControl ? 0 : p.kind == ParamKind::kObjectTranslate ? 2 : 1;
}
}  // namespace

void check_fit_parameter(const Parameter& p) {
  if (p.kind != ParamKind::kObjectTranslate && p.kind != ParamKind::kObjectRotate &&
      p.kind != ParamKind::kObjectScale && p.kind != ParamKind::kHeightControl)
    throw std::runtime_error("parameter '" + p.name +
                             "': optimize fits object poses (<object>.translate.*, .rotate.*, .scale) and "
                             "heightfield controls (<object>.height.*) only");
}

Scene scene_at(const Scene& base, const std::vector<Parameter>& ps, const std::vector<double>& x) {
  if (ps.size() != x.size()) throw std::invalid_argument("scene_at: one value per parameter");
  SceneState<double> state = lift<double>(base);
  for (int pass = 0; pass < 3; ++pass)
    for (size_t i = 0; i < ps.size(); ++i) {
      check_fit_parameter(ps[i]);
      if (stage_of(ps[i]) == pass) apply_parameter(base, ps[i], x[i], state);
    }
  Scene s = base;
  for (size_t m = 0; m < s.meshes.size(); ++m) {
    s.meshes[m].positions = state.positions[m];
    if (!s.meshes[m].normals.empty()) s.meshes[m].normals = state.normals[m];
  }
  for (size_t i = 0; i < ps.size(); ++i)
    if (ps[i].kind == ParamKind::kObjectTranslate) s.meshes[ps[i].target].centre[ps[i].axis] += x[i];
  prepare_emitters(s);
  return s;
}

}  // namespace vg
