// The command-line contract (docs/design.md § Command line and outputs, docs/cli.md): outputs on success, and
// on bad input a one-line error naming what is wrong, a non-zero exit, and no output written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "test_util.h"

namespace vg {

namespace fs = std::filesystem;

namespace {

const char* kSceneWithMesh = R"({
  "camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0], "up": [0, 0, 1]}, "size": [8, 8]},
  "materials": {"white": {"type": "diffuse"}},
  "objects": {
    "thing": {"shape": {"mesh": "thing.obj"}, "material": "white"},
    "light": {"shape": {"generator": "rectangle"}, "transform": {"translate": [0, 0, 3], "rotate": [180, 0, 0]},
              "emitter": {"type": "smooth_area", "radiance": 5}}
  }
})";

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

int count_files(const fs::path& dir) {
  if (!fs::exists(dir)) return 0;
  int n = 0;
  for (auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

// Runs `render` on a scene whose thing.obj has the given content; expects failure with `message`.
void expect_render_fails(const std::string& scene_text, const std::string& obj_text, const std::string& extra,
                         const std::string& message) {
  fs::path dir = test::fresh_dir("cli-bad");
  write(dir / "scene.json", scene_text);
  if (!obj_text.empty()) write(dir / "thing.obj", obj_text);
  fs::path out = dir / "out";
  auto r = test::run_visgrad("render " + (dir / "scene.json").string() + " --quiet --out " + out.string() +
                             " " + extra);
  EXPECT_NE(r.exit_code, 0) << message;
  EXPECT_NE(r.err.find(message), std::string::npos) << "stderr was: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line expected: " << r.err;
  EXPECT_EQ(count_files(out), 0) << "output written despite the error";
  fs::remove_all(dir);
}

const char* kGoodObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\n";

}  // namespace

TEST(Cli, RenderWritesTheContractFiles) {
  fs::path out = test::fresh_dir("cli-render");
  auto r = test::run_visgrad("render " + test::scene_path("shadow.json") +
                             " --param occluder.translate.x --spp 2 --size 12x10 --threads 2 --quiet --out " +
                             out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"primal.exr", "primal.png", "grad.exr", "grad.png", "run.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  auto run = nlohmann::json::parse(read_text_file((out / "run.json").string()));
  for (const char* k : {"scene", "estimator", "param", "spp", "seed", "size", "threads", "time_s", "rays",
                        "peak_rss_mb", "nonfinite"})
    EXPECT_TRUE(run.contains(k)) << k;
  EXPECT_EQ(run["estimator"], "naive");
  EXPECT_EQ(run["size"][0], 12);
  EXPECT_EQ(run["size"][1], 10);
  EXPECT_GT(run["rays"].get<double>(), 12 * 10 * 2);
  EXPECT_EQ(read_exr((out / "grad.exr").string()).width(), 12);
  fs::remove_all(out);
}

TEST(Cli, CompareJsonFollowsTheContract) {
  fs::path dir = test::fresh_dir("cli-compare");
  auto r =
      test::run_visgrad("compare " + test::scene_path("shadow.json") +
                        " --param occluder.translate.x --estimators naive,fd --spp 4 --runs 2 --size 12x12"
                        " --reference-spp 64 --fd-eps 0.03 --json --quiet --cache " +
                        (dir / "cache").string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["param"], "occluder.translate.x");
  EXPECT_EQ(j["reference"]["estimator"], "fd");
  EXPECT_EQ(j["reference"]["spp"], 64);
  ASSERT_EQ(j["results"].size(), 2u);
  for (const auto& res : j["results"]) {
    for (const char* k : {"estimator", "spp", "runs", "time_s", "mae_rel", "rmse", "bias_rel", "std_rel",
                          "max_rel", "proj", "nonfinite"})
      EXPECT_TRUE(res.contains(k)) << k;
    EXPECT_EQ(res["runs"], 2);
    EXPECT_TRUE(res["std_rel"].is_number());
  }
  for (const char* f : {"compare.json", "compare.csv", "compare.md", "gradients.png", "grad_naive.png",
                        "grad_fd.png", "reference.exr", "primal.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  // The reference and its independent twin (another seed; their MAE_rel is the reference's noise floor) were
  // cached, EXR and JSON each, and a second run reads them back.
  EXPECT_EQ(count_files(dir / "cache"), 4);
  EXPECT_GT(j["reference"]["reference_error"].get<double>(), 0.0);
  EXPECT_EQ(j["reference"]["richardson"], false);
  auto again = test::run_visgrad("compare " + test::scene_path("shadow.json") +
                                 " --param occluder.translate.x --estimators naive --spp 4 --size 12x12"
                                 " --reference-spp 64 --fd-eps 0.03 --json --quiet --cache " +
                                 (dir / "cache").string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["results"][0]["mae_rel"], j["results"][0]["mae_rel"]);
  fs::remove_all(dir);
}

TEST(Cli, BadInputIsAOneLineErrorAndWritesNothing) {
  const std::string good = kSceneWithMesh;
  expect_render_fails("{ \"camera\": ", kGoodObj, "", "malformed JSON");
  std::string unknown_key = good;
  unknown_key.replace(unknown_key.find("\"materials\""), 11, "\"materialz\"");
  expect_render_fails(unknown_key, kGoodObj, "", "materialz: unknown key");
  expect_render_fails(good, "", "", "thing.obj: mesh file not found");
  expect_render_fails(good, "v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\n", "",
                      "thing.obj: line 3 has a non-finite number");
  expect_render_fails(good, "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\n", "",
                      "triangle 0 has zero area");
  expect_render_fails(good, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "", "thing.obj: cannot use mesh");
  expect_render_fails(good, kGoodObj, "--param thing.translate.w", "unknown parameter 'thing.translate.w'");
  expect_render_fails(good, kGoodObj, "--param thing.translate.x --estimator magic",
                      "unknown estimator 'magic'");
  expect_render_fails(good, kGoodObj, "--estimator fd", "needs --param");
  expect_render_fails(good, kGoodObj, "--size 100000x3", "--size");
}

TEST(Cli, ParamsAndEstimatorsList) {
  auto p = test::run_visgrad("params " + test::scene_path("shadow.json"));
  ASSERT_EQ(p.exit_code, 0);
  EXPECT_NE(p.out.find("occluder.translate.x"), std::string::npos);
  EXPECT_NE(p.out.find("floor_white.albedo"), std::string::npos);
  auto e = test::run_visgrad("estimators");
  ASSERT_EQ(e.exit_code, 0);
  for (const char* n : {"naive", "fd", "none"}) EXPECT_NE(e.out.find(n), std::string::npos) << n;
  EXPECT_EQ(test::run_visgrad("render --help").exit_code, 0);
  EXPECT_NE(test::run_visgrad("render").exit_code, 0);
}

}  // namespace vg

namespace vg {

// --reference-richardson's reference is (4·g(h/2) − g(h))/3 of the two fd references it names (the same spp
// and seed), here rebuilt from two renders; and on the shadow's boundary it is closer to edge sampling at
// high spp than fd at step h alone (the O(h²) term it cancels).
TEST(Cli, RichardsonReferenceCombinesTwoSteps) {
  const fs::path dir = fs::temp_directory_path() / ("visgrad-richardson-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string common = test::scene_path("fig3_sharp.json") + " --param object.translate.x --size 24x24";
  auto r =
      test::run_visgrad("compare " + common +
                        " --estimators naive --spp 2 --reference-spp 32 --fd-eps 0.1 --reference-richardson"
                        " --no-reference-error --quiet --cache '' --out " +
                        (dir / "rich").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* eps : {"0.1", "0.05"}) {
    auto f =
        test::run_visgrad("render " + common + " --estimator fd --spp 32 --seed 1000003 --quiet --fd-eps " +
                          eps + " --out " + (dir / eps).string());
    ASSERT_EQ(f.exit_code, 0) << f.err;
  }
  const Image rich = read_exr((dir / "rich" / "reference.exr").string());
  const Image coarse = read_exr((dir / "0.1" / "grad.exr").string()),
              fine = read_exr((dir / "0.05" / "grad.exr").string());
  double peak = 0, worst = 0, differs = 0;
  for (size_t i = 0; i < rich.values().size(); ++i) {
    const double expected = (4 * fine.values()[i] - coarse.values()[i]) / 3;
    peak = std::max(peak, std::abs(expected));
    worst = std::max(worst, std::abs(rich.values()[i] - expected));
    differs = std::max(differs, std::abs(rich.values()[i] - fine.values()[i]));
  }
  EXPECT_GT(peak, 0.1);
  EXPECT_LT(worst, 1e-5 * peak);    // float rounding only
  EXPECT_GT(differs, 0.01 * peak);  // and not simply g(h/2)
  const auto j = nlohmann::json::parse(read_text_file((dir / "rich" / "compare.json").string()));
  EXPECT_EQ(j["reference"]["estimator"], "fd-richardson");
  EXPECT_TRUE(j["reference"]["reference_error"].is_null());  // --no-reference-error
  fs::remove_all(dir);
}

}  // namespace vg
