// Inverse rendering: the occluder's pose comes back from its shadow alone with reparam's gradients, and
// does not with naive's (they miss the shadow's boundary term, which is all the signal there is).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "optimize/fit.h"
#include "optimize/optimize_spec.h"
#include "optimize/scene_at.h"
#include "test_util.h"

namespace vg {

namespace {

FitProblem shadow_problem(const Scene& truth, const std::string& estimator) {
  FitProblem p;
  p.base = &truth;
  for (const char* name : {"occluder.translate.x", "occluder.translate.y"})
    p.params.push_back(find_parameter(truth, name));
  p.start = {0.3, -0.25};
  p.spp = 8;
  p.estimator = estimator;
  FitProblem target = p;
  target.spp = 256;
  target.seed = 7919;
  p.target = render_for_fit(target, truth);
  return p;
}

// The length of Adam's step k (from iterate k - 1 to k) on shadow_problem's two offsets.
double step_length(const FitResult& f, size_t k) {
  const std::vector<double>&a = f.iterations[k].x, &b = f.iterations[k - 1].x;
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

}  // namespace

TEST(SceneAt, TranslationAndRotationComposeAsARigidPose) {
  const Scene truth = test::small_scene("opt_shadow_cube.json", 8);
  const std::vector<Parameter> ps = {find_parameter(truth, "occluder.translate.x"),
                                     find_parameter(truth, "occluder.rotate.z")};
  const int m = ps[0].target;
  // Whatever the order of the parameters, the result is rotate-about-centre then translate.
  const Scene a = scene_at(truth, ps, {0.2, 30}), b = scene_at(truth, {ps[1], ps[0]}, {30, 0.2});
  ASSERT_EQ(a.meshes[m].positions.size(), b.meshes[m].positions.size());
  for (size_t i = 0; i < a.meshes[m].positions.size(); ++i)
    EXPECT_LT(length(a.meshes[m].positions[i] - b.meshes[m].positions[i]), 1e-12);
  EXPECT_NEAR(a.meshes[m].centre.x, truth.meshes[m].centre.x + 0.2, 1e-12);
  // Distances to the centre are kept (a rotation), and zero offsets give the truth back.
  const Scene same = scene_at(truth, ps, {0, 0});
  for (size_t i = 0; i < truth.meshes[m].positions.size(); ++i) {
    EXPECT_NEAR(length(a.meshes[m].positions[i] - a.meshes[m].centre),
                length(truth.meshes[m].positions[i] - truth.meshes[m].centre), 1e-12);
    EXPECT_EQ(length(same.meshes[m].positions[i] - truth.meshes[m].positions[i]), 0.0);
  }
}

// The Jacobian columns at a non-zero x equal central differences of the pose map itself, for a translation,
// a rotation and a scale together. With fd as the estimator both sides render the same geometry with the same
// samples when the pose map's step is the estimator's (× (1 + x) for the scale, whose estimator step is
// relative to the scaled object): then they agree to rounding, and a wrong column would not.
TEST(Optimize, JacobianColumnsAreDerivativesOfThePoseMap) {
  const Scene truth = test::small_scene("opt_shadow_cube.json", 12);
  FitProblem p;
  p.base = &truth;
  for (const char* name : {"occluder.translate.x", "occluder.rotate.z", "occluder.scale"})
    p.params.push_back(find_parameter(truth, name));
  p.start = {0.1, 10, 0.2};
  p.spp = 4;
  p.estimator = "fd";
  p.options.fd_eps =
      0.3;  // large, so that a 0.3° rotation moves the shadow at 12×12; the check is exact anyway
  const std::vector<double> x = {0.15, 12, 0.3};
  const std::vector<Image> J = fit_jacobian(p, x);
  const double h[3] = {0.3, 0.3, 0.3 * (1 + x[2])};
  for (size_t i = 0; i < 3; ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] += h[i], minus[i] -= h[i];
    const Image a = render_for_fit(p, scene_at(truth, p.params, plus));
    const Image b = render_for_fit(p, scene_at(truth, p.params, minus));
    double err = 0, scale = 0;
    for (size_t k = 0; k < a.values().size(); ++k) {
      const double fd = (a.values()[k] - b.values()[k]) / (2 * h[i]);
      err = std::max(err, std::abs(J[i].values()[k] - fd));
      scale = std::max(scale, std::abs(fd));
    }
    std::printf("[ measured ] %s: max |J − fd of the pose map| %.3g of max %.3g\n", p.params[i].name.c_str(),
                err, scale);
    EXPECT_GT(scale, 0);
    EXPECT_LT(err, 0.02 * scale) << p.params[i].name;
  }
}

TEST(Optimize, ReparamRecoversAnOccluderFromItsShadowAndNaiveDoesNot) {
  // The median over 5 seeds: one fit's end at 8 spp depends on its seed's noise (0.03–0.24 measured for
  // seeds 0–5, with and without reparam's search rays alike).
  const Scene truth = test::small_scene("opt_shadow_cube.json", 24);
  auto median_fit = [&](const std::string& estimator, double* loss_ratio) {
    std::vector<double> errors, ratios;
    for (uint64_t seed = 0; seed < 5; ++seed) {
      FitProblem p = shadow_problem(truth, estimator);
      p.seed = seed;
      const FitResult f = fit_levenberg_marquardt(p, 8, nullptr);
      errors.push_back(f.iterations.back().param_error);
      ratios.push_back(f.iterations.back().loss / f.iterations.front().loss);
    }
    std::sort(errors.begin(), errors.end()), std::sort(ratios.begin(), ratios.end());
    if (loss_ratio) *loss_ratio = ratios[2];
    return errors[2];
  };
  double loss_ratio = 1;
  const double r = median_fit("reparam", &loss_ratio), n = median_fit("naive", nullptr);
  std::printf(
      "[ measured ] shadow pose, 8 LM iterations, median of 5 seeds: parameter error reparam %.4f, "
      "naive %.4f\n",
      r, n);
  EXPECT_LT(r, 0.1);  // ≥ 10× better than the start (error 1 by definition)
  EXPECT_GT(n, 0.5);
  EXPECT_LT(loss_ratio, 0.5);
}

// L-BFGS (Ceres' GradientProblemSolver on the adjoint's gradient) recovers the occluder with reparam.
TEST(Optimize, LbfgsOnTheAdjointRecoversAnOccluderFromItsShadow) {
  const Scene truth = test::small_scene("opt_shadow_cube.json", 24);
  const FitResult fit = fit_lbfgs(shadow_problem(truth, "reparam"), 10, nullptr);
  const double e = fit.iterations.back().param_error;
  std::printf("[ measured ] shadow pose, L-BFGS: parameter error %.4f after %zu iterations\n", e,
              fit.iterations.size() - 1);
  EXPECT_LT(e, 0.2);
  EXPECT_LT(fit.iterations.back().loss, 0.5 * fit.iterations.front().loss);
}

// Adam's schedule: rate_decay shrinks the steps to that fraction of the rate by the last iteration; with
// fresh_seeds iteration k renders (and takes its gradient) with seed + k: iteration 1's values come from seed
// 0's gradient, its image from seed 1.
TEST(Optimize, AdamRateDecayAndFreshSeeds) {
  const Scene truth = test::small_scene("opt_shadow_cube.json", 12);
  FitProblem p = shadow_problem(truth, "reparam");  // naive has no gradient here: the shadow is all there is
  p.scale = {0.1, 0.1};
  const FitResult constant = fit_adam(p, 8, 0.5, nullptr);
  p.rate_decay = 0.01;
  const FitResult decayed = fit_adam(p, 8, 0.5, nullptr);
  EXPECT_EQ(step_length(decayed, 1), step_length(constant, 1));  // the first step at the full rate
  EXPECT_LT(step_length(decayed, 8), 0.03 * step_length(constant, 8));
  p.rate_decay = 1;
  p.fresh_seeds = true;
  const FitResult fresh = fit_adam(p, 8, 0.5, nullptr);
  EXPECT_EQ(fresh.iterations[1].x, constant.iterations[1].x);        // stepped on seed 0's gradient
  EXPECT_NE(fresh.iterations[1].loss, constant.iterations[1].loss);  // rendered with seed 1
  EXPECT_NE(fresh.iterations[2].x, constant.iterations[2].x);
}

// rate_warmup: step k of a fit takes (k + 1) / rate_warmup of the rate until it reaches 1. The first step
// comes from the same gradient as without warm-up, and Adam's first step is the rate times the gradient's
// sign, so it is exactly a quarter of it; from the fourth step on the rate is whole again, and the steps are
// about as long as without (not equal: their gradients are taken elsewhere).
TEST(Optimize, AdamRateWarmup) {
  const Scene truth = test::small_scene("opt_shadow_cube.json", 12);
  FitProblem p = shadow_problem(truth, "reparam");
  p.scale = {0.1, 0.1};
  const FitResult plain = fit_adam(p, 6, 0.5, nullptr);
  p.rate_warmup = 4;
  const FitResult warm = fit_adam(p, 6, 0.5, nullptr);
  EXPECT_NEAR(step_length(warm, 1), 0.25 * step_length(plain, 1), 1e-12);
  EXPECT_LT(step_length(warm, 2), 0.75 * step_length(plain, 2));
  double warm_travel = 0, plain_travel = 0;
  for (size_t k = 1; k <= 3; ++k) warm_travel += step_length(warm, k), plain_travel += step_length(plain, k);
  EXPECT_LT(warm_travel, 0.75 * plain_travel);
  EXPECT_GT(step_length(warm, 5), 0.5 * step_length(plain, 5));  // the whole rate again
  // A staged fit warms up its refined stages only: fit_stage hands the first stage's solver no warm-up.
  std::vector<int> warmups;
  const Solver record = [&](const FitProblem& stage, int, const FitObserver&) {
    warmups.push_back(stage.rate_warmup);
    FitResult r;
    r.iterations.resize(2);
    return r;
  };
  FitResult all;
  for (int k = 0; k < 3; ++k) fit_stage(record, p, 1, all, nullptr);
  EXPECT_EQ(warmups, (std::vector<int>{0, 4, 4}));
}

// rate_warmup_texels_only: the albedo texels warm up, the other parameters step at the whole rate. Adam's
// first step is the rate times its gradient's sign, so from one start a texel's first step is exactly a
// quarter of the plain fit's and a pose parameter's is the same, where the plain warm-up quarters both.
TEST(Optimize, AdamRateWarmupOfTheTexelsOnly) {
  const Scene truth = test::small_scene("multiview_blob.json", 12);
  FitProblem p;
  p.base = &truth;
  p.params = {find_parameter(truth, "blob.translate.x"), find_parameter(truth, "blob_albedo.albedo.2.3")};
  ASSERT_EQ(p.params[1].kind, ParamKind::kAlbedoTexel);
  p.start = {0.1, 0.1};
  p.scale = {0.1, 0.1};
  p.spp = 4;
  p.estimator = "naive";
  p.target = render_for_fit(p, truth);
  const FitResult plain = fit_adam(p, 2, 0.5, nullptr);
  p.rate_warmup = 4;
  const FitResult all = fit_adam(p, 2, 0.5, nullptr);
  p.rate_warmup_texels_only = true;
  const FitResult texels = fit_adam(p, 2, 0.5, nullptr);
  auto step = [](const FitResult& f, size_t i) { return f.iterations[1].x[i] - f.iterations[0].x[i]; };
  ASSERT_GT(std::abs(step(plain, 0)), 0.01);
  ASSERT_GT(std::abs(step(plain, 1)), 0.01);
  EXPECT_NEAR(step(all, 0), 0.25 * step(plain, 0), 1e-12);
  EXPECT_NEAR(step(all, 1), 0.25 * step(plain, 1), 1e-12);
  EXPECT_NEAR(step(texels, 0), step(plain, 0), 1e-12);
  EXPECT_NEAR(step(texels, 1), 0.25 * step(plain, 1), 1e-12);
}

// A time budget stops Adam at the first iteration that finds it spent; the observer's time (snapshots) is
// not counted; a staged fit shares the budget among its stages as their iteration counts are.
TEST(Optimize, AdamStopsOnItsTimeBudgetWithoutCountingTheObserver) {
  const Scene truth = test::small_scene("opt_shadow_cube.json", 12);
  FitProblem p = shadow_problem(truth, "naive");
  p.scale = {0.1, 0.1};
  p.time_budget_s = 0.5;
  int observed = 0;
  const FitResult r = fit_adam(p, 1000000, 0.5, [&](const FitIteration&, const Scene&) {
    if (++observed <= 3) std::this_thread::sleep_for(std::chrono::milliseconds(400));
  });
  const auto& its = r.iterations;
  ASSERT_GE(its.size(), 3u);
  EXPECT_GE(its.back().time_s, 0.5);
  EXPECT_LT(its[its.size() - 2].time_s, 0.5);
  EXPECT_EQ(observed, int(its.size()));
  // Had the observer's 0.4 s counted, the first intervals would exceed it (a step here takes milliseconds).
  for (size_t k = 1; k <= 2; ++k) EXPECT_LT(its[k].time_s - its[k - 1].time_s, 0.4) << k;

  FitProblem stage;
  EXPECT_EQ(stage_budget(stage, {30, 10}, 1), 10);  // no budget: the stage's own count
  stage.time_budget_s = 10;
  EXPECT_GT(stage_budget(stage, {30, 10}, 1), 100000);
  EXPECT_DOUBLE_EQ(stage.time_budget_s, 2.5);
  EXPECT_EQ(stage.planned_steps, 10);
}

// equal_travel: a step's rate is scaled by its mean cost over the plan's share of the budget, so that a fit
// whose steps cost less than planned takes shorter ones and one whose steps cost more takes longer ones.
TEST(Optimize, AdamEqualTravelScalesTheRateByTheStepsCostOverThePlans) {
  EXPECT_DOUBLE_EQ(equal_travel_factor(6.0, 3, 10.0, 10), 2.0);  // 2 s a step where 1 s was planned
  EXPECT_DOUBLE_EQ(equal_travel_factor(1.0, 4, 10.0, 20), 0.5);
  const Scene truth = test::small_scene("opt_shadow_cube.json", 12);
  FitProblem p = shadow_problem(truth, "reparam");  // naive has no gradient here: the shadow is all there is
  p.scale = {0.1, 0.1};
  p.time_budget_s = 3;
  auto first_step = [&](int planned) {
    FitProblem q = p;
    q.equal_travel = true;
    q.planned_steps = planned;
    const FitResult r = fit_adam(q, 1, 0.5, nullptr);
    const std::vector<double>&a = r.iterations[1].x, &b = r.iterations[0].x;
    return std::hypot(a[0] - b[0], a[1] - b[1]);
  };
  const FitResult plain = fit_adam(p, 1, 0.5, nullptr);
  const double fixed =
      std::hypot(plain.iterations[1].x[0] - p.start[0], plain.iterations[1].x[1] - p.start[1]);
  // A step here takes milliseconds: planned at 3 s a step it is far shorter than the fixed rate's, planned
  // at 30 µs a step far longer; without a budget equal_travel changes nothing.
  EXPECT_LT(first_step(1), 0.2 * fixed);
  EXPECT_GT(first_step(100000), 5 * fixed);
  FitProblem unbudgeted = p;
  unbudgeted.time_budget_s = 0;
  const FitResult without = fit_adam(unbudgeted, 1, 0.5, nullptr);
  unbudgeted.equal_travel = true;
  EXPECT_EQ(fit_adam(unbudgeted, 1, 0.5, nullptr).iterations[1].x, without.iterations[1].x);
}

// Paper Fig. 9b's light from the mean luminance: each render scaled to the target's mean luminance makes the
// target's brightness irrelevant (the same iterates for a target three times as bright, Adam being blind to
// the gradient's scale), and recovers the pose where the unmatched fit of that target does not.
TEST(Optimize, MeanLuminanceMatchingFitsATargetOfUnknownBrightness) {
  const Scene truth = test::small_scene("opt_shadow_cube.json", 12);
  FitProblem p = shadow_problem(truth, "reparam");
  p.scale = {0.1, 0.1};
  p.rate_decay = 0.1;
  const FitResult plain = fit_adam(p, 12, 0.5, nullptr);  // the target as rendered, nothing matched
  p.match_mean_luminance = true;
  const FitResult matched = fit_adam(p, 12, 0.5, nullptr);
  FitProblem bright = p;
  for (double& v : bright.target.values()) v *= 3;
  const FitResult matched_bright = fit_adam(bright, 12, 0.5, nullptr);
  bright.match_mean_luminance = false;
  const FitResult unmatched_bright = fit_adam(bright, 12, 0.5, nullptr);
  for (size_t k = 0; k < matched.iterations.size(); ++k)
    for (size_t i = 0; i < 2; ++i)
      EXPECT_NEAR(matched_bright.iterations[k].x[i], matched.iterations[k].x[i], 1e-6) << k;
  const double e_plain = plain.iterations.back().param_error, e = matched.iterations.back().param_error,
               e_unmatched = unmatched_bright.iterations.back().param_error;
  std::printf("[ measured ] parameter error: plain %.4f, matched %.4f, unmatched on the bright target %.4f\n",
              e_plain, e, e_unmatched);
  EXPECT_LT(e, 1.25 * e_plain + 0.05);  // matching costs the fit little where the brightness was right
  EXPECT_LT(e, 0.4);
  EXPECT_GT(e_unmatched, 2 * e);
}

// Every shipped problem runs --quick through the command line and writes its curves and summary; a bad spec
// is one line on stderr, a non-zero exit and no output folder.
TEST(Optimize, ShippedProblemsRunQuickAndBadSpecsWriteNothing) {
  const auto dir = test::fresh_dir("optimize-cli");
  for (const char* name : {"shadow_pose", "reflection_pose", "heightfield"}) {
    const std::string spec = std::string(VISGRAD_SOURCE_DIR) + "/experiments/optimize/" + name + ".json";
    const auto out = dir / name;
    const test::CommandResult r =
        test::run_visgrad("optimize " + spec + " --quick --quiet --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto rows = test::read_csv(out / "summary.csv");
    ASSERT_EQ(rows.size(), 3u) << name;  // header, naive, reparam
    for (const char* file : {"target.png", "summary.md", "summary.json", "naive/iterations.csv",
                             "reparam/iterations.csv", "reparam/final.png"})
      EXPECT_TRUE(std::filesystem::exists(out / file)) << name << ": " << file;
    if (std::string(name) == "heightfield") {
      for (const char* file : {"truth_heights.png", "reparam/heights_final.png"})
        EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
      const auto it = test::read_csv(out / "reparam" / "iterations.csv");
      ASSERT_GE(it.size(), 3u);
      EXPECT_EQ(it[0][1], "controls");
      EXPECT_EQ(it[1][1], "3");      // the first stage's grid
      EXPECT_EQ(it.back()[1], "5");  // the last stage's
      EXPECT_EQ(it[1][4], "1");      // flat: surface error 1
    }
  }
  // The estimator options of render and compare (option_table.h) reach the fit's gradients, are recorded
  // with the settings, and a value out of range is refused before anything is written.
  {
    const std::string spec = std::string(VISGRAD_SOURCE_DIR) + "/experiments/optimize/shadow_pose.json";
    const auto out = dir / "shadow_pose-aux";
    const test::CommandResult r = test::run_visgrad(
        "optimize " + spec + " --quick --quiet --estimators reparam --aux-rays 2 --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json with = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    const nlohmann::json plain = nlohmann::json::parse(std::ifstream(dir / "shadow_pose" / "summary.json"));
    EXPECT_EQ(with["settings"]["estimator_options"]["aux-rays"], 2);
    EXPECT_FALSE(plain["settings"].contains("estimator_options"));
    EXPECT_NE(with["results"][0]["x_final"], plain["results"][1]["x_final"]);  // [1]: plain's reparam
    // The same option from the spec's estimator_options gives the same fit, bit for bit, and is recorded
    // under the same key; the command line's value replaces the spec's.
    nlohmann::json copy = nlohmann::json::parse(std::ifstream(spec));
    copy["scene"] = (std::filesystem::path(spec).parent_path() / copy["scene"].get<std::string>()).string();
    copy["estimator_options"] = {{"aux-rays", 2}};
    const auto copy_path = dir / "shadow_pose-aux-spec.json";
    std::ofstream(copy_path) << copy.dump();
    const auto from_spec_out = dir / "shadow_pose-aux-spec";
    ASSERT_EQ(test::run_visgrad("optimize " + copy_path.string() +
                                " --quick --quiet --estimators reparam --out " + from_spec_out.string())
                  .exit_code,
              0);
    const nlohmann::json from_spec = nlohmann::json::parse(std::ifstream(from_spec_out / "summary.json"));
    EXPECT_EQ(from_spec["settings"]["estimator_options"], with["settings"]["estimator_options"]);
    EXPECT_EQ(from_spec["results"][0]["x_final"], with["results"][0]["x_final"]);
    const auto overridden_out = dir / "shadow_pose-aux-override";
    ASSERT_EQ(test::run_visgrad("optimize " + copy_path.string() +
                                " --quick --quiet --estimators reparam --aux-rays 4 --out " +
                                overridden_out.string())
                  .exit_code,
              0);
    const nlohmann::json overridden = nlohmann::json::parse(std::ifstream(overridden_out / "summary.json"));
    EXPECT_EQ(overridden["settings"]["estimator_options"]["aux-rays"], 4);
    EXPECT_EQ(overridden["results"][0]["x_final"], plain["results"][1]["x_final"]);  // 4: the default's
    const test::CommandResult bad_value = test::run_visgrad(
        "optimize " + spec + " --quick --quiet --aux-rays 99 --out " + (dir / "aux-out").string());
    EXPECT_NE(bad_value.exit_code, 0);
    EXPECT_NE(bad_value.err.find("--aux-rays"), std::string::npos) << bad_value.err;
    EXPECT_EQ(std::count(bad_value.err.begin(), bad_value.err.end(), '\n'), 1) << bad_value.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "aux-out"));
  }
  const auto bad = dir / "bad.json";
  std::ofstream(bad) << R"({"name": "b", "scene": ")" << test::scene_path("opt_shadow_cube.json")
                     << R"(", "params": ["floor_white.albedo"], "start": [0.1], "estimators": ["reparam"]})";
  const test::CommandResult r =
      test::run_visgrad("optimize " + bad.string() + " --quiet --out " + (dir / "bad-out").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("floor_white.albedo"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad-out"));
}

TEST(Optimize, SpecErrorsNameTheKey) {
  const auto dir = test::fresh_dir("optimize-spec");
  const std::string scene = test::scene_path("opt_shadow_cube.json");
  auto spec_with = [&](const std::string& extra) {
    const auto path = dir / "s.json";
    std::ofstream(path) << R"({"name": "t", "scene": ")" << scene
                        << R"(", "params": ["occluder.translate.x"], "estimators": ["naive"])" << extra
                        << "}";
    return path.string();
  };
  auto message = [&](const std::string& extra) {
    try {
      load_optimize_spec(spec_with(extra), false);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(R"(, "start": [0])").find("start"), std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1, 0.2])").find("one value per parameter"), std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "solver": "bfgs")").find("solver"), std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "iteratons": 3)").find("iteratons"), std::string::npos);
  EXPECT_EQ(message(R"(, "start": [0.1])"), "");
  EXPECT_NE(message(R"(, "start": [0.1], "time_budget": 10)").find("time_budget"), std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "solver": "adam", "time_budget": -1)").find("time_budget"),
            std::string::npos);
  EXPECT_EQ(message(R"(, "start": [0.1], "solver": "adam", "time_budget": 10)"), "");
  EXPECT_NE(message(R"(, "start": [0.1], "solver": "adam", "equal_travel": true)").find("equal_travel"),
            std::string::npos);  // no budget to plan the steps by
  EXPECT_EQ(message(R"(, "start": [0.1], "solver": "adam", "time_budget": 10, "equal_travel": true)"), "");
  EXPECT_NE(message(R"(, "start": [0.1], "target_scale": 0)").find("target_scale"), std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "rate_warmup": 3)").find("rate_warmup"), std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "solver": "adam", "rate_warmup": -1)").find("rate_warmup"),
            std::string::npos);
  EXPECT_EQ(message(R"(, "start": [0.1], "solver": "adam", "rate_warmup": 3)"), "");
  EXPECT_NE(
      message(R"(, "start": [0.1], "solver": "adam", "rate_warmup_on": "texels")").find("rate_warmup_on"),
      std::string::npos);  // without a warm-up
  EXPECT_NE(message(R"(, "start": [0.1], "solver": "adam", "rate_warmup": 3, "rate_warmup_on": "shape")")
                .find("rate_warmup_on"),
            std::string::npos);
  EXPECT_EQ(message(R"(, "start": [0.1], "solver": "adam", "rate_warmup": 3, "rate_warmup_on": "texels")"),
            "");
  EXPECT_NE(
      message(R"(, "start": [0.1], "estimator_options": {"aux-ray": 2})").find("estimator_options.aux-ray"),
      std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "estimator_options": {"aux-rays": 9})").find("not in [1, 8]"),
            std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "estimator_options": {"no-cv": 1})").find("true or false"),
            std::string::npos);
  EXPECT_NE(message(R"(, "start": [0.1], "estimator_options": {"kappa": "100"})").find("a number"),
            std::string::npos);
  EXPECT_EQ(message(R"(, "start": [0.1], "estimator_options": {"kappa": 100, "no-cv": true})"), "");
  // A parameter that is not a pose is refused by name when the problem is set up.
  const Scene truth = test::small_scene("opt_shadow_cube.json", 8);
  try {
    check_fit_parameter(find_parameter(truth, "floor_white.albedo"));
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("floor_white.albedo"), std::string::npos);
  }
}

