#include "optimize/surface_stages.h"

#include <cmath>
#include <stdexcept>

#include "optimize/scene_at.h"
#include "render/albedo_texture.h"
#include "scene/json_reader.h"
#include "scene/scene_loader.h"

namespace vg {

namespace {

int mesh_of(const Scene& scene, const std::string& object) {
  const int m = scene.find_mesh(object);
  if (m < 0) throw std::runtime_error(scene.path + ": no object '" + object + "'");
  return m;
}

int material_of(const Scene& scene, const std::string& material) {
  const int m = scene.find_material(material);
  if (m < 0) throw std::runtime_error(scene.path + ": no material '" + material + "'");
  return m;
}

MaterialState<double> texture_state(const Material& m) {
  MaterialState<double> s;
  s.albedo = m.albedo;
  s.texels = m.texture.texels;
  s.texture_nx = m.texture.nx, s.texture_ny = m.texture.ny;
  return s;
}

// The stage's start values from the surface and texture the previous stage ended at (`coarse`): each node's
// displacement and each texel's offset from the file's value, evaluated where the new node or texel centre
// is.
std::vector<double> refined_start(const Scene& coarse, const Scene& fine, const SurfaceStages& st,
                                  const std::vector<double>& coarse_x, double texture_value) {
  const Mesh& cm = coarse.meshes[mesh_of(coarse, st.object)];
  const Mesh& fm = fine.meshes[mesh_of(fine, st.object)];
  const DisplacementControls &cd = cm.displacement, &fd = fm.displacement;
  std::vector<double> x;
  const int coarse_nodes = cd.nx * cd.ny;
  for (int j = 0; j < fd.ny; ++j)
    for (int i = 0; i < fd.nx; ++i) {
      const Vec2d uv(double(i) / (fd.wrap_u ? fd.nx : fd.nx - 1), double(j) / (fd.ny - 1));
      double v = 0;
      for (int k = 0; k < coarse_nodes; ++k) v += coarse_x[size_t(k)] * control_weight(cd, k, uv);
      x.push_back(v);
    }
  const Scene coarse_at = scene_at(coarse, surface_parameters(coarse, st), coarse_x);
  const MaterialState<double> tex = texture_state(coarse_at.materials[material_of(coarse_at, st.material)]);
  const AlbedoTexture& ft = fine.materials[material_of(fine, st.material)].texture;
  for (int j = 0; j < ft.ny; ++j)
    for (int i = 0; i < ft.nx; ++i) {
      const Vec3d a = albedo_at(tex, (i + 0.5) / ft.nx, (j + 0.5) / ft.ny);
      x.push_back((a.x + a.y + a.z) / 3 - texture_value);  // texel parameters move every channel alike
    }
  return x;
}

double file_texture_value(const Scene& stage, const SurfaceStages& st) {
  const AlbedoTexture& t = stage.materials[material_of(stage, st.material)].texture;
  const Color& c = t.texels.front();
  return (c.x + c.y + c.z) / 3;
}

// λ times a discrete Laplacian over each grid (the displacement map's with u wrapping, the texture's
// without), rows at the nodes with both v neighbours, columns offset by `first` for the texture's block; it
// stands for λ² ∫|∇²f|² so that what no view sees (the underside, the poles) stays smooth instead of
// wandering.
void add_laplacian_rows(std::vector<Eigen::VectorXd>& rows, int nx, int ny, bool wrap_u, size_t first,
                        size_t columns, double lambda) {
  for (int j = 1; j + 1 < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (!wrap_u && (i == 0 || i + 1 == nx)) continue;
      Eigen::VectorXd r = Eigen::VectorXd::Zero(Eigen::Index(columns));
      auto at = [&](int a, int b) { return Eigen::Index(first + size_t(b) * nx + size_t((a + nx) % nx)); };
      r[at(i, j)] -= 4 * lambda;
      r[at(i - 1, j)] += lambda, r[at(i + 1, j)] += lambda, r[at(i, j - 1)] += lambda,
          r[at(i, j + 1)] += lambda;
      rows.push_back(std::move(r));
    }
}

Eigen::MatrixXd surface_prior(const Scene& stage, const SurfaceStages& st, size_t columns) {
  if (!(st.smoothness > 0)) return {};
  const DisplacementControls& d = stage.meshes[mesh_of(stage, st.object)].displacement;
  const AlbedoTexture& t = stage.materials[material_of(stage, st.material)].texture;
  std::vector<Eigen::VectorXd> rows;
  add_laplacian_rows(rows, d.nx, d.ny, d.wrap_u, 0, columns, st.smoothness);
  add_laplacian_rows(rows, t.nx, t.ny, false, size_t(d.nx) * d.ny, columns, st.smoothness);
  Eigen::MatrixXd P(Eigen::Index(rows.size()), Eigen::Index(columns));
  for (size_t r = 0; r < rows.size(); ++r) P.row(Eigen::Index(r)) = rows[r].transpose();
  return P;
}

}  // namespace

Scene surface_stage_scene(const std::string& scene_path, const SurfaceStages& st, int controls, int texture) {
  nlohmann::json root = read_json_object(scene_path);
  auto at = [&](nlohmann::json& j, const std::string& key, const std::string& what) -> nlohmann::json& {
    if (!j.is_object() || !j.contains(key)) throw std::runtime_error(scene_path + ": no " + what);
    return j[key];
  };
  nlohmann::json& shape = at(at(at(root, "objects", "objects"), st.object, "object '" + st.object + "'"),
                             "shape", "objects." + st.object + ".shape");
  nlohmann::json& displace = at(shape, "displace", "objects." + st.object + ".shape.displace");
  displace["controls"] = {controls, controls};
  nlohmann::json& albedo =
      at(at(at(root, "materials", "materials"), st.material, "material '" + st.material + "'"), "albedo",
         "materials." + st.material + ".albedo");
  nlohmann::json& tex = at(albedo, "texture", "materials." + st.material + ".albedo.texture");
  tex["resolution"] = {texture, texture};
  return load_scene_from_text(root.dump(), scene_path);
}

std::vector<Parameter> surface_parameters(const Scene& stage, const SurfaceStages& st) {
  const int m = mesh_of(stage, st.object), mat = material_of(stage, st.material);
  std::vector<Parameter> shape, texels;
  for (const Parameter& p : list_parameters(stage)) {
    if (p.kind == ParamKind::kDisplaceControl && p.target == m) shape.push_back(p);
    if (p.kind == ParamKind::kAlbedoTexel && p.target == mat) texels.push_back(p);
  }
  if (shape.empty())
    throw std::runtime_error(stage.path + ": objects." + st.object + " has no displacement map");
  if (texels.empty()) throw std::runtime_error(stage.path + ": material " + st.material + " has no texture");
  shape.insert(shape.end(), texels.begin(), texels.end());
  return shape;
}

Scene surface_truth_scene(const std::string& scene_path, const SurfaceStages& st) {
  const Scene grid = surface_stage_scene(scene_path, st, st.truth_controls, st.truth_texture);
  std::vector<double> x = st.truth_displace;
  x.insert(x.end(), st.truth_albedo.begin(), st.truth_albedo.end());
  const std::vector<Parameter> ps = surface_parameters(grid, st);
  if (ps.size() != x.size())
    throw std::runtime_error("surface: the truth has " + std::to_string(x.size()) + " values, its grids " +
                             std::to_string(ps.size()));
  return scene_at(grid, ps, x);
}

double surface_shape_error(const Scene& truth, const Scene& start, const Scene& at,
                           const std::string& object) {
  const auto& t = truth.meshes[mesh_of(truth, object)].positions;
  const auto& s = start.meshes[mesh_of(start, object)].positions;
  const auto& a = at.meshes[mesh_of(at, object)].positions;
  if (t.size() != s.size() || t.size() != a.size())
    throw std::runtime_error("surface: the truth and the fit tessellate " + object + " differently");
  double num = 0, den = 0;
  for (size_t v = 0; v < t.size(); ++v)
    num += length_squared(a[v] - t[v]), den += length_squared(s[v] - t[v]);
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

double surface_texture_error(const Scene& truth, const Scene& start, const Scene& at,
                             const std::string& material) {
  const Material& tm = truth.materials[material_of(truth, material)];
  const MaterialState<double> s = texture_state(start.materials[material_of(start, material)]);
  const MaterialState<double> a = texture_state(at.materials[material_of(at, material)]);
  double num = 0, den = 0;
  for (int j = 0; j < tm.texture.ny; ++j)
    for (int i = 0; i < tm.texture.nx; ++i) {
      const double u = (i + 0.5) / tm.texture.nx, v = (j + 0.5) / tm.texture.ny;
      const Color& truth_texel = tm.texture.texels[size_t(j) * tm.texture.nx + i];
      num += length_squared(albedo_at(a, u, v) - truth_texel);
      den += length_squared(albedo_at(s, u, v) - truth_texel);
    }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

SurfaceFit fit_surface_stages(const FitProblem& common, const Scene& truth, const std::string& scene_path,
                              const SurfaceStages& st, const Solver& solve, const FitObserver& observe) {
  SurfaceFit out;
  Scene previous;
  std::vector<double> previous_x;
  int numbered = 0;
  for (size_t k = 0; k < st.controls.size(); ++k) {
    Scene stage = surface_stage_scene(scene_path, st, st.controls[k], st.texture[k]);
    stage.camera.width = common.base->camera.width, stage.camera.height = common.base->camera.height;
    const std::vector<Parameter> ps = surface_parameters(stage, st);
    if (k == 0) out.start = stage;
    FitProblem p = common;
    p.base = &stage;
    p.params = ps;
    p.start = k == 0 ? std::vector<double>(ps.size(), 0.0)
                     : refined_start(previous, stage, st, previous_x, file_texture_value(stage, st));
    p.prior = surface_prior(stage, st, ps.size());
    p.scale.assign(ps.size(), 0.05);  // Adam's unit: 0.05 of a control (units of the map's scale) or albedo
    const Scene& start = out.start;
    p.error = [&](const std::vector<double>& x) {
      return surface_shape_error(truth, start, scene_at(stage, ps, x), st.object);
    };
    const int first = numbered;
    FitResult r = solve(p, st.iterations[k], [&](const FitIteration& it, const Scene& at_x) {
      if (k > 0 && it.iteration == 0) return;  // the previous stage's end, already recorded
      FitIteration renumbered = it;
      renumbered.iteration = first + it.iteration;
      if (observe) observe(renumbered, at_x);
    });
    const double time_offset = out.fit.iterations.empty() ? 0.0 : out.fit.iterations.back().time_s;
    for (FitIteration& it : r.iterations) {
      if (k > 0 && it.iteration == 0) continue;
      const Scene at_x = scene_at(stage, ps, it.x);
      it.iteration += first;
      it.time_s += time_offset;
      out.texture_error.push_back(surface_texture_error(truth, start, at_x, st.material));
      out.controls.push_back(st.controls[k]);
      out.texture.push_back(st.texture[k]);
      out.fit.iterations.push_back(it);
    }
    numbered = out.fit.iterations.back().iteration;
    out.fit.report += (k ? "; " : "") + r.report;
    previous_x = r.iterations.back().x;
    out.final = scene_at(stage, ps, previous_x);
    previous = std::move(stage);
  }
  return out;
}

}  // namespace vg
