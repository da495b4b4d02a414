#include "optimize/surface_stages.h"

#include <cmath>
#include <stdexcept>

#include "optimize/scene_at.h"
#include "render/albedo_texture.h"
#include "scene/accel.h"
#include "scene/json_reader.h"
#include "scene/scene_loader.h"

namespace vg {

namespace {

// The stage's start values from the surface and texture the previous stage ended at (`coarse_at`, that
// stage's scene, whose fitted controls ended at `coarse_controls`): each node's displacement and each texel's
// offset from the file's value, evaluated where the new node or texel centre is; for the fitted grids only.
std::vector<double> refined_start(const Scene& coarse_at, const Scene& fine, const SurfaceStages& st,
                                  const std::vector<double>& coarse_controls, double texture_value) {
  std::vector<double> x;
  if (st.fits_shape()) {
    const DisplacementControls& cd = coarse_at.meshes[coarse_at.require_mesh(st.object)].displacement;
    const DisplacementControls& fd = fine.meshes[fine.require_mesh(st.object)].displacement;
    const int coarse_nodes = cd.nx * cd.ny;
    for (int j = 0; j < fd.ny; ++j)
      for (int i = 0; i < fd.nx; ++i) {
        const Vec2d uv{double(i) / (fd.wrap_u ? fd.nx : fd.nx - 1), double(j) / (fd.ny - 1)};
        double v = 0;
        for (int k = 0; k < coarse_nodes; ++k) v += coarse_controls[size_t(k)] * control_weight(cd, k, uv);
        x.push_back(v);
      }
  }
  if (st.fits_texture()) {
    const MaterialState<double> tex =
        material_state<double>(coarse_at.materials[coarse_at.require_material(st.material)]);
    const AlbedoTexture& ft = fine.materials[fine.require_material(st.material)].texture;
    for (int j = 0; j < ft.ny; ++j)
      for (int i = 0; i < ft.nx; ++i) {
        const Vec3d a = albedo_at(tex, (i + 0.5) / ft.nx, (j + 0.5) / ft.ny);
        x.push_back((a.x + a.y + a.z) / 3 - texture_value);  // texel parameters move every channel alike
      }
  }
  return x;
}

double file_texture_value(const Scene& stage, const SurfaceStages& st) {
  const AlbedoTexture& t = stage.materials[stage.require_material(st.material)].texture;
  const Color& c = t.texels.front();
  return (c.x + c.y + c.z) / 3;
}

// λ times the discrete Laplacian (the sum of the four neighbours less 4×, unscaled by the grid spacing, so a
// finer stage's penalty is weaker per unit of curvature) over each grid (the displacement map's with u
// wrapping, the texture's without), rows at the nodes with both v neighbours, columns offset by `first` for
// the texture's block: what no view sees (the underside, the poles) stays smooth instead of wandering.
void add_laplacian_rows(std::vector<Eigen::Triplet<double>>& entries, int& rows, int nx, int ny, bool wrap_u,
                        int first, double lambda) {
  for (int j = 1; j + 1 < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (!wrap_u && (i == 0 || i + 1 == nx)) continue;
      auto at = [&](int a, int b) { return first + b * nx + (a + nx) % nx; };
      entries.emplace_back(rows, at(i, j), -4 * lambda);
      for (const int c : {at(i - 1, j), at(i + 1, j), at(i, j - 1), at(i, j + 1)})
        entries.emplace_back(rows, c, lambda);
      ++rows;
    }
}

// The stage's scene: the fitted grids at the stage's resolution and the file's values, a held grid at the
// truth's resolution and values.
Scene held_stage_scene(const std::string& scene_path, const SurfaceStages& st, size_t k) {
  const bool shape = st.fits_shape();
  const bool texture = st.fits_texture();
  const Scene grid = surface_stage_scene(scene_path, st, shape ? st.controls[k] : st.truth_controls,
                                         texture ? st.texture[k] : st.truth_texture);
  if (shape && texture) return grid;
  std::vector<Parameter> held;
  for (const Parameter& p : surface_parameters(grid, st))
    if ((p.kind == ParamKind::kDisplaceControl) != shape) held.push_back(p);
  return scene_at(grid, held, shape ? st.truth_albedo : st.truth_displace);
}

}  // namespace

Eigen::SparseMatrix<double> surface_prior(const Scene& stage, const SurfaceStages& st, size_t columns) {
  if (!(st.smoothness > 0)) return {};
  std::vector<Eigen::Triplet<double>> entries;
  int rows = 0, first = 0;
  if (st.fits_shape()) {
    const DisplacementControls& d = stage.meshes[stage.require_mesh(st.object)].displacement;
    add_laplacian_rows(entries, rows, d.nx, d.ny, d.wrap_u, 0, st.smoothness);
    first = d.nx * d.ny;
  }
  // The texture's penalty is that of the albedo as a function of uv, whatever the stage's texel spacing h:
  // ∫|∇²a|² ≈ Σ (Δa / h²)² h² and ∫a² ≈ Σ a² h², so the Laplacian rows weigh n / n₀ and the pull n₀ / n
  // for an n² texture after an n₀² first stage. With the first stage's weights at every stage, one albedo's
  // curvature cost 1/256 as much at 128² as at 8², and its pull towards the start 256 times as much:
  // the fine albedo took up the shading of a wrong shape (on fig8_starfish naive ended at texture error 0.82
  // and shape 0.62, against 0.23 and 0.40 with the texture held at 8² through the four stages).
  double texture_scale = 1;
  if (st.fits_texture()) {
    const AlbedoTexture& t = stage.materials[stage.require_material(st.material)].texture;
    texture_scale = double(t.nx) / st.texture.front();
    add_laplacian_rows(entries, rows, t.nx, t.ny, false, first, st.smoothness * texture_scale);
  }
  // A weak pull of every value towards the start (the sphere, the uniform albedo): the Laplacian leaves
  // linear ramps free, and what no view sees would follow them.
  for (size_t c = 0; c < columns; ++c)
    entries.emplace_back(rows++, int(c), 0.1 * st.smoothness / (int(c) >= first ? texture_scale : 1.0));
  Eigen::SparseMatrix<double> P(rows, Eigen::Index(columns));
  P.setFromTriplets(entries.begin(), entries.end());  // a node its own neighbour (nx ≤ 2) sums, as += did
  return P;
}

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
  if (st.textured()) {
    nlohmann::json& albedo =
        at(at(at(root, "materials", "materials"), st.material, "material '" + st.material + "'"), "albedo",
           "materials." + st.material + ".albedo");
    nlohmann::json& tex = at(albedo, "texture", "materials." + st.material + ".albedo.texture");
    tex["resolution"] = {texture, texture};
  }
  return load_scene_from_text(root.dump(), scene_path);
}

