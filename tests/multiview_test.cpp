// Multi-view inverse rendering: the views' images are stacked into one residual vector, their Jacobians
// alike, and a surface problem's truth, start and errors are what they say (Fig. 8's machinery).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/atomic_file.h"
#include "core/image.h"
#include "optimize/fit.h"
#include "optimize/optimize_spec.h"
#include "optimize/scene_at.h"
#include "optimize/surface_stages.h"
#include "scene/camera_reader.h"
#include "scene/scene_loader.h"
#include "test_util.h"

namespace vg {

namespace {

Camera camera_at(Vec3d origin) {
  Camera c;
  c.origin = origin, c.target = {0, 0, 0.55}, c.up = {0, 0, 1}, c.fov_deg = 36;
  return c;
}

}  // namespace

TEST(Multiview, StackedImagesAndJacobiansAreEachViewsOwn) {
  const Scene scene = test::small_scene("multiview_blob.json", 12);
  FitProblem p;
  p.base = &scene;
  p.params = {find_parameter(scene, "blob.translate.x"), find_parameter(scene, "blob_albedo.albedo.2.3")};
  p.start = {0.1, 0.1};
  p.spp = 2;
  p.seed = 5;
  p.estimator = "naive";
  p.views = {camera_at({0, -3, 2.6}), camera_at({3, 0, 2.6})};
  const Image stacked = render_for_fit(p, scene);
  ASSERT_EQ(stacked.width(), 12);
  ASSERT_EQ(stacked.height(), 24);
  const std::vector<Image> J = fit_jacobian(p, {0.0, 0.0});
  for (size_t k = 0; k < 2; ++k) {
    FitProblem single = p;
    single.views.clear();
    single.seed = p.seed + k;  // view k renders with seed + k
    const Scene seen = scene_in_view(p, scene, k);
    const Image one = render_for_fit(single, seen);
    const size_t n = one.values().size();
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(stacked.values()[k * n + i], one.values()[i]) << "view " << k;
    FitProblem single_at_view = single;
    single_at_view.base = &seen;
    const std::vector<Image> Jv = fit_jacobian(single_at_view, {0.0, 0.0});
    for (size_t c = 0; c < 2; ++c)
      for (size_t i = 0; i < n; ++i) ASSERT_EQ(J[c].values()[k * n + i], Jv[c].values()[i]) << "column " << c;
  }
  // The two views see different images (a view that was ignored would repeat the first).
  double differ = 0;
  const size_t n = stacked.values().size() / 2;
  for (size_t i = 0; i < n; ++i) differ += std::abs(stacked.values()[i] - stacked.values()[n + i]);
  EXPECT_GT(differ / n, 1e-3);
}

// Adam and L-BFGS step on the adjoint's loss gradient: with several views and a texel, pose and displacement
// parameters, it is the stacked Jacobian contracted with the residual (what Adam used before), to rounding,
// so the surface fits take the same iterates as with Jacobians.
TEST(Multiview, AdjointLossGradientIsTheJacobianContractedWithTheResidual) {
  const Scene scene = test::small_scene("multiview_blob.json", 12);
  FitProblem p;
  p.base = &scene;
  p.params =
      find_parameters(scene, "blob.translate.x,blob.scale,blob_albedo.albedo.2.3,blob.displace.[1-2].1");
  p.start.assign(p.params.size(), 0.05);
  p.spp = 2;
  p.seed = 5;
  p.views = {camera_at({0, -3, 2.6}), camera_at({3, 0, 2.6})};
  p.target = Image(12, 24);  // residual: the image itself
  for (const char* estimator : {"naive", "edge"}) {
    p.estimator = estimator;
    const std::vector<double> x(p.params.size(), 0.02);
    const std::vector<double> g = fit_loss_gradient(p, x);
    const Image r = render_for_fit(p, scene_at(scene, p.params, x));
    const std::vector<Image> J = fit_jacobian(p, x);
    for (size_t i = 0; i < p.params.size(); ++i) {
      double expected = 0, scale = 0;
      for (size_t k = 0; k < r.values().size(); ++k) {
        expected += r.values()[k] * J[i].values()[k];
        scale += std::abs(r.values()[k] * J[i].values()[k]);
      }
      EXPECT_GT(scale, 0) << p.params[i].name;
      EXPECT_NEAR(g[i], expected, 1e-9 * scale) << estimator << " " << p.params[i].name;
    }
  }
}

// The texture error counts the vertices an area light reaches: on the blob under its one light, its top and
// not its underside; with the light replaced by an environment, every vertex.
TEST(Multiview, LitVerticesAreThoseTheAreaLightReaches) {
  const std::string path = std::string(VISGRAD_SOURCE_DIR) + "/experiments/scenes/multiview_blob.json";
  const Scene lit_scene = load_scene(path);
  const std::vector<char> lit = lit_vertices(lit_scene, "blob");
  const size_t count = size_t(std::count(lit.begin(), lit.end(), 1));
  EXPECT_GT(count, lit.size() / 8);  // measured 485 of 2,145
  EXPECT_LT(count, lit.size() * 3 / 4);
  nlohmann::json j = nlohmann::json::parse(read_text_file(path));
  j["objects"].erase("light");
  j["emitters"] = {{"sky", {{"type", "constant"}, {"radiance", 1.0}}}};
  const std::vector<char> all = lit_vertices(load_scene_from_text(j.dump(), path), "blob");
  EXPECT_EQ(size_t(std::count(all.begin(), all.end(), 1)), all.size());
}

TEST(Multiview, SurfaceTruthStartAndErrors) {
  const OptimizeSpec spec =
      load_optimize_spec(std::string(VISGRAD_SOURCE_DIR) + "/experiments/optimize/multiview_blob.json", true);
  const SurfaceStages& st = spec.surface;
  ASSERT_EQ(spec.views.size(), 4u);
  const Scene truth = surface_truth_scene(spec.scene, st);
  const Scene start = surface_stage_scene(spec.scene, st, st.controls[0], st.texture[0]);
  const std::vector<Parameter> ps = surface_parameters(start, st);
  std::vector<Camera> views;  // the spec's cameras, read as the optimize command reads them
  for (const auto& view : spec.views) views.push_back(load_camera(view, spec.file, "views"));
  const std::vector<char> seen = seen_vertices(truth, views, st.object);
  const size_t count = size_t(std::count(seen.begin(), seen.end(), 1));
  // Four views around it see most of the object but not its underside, which faces the floor.
  EXPECT_GT(count, seen.size() / 2);
  EXPECT_LT(count, seen.size());
  EXPECT_EQ(surface_shape_error(truth, start, start, st.object, std::vector<char>(seen.size(), 0)), 0.0);
  ASSERT_EQ(ps.size(), size_t(st.controls[0] * st.controls[0] + st.texture[0] * st.texture[0]));
  EXPECT_DOUBLE_EQ(surface_shape_error(truth, start, start, st.object, seen), 1.0);
  EXPECT_DOUBLE_EQ(surface_shape_error(truth, start, truth, st.object, seen), 0.0);
  EXPECT_DOUBLE_EQ(surface_texture_error(truth, start, start, st.object, seen), 1.0);
  EXPECT_NEAR(surface_texture_error(truth, start, truth, st.object, seen), 0.0, 1e-12);
  // The quick truth is on the first stage's grids: the start moved to the truth's values is the truth.
  std::vector<double> x = st.truth_displace;
  x.insert(x.end(), st.truth_albedo.begin(), st.truth_albedo.end());
  const Scene moved = scene_at(start, ps, x);
  EXPECT_NEAR(surface_shape_error(truth, start, moved, st.object, seen), 0.0, 1e-12);
  EXPECT_NEAR(surface_texture_error(truth, start, moved, st.object, seen), 0.0, 1e-12);
  // Halfway there: both errors one half (the displacement and the texels are linear in the parameters).
  for (double& v : x) v *= 0.5;
  const Scene half = scene_at(start, ps, x);
  EXPECT_NEAR(surface_shape_error(truth, start, half, st.object, seen), 0.5, 1e-9);
  EXPECT_NEAR(surface_texture_error(truth, start, half, st.object, seen), 0.5, 1e-9);
}

// fig8_starfish_600s is fig8_starfish with the settings under which edge, hybrid and reparam met the texture
// target (results/README § fig8_starfish_600s), and nothing else changed: the problem, its views and its quick
// variant are the same.
TEST(Multiview, Starfish600sIsTheStarfishWithItsSettings) {
  const std::string dir = std::string(VISGRAD_SOURCE_DIR) + "/experiments/optimize/";
  nlohmann::json base = nlohmann::json::parse(read_text_file(dir + "fig8_starfish.json"));
  nlohmann::json long_run = nlohmann::json::parse(read_text_file(dir + "fig8_starfish_600s.json"));
  EXPECT_EQ(long_run["time_budget"], 600);
  EXPECT_EQ(long_run["rate_warmup"], 5);
  EXPECT_EQ(long_run["rate_warmup_on"], "texels");
  EXPECT_EQ(long_run["estimator_options"], nlohmann::json({{"emitter-convolution", true}}));
  for (const char* key :
       {"name", "description", "time_budget", "rate_warmup", "rate_warmup_on", "estimator_options"})
    base.erase(key), long_run.erase(key);
  EXPECT_EQ(base, long_run);
  const OptimizeSpec spec = load_optimize_spec(dir + "fig8_starfish_600s.json", false);
  EXPECT_EQ(spec.time_budget, 600);
  EXPECT_TRUE(spec.rate_warmup_texels_only);
  EXPECT_EQ(spec.option_flags, (std::set<std::string>{"emitter-convolution"}));
}

// The smoothness penalty of a texture means the same penalty of the albedo, as a function of uv, at every
// stage's resolution (surface_prior): one smooth albedo sampled at the texel centres of fig8_starfish's 8²,
// 32² and 128² textures costs about the same at each, its curvature and its distance from the start alike.
// With the first stage's weights at every stage (what the fit did before), the 128² texture's curvature cost
// 1/256 of the 8²'s and its pull 256 times as much, and the finer albedo took up the shading of a wrong
// shape.
TEST(Multiview, TexturePenaltyIsTheSameForTheSameAlbedoAtEveryResolution) {
  const OptimizeSpec spec =
      load_optimize_spec(std::string(VISGRAD_SOURCE_DIR) + "/experiments/optimize/fig8_starfish.json", false);
  const SurfaceStages& st = spec.surface;
  ASSERT_EQ(st.texture.front(), 8);
  // Its curvature vanishes towards the v borders, whose texels have no Laplacian row.
  auto albedo = [](double u, double v) { return 0.2 * std::sin(2 * kPi * u) * std::sin(kPi * v); };
  auto penalties = [&](int n) {
    const Scene stage = surface_stage_scene(spec.scene, st, st.controls.front(), n);
    const std::vector<Parameter> ps = surface_parameters(stage, st);
    const size_t controls = size_t(st.controls.front()) * st.controls.front();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(Eigen::Index(ps.size()));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        x[Eigen::Index(controls + size_t(j) * n + i)] = albedo((i + 0.5) / n, (j + 0.5) / n);
    const Eigen::VectorXd r = surface_prior(stage, st, ps.size()) * x;
    const Eigen::Index pulls = Eigen::Index(ps.size()), laplacian = r.size() - pulls;
    return std::pair{r.head(laplacian).squaredNorm(), r.tail(pulls).squaredNorm()};
  };
  const auto [curvature8, pull8] = penalties(8);
  EXPECT_GT(curvature8, 0);
  EXPECT_GT(pull8, 0);
  for (int n : {32, 128}) {
    const auto [curvature, pull] = penalties(n);
    std::printf("[ measured ] %d² texture over 8²: curvature %.3f, pull %.3f\n", n, curvature / curvature8,
                pull / pull8);
    // 1.19–1.20 (a sixth of the curvature is in the 8² grid's border texels, which have no row); with the
    // first stage's weights, 1/16 and 1/256 of it at 32² and 128², and the pull 16 and 256 times.
    EXPECT_GT(curvature / curvature8, 0.9) << n;
    EXPECT_LT(curvature / curvature8, 1.35) << n;
    EXPECT_NEAR(pull / pull8, 1.0, 0.02) << n;
  }
}

}  // namespace vg

