#include "optimize/heightfield_stages.h"

#include <cmath>
#include <stdexcept>

#include "optimize/scene_at.h"
#include "scene/json_reader.h"
#include "scene/scene_loader.h"

namespace vg {

namespace {

// λ times the discrete Laplacian at every node with four neighbours, over the fitted nodes (the others are
// 0): with residuals λ (n − 1) (Σ neighbours − 4 c), their sum of squares approximates λ² ∫|∇²h|² du dv on
// the uv square whatever the grid (the Laplacian scales as (n − 1)², a node's area as (n − 1)⁻²), so one
// weight serves every stage.
Eigen::SparseMatrix<double> smoothness_prior(int n, const std::vector<size_t>& fitted, double lambda) {
  if (!(lambda > 0)) return {};
  std::vector<int> column(size_t(n) * n, -1);
  for (size_t q = 0; q < fitted.size(); ++q) column[fitted[q]] = int(q);
  std::vector<Eigen::Triplet<double>> entries;
  const double w = lambda * (n - 1);
  for (int j = 1; j + 1 < n; ++j)
    for (int i = 1; i + 1 < n; ++i) {
      const int row = (j - 1) * (n - 2) + (i - 1);
      auto add = [&](int a, int b, double c) {
        if (const int col = column[size_t(b) * n + a]; col >= 0) entries.emplace_back(row, col, w * c);
      };
      add(i, j, -4), add(i - 1, j, 1), add(i + 1, j, 1), add(i, j - 1, 1), add(i, j + 1, 1);
    }
  Eigen::SparseMatrix<double> P((n - 2) * (n - 2), Eigen::Index(fitted.size()));
  P.setFromTriplets(entries.begin(), entries.end());  // sums duplicates, as += did
  return P;
}

}  // namespace

Scene flat_heightfield_scene(const std::string& scene_path, const std::string& object, int controls) {
  nlohmann::json root = read_json_object(scene_path);
  nlohmann::json* shape = nullptr;
  if (root.contains("objects") && root["objects"].is_object() && root["objects"].contains(object) &&
      root["objects"][object].is_object() && root["objects"][object].contains("shape"))
    shape = &root["objects"][object]["shape"];
  if (!shape || !shape->is_object() || shape->value("generator", "") != "heightfield" ||
      !shape->contains("heights") || !(*shape)["heights"].is_array())
    throw std::runtime_error(scene_path + ": objects." + object + " is not a heightfield generator");
  for (auto& h : (*shape)["heights"]) h = 0.0;
  (*shape)["controls"] = {controls, controls};
  return load_scene_from_text(root.dump(), scene_path);
}

std::vector<Parameter> height_parameters(const Scene& scene, const std::string& object) {
  const int m = scene.require_mesh(object);
  std::vector<Parameter> out;
  for (const Parameter& p : list_parameters(scene))
    if (p.kind == ParamKind::kHeightControl && p.target == m) out.push_back(p);
  return out;
}

std::vector<double> refine_controls(const std::vector<double>& coarse, int m, int n) {
  if (m < 2 || n < m || (n - 1) % (m - 1) != 0 || coarse.size() != size_t(m) * m)
    throw std::invalid_argument("refine_controls: an m × m grid refines to n × n only if (n−1) % (m−1) == 0");
  // Each fine node takes the coarse surface's height there, through the same hat weights the height
  // parameters move vertices by; on nested grids the fine bilinear surface is then the coarse one.
  const HeightControls grid{m, m, Vec3d()};
  std::vector<double> fine(size_t(n) * n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec2d uv{double(i) / (n - 1), double(j) / (n - 1)};
      for (int node = 0; node < m * m; ++node)
        fine[size_t(j) * n + i] += coarse[size_t(node)] * control_weight(grid, node, uv);
    }
  return fine;
}

double surface_error(const Scene& truth, const Scene& flat, const Scene& at, const std::string& object) {
  const auto& T = truth.meshes[truth.require_mesh(object)].positions;
  const auto& F = flat.meshes[flat.require_mesh(object)].positions;
  const auto& A = at.meshes[at.require_mesh(object)].positions;
  if (T.size() != F.size() || T.size() != A.size())
    throw std::invalid_argument("surface_error: the scenes do not share the object's grid");
  double num = 0, den = 0;
  for (size_t v = 0; v < T.size(); ++v)
    num += length_squared(A[v] - T[v]), den += length_squared(F[v] - T[v]);
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

Image height_image(const Scene& flat, const Scene& at, const std::string& object) {
  const Mesh& f = flat.meshes[flat.require_mesh(object)];
  const auto& A = at.meshes[at.require_mesh(object)].positions;
  int nx = 0;  // the generator's vertices are row by row, v = 0 first
  while (nx < int(f.uvs.size()) && f.uvs[nx].y == 0) ++nx;
  if (nx < 2 || f.positions.size() % nx != 0 || A.size() != f.positions.size())
    throw std::invalid_argument("height_image: not a heightfield grid");
  const int ny = int(f.positions.size()) / nx;
  const Vec3d up = f.height_controls.up;
  Image img(nx, ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t v = size_t(j) * nx + i;
      const double h = dot(A[v] - f.positions[v], up) / length_squared(up);
      img.set(i, ny - 1 - j, Color(h));  // v up, as seen from above
    }
  return img;
}

StagedFit fit_heightfield_stages(const FitProblem& common, const Scene& truth, const std::string& scene_path,
                                 const HeightfieldStages& stages, const Solver& solve,
                                 const FitObserver& observe) {
  StagedFit out;
  std::vector<double> x;
  for (size_t k = 0; k < stages.controls.size(); ++k) {
    const int n = stages.controls[k];
    Scene flat = flat_heightfield_scene(scene_path, stages.object, n);
    flat.camera = truth.camera;  // the size the problem renders at
    // The whole grid's values; the fitted ones are all, or (fix_border) the interior nodes, the rim staying
    // at its flat start: refining a grid whose rim is 0 keeps the finer rim at 0 too.
    const std::vector<double> grid =
        k == 0 ? std::vector<double>(size_t(n) * n, 0.0) : refine_controls(x, stages.controls[k - 1], n);
    FitProblem stage = common;
    stage.base = &flat;
    std::vector<size_t> fitted;  // node index of each parameter
    for (const Parameter& p : height_parameters(flat, stages.object)) {
      const int i = p.axis % n, j = p.axis / n;
      if (stages.fix_border && (i == 0 || j == 0 || i == n - 1 || j == n - 1)) continue;
      stage.params.push_back(p);
      stage.start.push_back(grid[size_t(p.axis)]);
      fitted.push_back(size_t(p.axis));
    }
    // Adam's unit of step shrinks with the node spacing: a finer grid adds finer, smaller relief, and Adam's
    // first steps move every node by about the full rate whatever its gradient, which at the coarse grid's
    // unit would undo the coarse fit at each refinement.
    stage.scale.assign(stage.params.size(),
                       stages.height_scale * (stages.controls.front() - 1) / double(n - 1));
    stage.prior = smoothness_prior(n, fitted, stages.smoothness);
    stage.error = [&](const std::vector<double>& v) {
      return surface_error(truth, flat, scene_at(flat, stage.params, v), stages.object);
    };
    const int cap = stage_budget(stage, stages.iterations, k);
    const FitResult r = fit_stage(solve, stage, cap, out.fit, observe);
    out.controls.resize(out.fit.iterations.size(), n);
    out.fit.report += (k ? "; " : "") + std::to_string(n) + "×" + std::to_string(n) + ": " + r.report;
    x = grid;
    for (size_t q = 0; q < fitted.size(); ++q) x[fitted[q]] = r.iterations.back().x[q];
    if (k + 1 == stages.controls.size()) {
      out.final = scene_at(flat, stage.params, r.iterations.back().x);
      out.flat = std::move(flat);
      out.grid = x;
    }
  }
  return out;
}

}  // namespace vg