// A heightfield problem's own keys: stages that do not refine, a border-only first grid, pose keys beside it.
TEST(Optimize, HeightfieldSpecErrorsNameTheKey) {
  const auto dir = test::fresh_dir("optimize-heightfield-spec");
  auto message = [&](const std::string& heightfield, const std::string& extra = "") {
    const auto path = dir / "h.json";
    std::ofstream(path) << R"({"name": "h", "scene": ")" << test::scene_path("opt_heightfield.json")
                        << R"(", "estimators": ["naive"], "heightfield": )" << heightfield << extra << "}";
    try {
      load_optimize_spec(path.string(), false);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(R"({"object": "terrain", "controls": [3, 5, 9], "iterations": [2, 2, 1]})"), "");
  EXPECT_NE(message(R"({"object": "terrain", "controls": [4, 8], "iterations": [2, 2]})").find("refine"),
            std::string::npos);
  EXPECT_NE(message(R"({"object": "terrain", "controls": [2, 3], "iterations": [2, 2]})").find("interior"),
            std::string::npos);
  EXPECT_NE(
      message(R"({"object": "terrain", "controls": [3, 5], "iterations": [2]})").find("one count per stage"),
      std::string::npos);
  EXPECT_NE(message(R"({"object": "terrain", "controls": [3], "iterations": [2]})", R"(, "start": [1])")
                .find("heightfield"),
            std::string::npos);
  EXPECT_NE(message(R"({"object": "terrain", "controls": [3], "iterations": [2], "smoothnes": 1})")
                .find("smoothnes"),
            std::string::npos);
}