namespace vg {

namespace {

// `visgrad optimize experiments/optimize/SPEC --quick FLAGS` into a fresh folder: its exit and stderr, and
// the summary.json it wrote (null when it failed).
struct QuickRun {
  std::string out;
  test::CommandResult result;
  nlohmann::json summary;
};
QuickRun optimize_quick(const std::string& spec, const std::string& flags, const std::string& tag) {
  QuickRun q;
  q.out = (std::filesystem::temp_directory_path() / ("visgrad-" + tag + "-" + std::to_string(::getpid())))
              .string();
  q.result = test::run_visgrad("optimize " + std::string(VISGRAD_SOURCE_DIR) + "/experiments/optimize/" +
                               spec + " --quick --threads 2 --quiet " + flags + " --out " + q.out);
  if (q.result.exit_code == 0) q.summary = nlohmann::json::parse(read_text_file(q.out + "/summary.json"));
  return q;
}

}  // namespace

// Fig. 8's claim at CI size (the spec's --quick: 4 views of 20×20 at 16 spp, 4×4 displacement and texture,
// 15 Adam steps): the silhouettes and shadows carry the shape, so reparam, which differentiates them, ends
// closer to the truth than naive, which sees only the shading and barely moves the shape.
TEST(Multiview, ReparamRecoversTheShapeNaiveDoesNot) {
  const QuickRun q = optimize_quick("multiview_blob.json", "", "multiview");
  ASSERT_EQ(q.result.exit_code, 0) << q.result.err;
  std::map<std::string, nlohmann::json> by;
  for (const auto& row : q.summary.at("results")) by[row.at("estimator").get<std::string>()] = row;
  const double naive = by.at("naive").at("param_error_final"),
               reparam = by.at("reparam").at("param_error_final");
  EXPECT_GT(naive, 0.85) << "naive should barely recover the shape";
  EXPECT_LT(reparam, 0.8 * naive);
  EXPECT_LT(by.at("reparam").at("texture_error_final").get<double>(),
            by.at("naive").at("texture_error_final").get<double>());
  EXPECT_TRUE(std::filesystem::exists(q.out + "/truth_novel_view.png"));
  EXPECT_TRUE(std::filesystem::exists(q.out + "/reparam/final_novel_view.png"));
  std::filesystem::remove_all(q.out);
}

// Each part alone (--fit): with the shape held at the truth, the texture the views see is recovered by naive
// too (its texel gradients are smooth); the fault of the joint fit is the shape, whose shading error the
// albedo absorbs (diffuse shading does not change with the view, so the views cannot tell them apart).
TEST(Multiview, TextureAloneIsRecoveredByNaive) {
  const QuickRun q =
      optimize_quick("multiview_blob.json", "--fit texture --estimators naive", "multiview-tex");
  ASSERT_EQ(q.result.exit_code, 0) << q.result.err;
  const nlohmann::json& naive = q.summary.at("results").at(0);
  const double texture = naive.at("texture_error_final"), shape = naive.at("param_error_final");
  std::printf("[ measured ] multiview quick, texture alone: naive texture error %.4f\n", texture);
  EXPECT_LT(texture, 0.5);
  EXPECT_EQ(shape, 0.0);  // held at the truth
  EXPECT_EQ(q.summary.at("settings").at("surface").at("fit"), "texture");
  // Only the fitted grid is written: the texture, not the map held at the truth.
  EXPECT_EQ(naive.at("grids_final").at("controls"), 0);
  EXPECT_GT(naive.at("grids_final").at("texture"), 0);
  EXPECT_TRUE(std::filesystem::exists(q.out + "/naive/texture_final.exr"));
  EXPECT_FALSE(std::filesystem::exists(q.out + "/naive/displacement_final.exr"));
  std::filesystem::remove_all(q.out);
  const QuickRun bad = optimize_quick("shadow_pose.json", "--fit texture", "multiview-tex");
  EXPECT_NE(bad.result.exit_code, 0);
  EXPECT_NE(bad.result.err.find("not a surface problem"), std::string::npos) << bad.result.err;
  EXPECT_FALSE(std::filesystem::exists(bad.out));
}

// Paper Fig. 8 (a) at CI size (fig8_starfish.json --quick: 3 views of 32×32 at 16 spp, an 8 × 8 map and
// texture, 30 Adam steps): the arms are thin silhouettes with shadows, which only the boundary-aware
// estimators differentiate; the top's texture is seen flat-on, where a wrong shape changes the shading
// little, so every estimator recovers most of it.
TEST(Multiview, StarfishShapeNeedsTheBoundaryTermAndEveryEstimatorRecoversTheTexture) {
  const QuickRun q = optimize_quick("fig8_starfish.json", "", "starfish");
  ASSERT_EQ(q.result.exit_code, 0) << q.result.err;
  std::map<std::string, std::pair<double, double>> by;  // shape, texture error
  for (const auto& row : q.summary.at("results"))
    by[row.at("estimator").get<std::string>()] = {row.at("param_error_final"), row.at("texture_error_final")};
  for (const auto& [estimator, e] : by)
    std::printf("[ measured ] starfish quick, %s: shape error %.4f, texture error %.4f\n", estimator.c_str(),
                e.first, e.second);
  EXPECT_LT(by.at("naive").second, 0.5);
  EXPECT_LT(by.at("reparam").first, by.at("naive").first);
  EXPECT_LT(by.at("edge").first, by.at("naive").first);
  // The final grids are EXR images: the start's scene moved to their values has the shape and texture errors
  // the summary gives (to the float precision of the files).
  const OptimizeSpec spec =
      load_optimize_spec(std::string(VISGRAD_SOURCE_DIR) + "/experiments/optimize/fig8_starfish.json", true);
  const SurfaceStages& st = spec.surface;
  const Scene truth = surface_truth_scene(spec.scene, st);
  const Scene start = surface_stage_scene(spec.scene, st, st.controls.back(), st.texture.back());
  std::vector<Camera> views;  // as the optimize command reads them, at the spec's size
  for (const auto& view : spec.views) {
    views.push_back(load_camera(view, spec.file, "views"));
    views.back().width = spec.width, views.back().height = spec.height;
  }
  const std::vector<char> seen = seen_vertices(truth, views, st.object);
  const std::vector<char> seen_and_lit = seen_and_lit_vertices(truth, st.object, seen);
  for (const auto& row : q.summary.at("results")) {
    const std::string dir = q.out + "/" + row.at("estimator").get<std::string>();
    std::vector<double> x;
    for (const char* file : {"/displacement_final.exr", "/texture_final.exr"}) {
      const Image grid = read_exr(dir + file);
      for (int j = 0; j < grid.height(); ++j)
        for (int i = 0; i < grid.width(); ++i) x.push_back(grid.get(i, j).x);
    }
    const Scene at = scene_at(start, surface_parameters(start, st), x);
    EXPECT_NEAR(surface_shape_error(truth, start, at, st.object, seen), row.at("param_error_final"), 1e-5)
        << dir;
    EXPECT_NEAR(surface_texture_error(truth, start, at, st.object, seen_and_lit),
                row.at("texture_error_final"), 1e-5)
        << dir;
  }
  EXPECT_FALSE(q.summary.at("results").at(0).contains("x_final"));
  EXPECT_EQ(q.summary.at("results").at(0).at("grids_final").at("controls"), 8);
  std::filesystem::remove_all(q.out);
}

// Fig. 8 (b) at CI size (3 views of 32×32, an 8×8 map, 30 Adam steps): an untextured rough conductor whose
// silhouettes and reflections carry its shape, fitted as shape alone (no material named). Reparam and edge,
// which differentiate the silhouettes, end closer to the truth than naive; no texture column is written.
TEST(Multiview, AppleShapeFromGlossyReflectionsNeedsTheBoundaryTerm) {
  const QuickRun q = optimize_quick("fig8_apple.json", "", "apple");
  ASSERT_EQ(q.result.exit_code, 0) << q.result.err;
  std::map<std::string, double> by;
  for (const auto& row : q.summary.at("results")) {
    by[row.at("estimator").get<std::string>()] = row.at("param_error_final");
    EXPECT_TRUE(row.at("texture_error_final").is_null());
  }
  for (const auto& [estimator, e] : by)
    std::printf("[ measured ] apple quick, %s: shape error %.4f\n", estimator.c_str(), e);
  EXPECT_GT(by.at("naive"), 0.85);
  EXPECT_LT(by.at("reparam"), 0.85 * by.at("naive"));
  EXPECT_LT(by.at("edge"), 0.85 * by.at("naive"));
  const std::string header = read_text_file(q.out + "/naive/iterations.csv").substr(0, 40);
  EXPECT_EQ(header.find("texture"), std::string::npos) << header;
  std::filesystem::remove_all(q.out);
}

}  // namespace vg
