// Many parameters in one request: the passes a list is split into, the --param list with globs, and every
// estimator's gradient of parameter k from a multi-parameter request against its single-parameter request
// with the same seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "estimators/param_passes.h"
#include "test_util.h"

namespace vg {
namespace {

std::vector<std::string> names_of(const std::vector<Parameter>& params) {
  std::vector<std::string> out;
  for (const auto& p : params) out.push_back(p.name);
  return out;
}

// Largest |a − b| over both images, relative to the larger peak.
double relative_difference(const Image& a, const Image& b) {
  double peak = 0, worst = 0;
  for (size_t i = 0; i < a.values().size(); ++i) {
    peak = std::max({peak, std::abs(a.values()[i]), std::abs(b.values()[i])});
    worst = std::max(worst, std::abs(a.values()[i] - b.values()[i]));
  }
  return peak > 0 ? worst / peak : worst;
}

}  // namespace

TEST(ManyParams, PassesTakeTheWidestWidthWhileSixteenRemainThenTheNarrowestThatHoldsTheRest) {
  auto widths = [](size_t k) {
    std::vector<std::pair<size_t, int>> out;  // (count, width)
    size_t next = 0;
    for (const ParamPass& p : param_passes(k)) {
      EXPECT_EQ(p.first, next);
      next += p.count;
      out.push_back({p.count, p.width});
    }
    EXPECT_EQ(next, k);
    return out;
  };
  using W = std::vector<std::pair<size_t, int>>;
  EXPECT_EQ(widths(0), W{});
  EXPECT_EQ(widths(1), (W{{1, 1}}));
  EXPECT_EQ(widths(3), (W{{3, 4}}));
  EXPECT_EQ(widths(4), (W{{4, 4}}));
  EXPECT_EQ(widths(5), (W{{5, 16}}));
  EXPECT_EQ(widths(16), (W{{16, 16}}));
  EXPECT_EQ(widths(18), (W{{16, 16}, {2, 4}}));
  EXPECT_EQ(widths(33), (W{{16, 16}, {16, 16}, {1, 1}}));
}

TEST(ManyParams, ParamListsWithGlobs) {
  const Scene scene = test::small_scene("fig3_sharp.json", 8);
  EXPECT_EQ(names_of(find_parameters(scene, "object.translate.*")),
            (std::vector<std::string>{"object.translate.x", "object.translate.y", "object.translate.z"}));
  // Items in the list's order, names in the scene's order within a glob; empty items are skipped.
  EXPECT_EQ(names_of(find_parameters(scene, "object.scale,,object.rotate.[xz]")),
            (std::vector<std::string>{"object.scale", "object.rotate.x", "object.rotate.z"}));
  const size_t pose = find_parameters(scene, "*.translate.?,*.rotate.?,*.scale").size();
  EXPECT_EQ(pose, 7 * scene.meshes.size() + 3);  // and camera.translate.{x,y,z}
  auto error = [&](const std::string& list) -> std::string {
    try {
      find_parameters(scene, list);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error("object.translate.x,nothing.*").find("--param 'nothing.*' matches no parameter"),
            std::string::npos);
  EXPECT_NE(error("object.translat.x").find("unknown parameter 'object.translat.x'"), std::string::npos);
  EXPECT_NE(error("object.translate.x,*.translate.x")
                .find("object.translate.x is selected twice (by 'object.translate.x' and '*.translate.x')"),
            std::string::npos);
  EXPECT_NE(error("object.scale,object.scale").find("selected twice"), std::string::npos);
  EXPECT_NE(error(",").find("no parameter given"), std::string::npos);
  // K = 0: a differentiating estimator needs at least one.
  EXPECT_THROW(test::estimate(scene, "naive", std::vector<Parameter>{}, 1, 0), std::runtime_error);
}

// Parameter k of one request of K equals its own request, up to rounding, for every estimator: naive, reparam
// and fd trace the same samples whatever the parameters (paths without derivatives are shaded in double from
// the state's own values, by a different route when the parameter set moves more meshes), and edge's and
// hybrid's edge set covers every mesh whichever parameters are asked for, so their boundary samples do not
// depend on the parameter set either (the z-test is for sampling that would; none does). K = 18 takes
// two passes (16, then 2 in a width of 4); the list mixes geometry, material, emitter and camera parameters.
TEST(ManyParams, EveryEstimatorGivesEachParameterWhatItsOwnRequestGives) {
  const Scene scene = test::small_scene("fig3_shadow.json", 12);
  const std::vector<Parameter> params =
      find_parameters(scene,
                      "object.translate.*,object.rotate.*,object.scale,floor.translate.?,light.translate.z,"
                      "camera.translate.x,*.albedo,light.radiance,floor.rotate.z,floor.scale,light.scale");
  ASSERT_EQ(params.size(), 18u);
  for (const char* estimator : {"naive", "fd", "reparam", "edge", "hybrid"}) {
    SCOPED_TRACE(estimator);
    const int spp = 2;
    const Estimate all = test::estimate(scene, estimator, params, spp, 3);
    ASSERT_EQ(all.gradients.size(), params.size());
    ASSERT_EQ(all.nonfinite.size(), params.size());
    for (size_t k = 0; k < params.size(); ++k) {
      SCOPED_TRACE(params[k].name);
      const Estimate one = test::estimate(scene, estimator, &params[k], spp, 3);
      EXPECT_LE(relative_difference(all.gradients[k], one.gradient()), 1e-12);
      EXPECT_EQ(all.nonfinite[k], one.nonfinite[0]);
      if (k == 0) {
        EXPECT_LE(relative_difference(all.primal, one.primal), 1e-14);
      }
    }
  }
}

// The CLI: a list with globs, one image per parameter, run.json's params and per-parameter counts; compare's
// rows per (estimator, parameter); a glob that matches nothing is a one-line error that writes nothing.
TEST(ManyParams, CommandLineTakesListsAndGlobs) {
  const auto dir = test::fresh_dir("many-params-cli");
  const std::string scene = test::scene_path("fig3_sharp.json");
  const test::CommandResult r = test::run_visgrad("render " + scene +
                                                  " --estimator naive --param 'object.translate.*' "
                                                  "--size 8x8 --spp 1 --quiet --out " +
                                                  (dir / "r").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* axis : {"x", "y", "z"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "r" / ("grad_object.translate." + std::string(axis) + ".exr")));
    EXPECT_TRUE(std::filesystem::exists(dir / "r" / ("grad_object.translate." + std::string(axis) + ".png")));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "r" / "grad.exr"));
  std::ifstream run_file(dir / "r" / "run.json");
  const nlohmann::json run = nlohmann::json::parse(run_file);
  EXPECT_EQ(run["params"].size(), 3u);
  EXPECT_TRUE(run["param"].is_null());
  EXPECT_EQ(run["nonfinite_per_param"]["object.translate.y"], 0);