std::vector<Parameter> surface_parameters(const Scene& stage, const SurfaceStages& st, bool fitted_only) {
  const int m = stage.require_mesh(st.object), mat = st.textured() ? stage.require_material(st.material) : -1;
  std::vector<Parameter> shape, texels;
  for (const Parameter& p : list_parameters(stage)) {
    if (p.kind == ParamKind::kDisplaceControl && p.target == m) shape.push_back(p);
    if (p.kind == ParamKind::kAlbedoTexel && p.target == mat) texels.push_back(p);
  }
  if (shape.empty())
    throw std::runtime_error(stage.path + ": objects." + st.object + " has no displacement map");
  if (st.textured() && texels.empty())
    throw std::runtime_error(stage.path + ": material " + st.material + " has no texture");
  if (fitted_only && !st.fits_texture()) return shape;
  if (fitted_only && !st.fits_shape()) return texels;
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

std::vector<char> seen_vertices(const Scene& truth, const std::vector<Camera>& views,
                                const std::string& object) {
  const int m = truth.require_mesh(object);
  const Mesh& mesh = truth.meshes[m];
  std::vector<char> seen(mesh.positions.size(), 0);
  const Accel accel(truth);
  for (const Camera& view : views.empty() ? std::vector<Camera>{truth.camera} : views) {
    const CameraState<double> c = camera_basis(view);
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      const Vec3d d = mesh.positions[v] - c.origin;
      const double z = dot(d, c.forward), dist = length(d);
      if (!(z > 0) || std::abs(dot(d, c.right)) > z * c.tan_half_fov_x ||
          std::abs(dot(d, c.up)) > z * c.tan_half_fov_y)
        continue;
      const RayHit hit = accel.intersect(c.origin, d / dist);
      if (hit.mesh == m && std::abs(hit.t - dist) < 1e-3 * dist) seen[v] = 1;
    }
  }
  return seen;
}

std::vector<char> lit_vertices(const Scene& truth, const std::string& object) {
  const Mesh& mesh = truth.meshes[truth.require_mesh(object)];
  std::vector<Vec3d> centres;
  for (const Emitter& e : truth.emitters) {
    if (!e.is_area()) continue;
    Vec3d c(0.0);
    for (const Vec3d& p : truth.meshes[e.mesh].positions) c += p;
    centres.push_back(c / double(truth.meshes[e.mesh].positions.size()));
  }
  // Lit by an environment alone (no area light): every vertex counts.
  std::vector<char> lit(mesh.positions.size(), centres.empty() ? 1 : 0);
  if (centres.empty()) return lit;
  const Accel accel(truth);
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3d p = mesh.positions[v], n = mesh.normals.empty() ? Vec3d(0.0) : mesh.normals[v];
    for (const Vec3d& c : centres) {
      const Vec3d d = c - p;
      const double dist = length(d);
      if (!(dot(n, d) > 0.1 * dist)) continue;
      const Vec3d w = d / dist;
      if (!accel.occluded(p + n * (1e-4 * dist), w, 0.0, dist * (1 - 1e-4))) lit[v] = 1;
    }
  }
  return lit;
}