// A target given as a file: the image the spec would render gives the same fit (to the file's float
// rounding); a file of another size is one line on stderr and no output.
TEST(Optimize, TargetFromAFile) {
  const auto dir = test::fresh_dir("optimize-target");
  const std::string scene = test::scene_path("opt_shadow_cube.json");
  Scene truth = load_scene(scene);
  truth.camera.width = truth.camera.height = 24;
  FitProblem render;
  render.spp = 256;
  render.seed = 7919;  // what the command renders the target with (seed + 7919)
  write_exr(render_for_fit(render, truth), (dir / "target.exr").string());
  truth.camera.width = 12;
  write_exr(render_for_fit(render, truth), (dir / "small.exr").string());
  auto run = [&](const std::string& name, const std::string& target) {
    std::ofstream(dir / (name + ".json"))
        << R"({"name": ")" << name << R"(", "scene": ")" << scene
        << R"(", "params": ["occluder.translate.x"], "start": [0.3], "size": [24, 24], "spp": 8,)"
        << R"( "target_spp": 256, "iterations": 4, "estimators": ["reparam"])" << target << "}";
    return test::run_visgrad("optimize " + (dir / (name + ".json")).string() + " --quiet --out " +
                             (dir / name).string());
  };
  const auto rendered = run("rendered", ""), from_file = run("file", R"(, "target": "target.exr")");
  ASSERT_EQ(rendered.exit_code, 0) << rendered.err;
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  const auto a = test::read_csv(dir / "rendered" / "reparam" / "iterations.csv"),
             b = test::read_csv(dir / "file" / "reparam" / "iterations.csv");
  ASSERT_EQ(a.size(), b.size());
  for (size_t r = 1; r < a.size(); ++r) {  // the file holds floats: equal up to their rounding
    EXPECT_NEAR(std::stod(a[r][2]), std::stod(b[r][2]), 1e-5 * std::stod(a[r][2]));  // loss
    EXPECT_NEAR(std::stod(a[r][4]), std::stod(b[r][4]), 1e-5);                       // x
  }
  EXPECT_LT(std::stod(b.back()[3]), 0.5);  // and the fit got somewhere
  const auto wrong = run("wrong", R"(, "target": "small.exr")");
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.err.find("12×24"), std::string::npos) << wrong.err;
  EXPECT_EQ(std::count(wrong.err.begin(), wrong.err.end(), '\n'), 1) << wrong.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "wrong"));
}

}  // namespace vg