  const test::CommandResult c =
      test::run_visgrad("compare " + scene +
                        " --estimators naive,fd --param object.translate.x,object.scale "
                        "--size 8x8 --spp 2 --reference-spp 16 --json --quiet --cache '' --out " +
                        (dir / "c").string());
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  ASSERT_EQ(j["results"].size(), 4u);
  EXPECT_EQ(j["results"][0]["estimator"], "naive");
  EXPECT_EQ(j["results"][0]["param"], "object.translate.x");
  EXPECT_EQ(j["results"][1]["param"], "object.scale");
  EXPECT_EQ(j["references"].size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(dir / "c" / "reference_object.scale.exr"));
  EXPECT_TRUE(std::filesystem::exists(dir / "c" / "grad_fd_object.scale.png"));
  const auto csv = test::read_csv(dir / "c" / "compare.csv");
  ASSERT_GE(csv.size(), 5u);
  EXPECT_EQ(csv[0][1], "param");
  EXPECT_EQ(csv[4][1], "object.scale");
  EXPECT_EQ(csv[0].back(), "reference_error");
  EXPECT_GT(std::stod(csv[4].back()), 0.0);  // each parameter's own reference's noise floor

  const test::CommandResult bad = test::run_visgrad("render " + scene +
                                                    " --param 'object.translate.x,nope*' "
                                                    "--size 8x8 --spp 1 --quiet --out " +
                                                    (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("'nope*' matches no parameter"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
}

}  // namespace vg