double surface_shape_error(const Scene& truth, const Scene& start, const Scene& at, const std::string& object,
                           const std::vector<char>& seen) {
  const auto& t = truth.meshes[truth.require_mesh(object)].positions;
  const auto& s = start.meshes[start.require_mesh(object)].positions;
  const auto& a = at.meshes[at.require_mesh(object)].positions;
  if (t.size() != s.size() || t.size() != a.size() || t.size() != seen.size())
    throw std::runtime_error("surface: the truth and the fit tessellate " + object + " differently");
  double num = 0, den = 0;
  for (size_t v = 0; v < t.size(); ++v)
    if (seen[v]) num += length_squared(a[v] - t[v]), den += length_squared(s[v] - t[v]);
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

double surface_texture_error(const Scene& truth, const Scene& start, const Scene& at,
                             const std::string& object, const std::vector<char>& seen) {
  const Mesh& mesh = truth.meshes[truth.require_mesh(object)];
  auto texture_of = [&](const Scene& s) {
    return material_state<double>(s.materials[s.meshes[s.require_mesh(object)].material]);
  };
  const MaterialState<double> t = texture_of(truth), s = texture_of(start), a = texture_of(at);
  double num = 0, den = 0;
  for (size_t v = 0; v < mesh.uvs.size(); ++v)
    if (seen[v]) {
      const Vec2d& uv = mesh.uvs[v];
      const Vec3d truth_albedo = albedo_at(t, uv.x, uv.y);
      num += length_squared(albedo_at(a, uv.x, uv.y) - truth_albedo);
      den += length_squared(albedo_at(s, uv.x, uv.y) - truth_albedo);
    }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

std::vector<char> seen_and_lit_vertices(const Scene& truth, const std::string& object,
                                        const std::vector<char>& seen) {
  std::vector<char> out = lit_vertices(truth, object);
  for (size_t v = 0; v < seen.size(); ++v) out[v] = out[v] && seen[v];
  return out;
}

SurfaceFit fit_surface_stages(const FitProblem& common, const Scene& truth, const std::string& scene_path,
                              const SurfaceStages& st, const Solver& solve, const FitObserver& observe) {
  SurfaceFit out;
  const std::vector<char> seen = seen_vertices(truth, common.views, st.object);
  const std::vector<char> seen_and_lit = seen_and_lit_vertices(truth, st.object, seen);
  std::vector<double> previous_controls;
  for (size_t k = 0; k < st.controls.size(); ++k) {
    Scene stage = held_stage_scene(scene_path, st, k);
    stage.camera.width = common.base->camera.width, stage.camera.height = common.base->camera.height;
    const std::vector<Parameter> ps = surface_parameters(stage, st, true);
    if (k == 0) out.start = stage;
    FitProblem p = common;
    p.base = &stage;
    p.params = ps;
    p.start = k == 0 ? std::vector<double>(ps.size(), 0.0)
                     : refined_start(out.final, stage, st, previous_controls,
                                     st.fits_texture() ? file_texture_value(stage, st) : 0.0);
    p.prior = surface_prior(stage, st, ps.size());
    p.scale.clear();
    // A control's unit of step shrinks with the map's node spacing, as a heightfield's does
    // (heightfield_stages.cpp): finer nodes carry smaller detail.
    const double control_step = st.control_step * st.controls.front() / double(st.controls[k]);
    for (const Parameter& q : ps)
      p.scale.push_back(q.kind == ParamKind::kDisplaceControl ? control_step : st.texel_step);
    const Scene& start = out.start;
    p.error = [&](const std::vector<double>& x) {
      return surface_shape_error(truth, start, scene_at(stage, ps, x), st.object, seen);
    };
    // A later stage's iteration 0 is the previous stage's end, already recorded (where the grids do not
    // nest, the refined start is its nearest bilinear surface, not exactly it).
    const size_t before = out.fit.iterations.size();
    const int cap = stage_budget(p, st.iterations, k);
    const FitResult r = fit_stage(solve, p, cap, out.fit, observe);
    for (size_t q = before; q < out.fit.iterations.size(); ++q) {
      if (st.textured()) {
        const Scene at_x = scene_at(stage, ps, out.fit.iterations[q].x);
        out.texture_error.push_back(surface_texture_error(truth, start, at_x, st.object, seen_and_lit));
      }
      out.controls.push_back(st.controls[k]);
      out.texture.push_back(st.texture[k]);
    }
    out.fit.report += (k ? "; " : "") + r.report;
    const std::vector<double>& end = r.iterations.back().x;
    previous_controls.clear();
    for (size_t i = 0; i < ps.size(); ++i)
      if (ps[i].kind == ParamKind::kDisplaceControl) previous_controls.push_back(end[i]);
    out.final = scene_at(stage, ps, end);
  }
  return out;
}

}  // namespace vg
