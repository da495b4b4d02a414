// The experiment harness: specs are checked before anything runs, every shipped spec runs in --quick mode
// (cells in parallel with GNU parallel) into tables whose numbers are sane, and --emit-jobs + --collect give
// the same tables as a local run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "test_util.h"

namespace vg {

namespace {

namespace fs = std::filesystem;

// A one-scene spec in dir (scene paths are relative to the spec's folder).
fs::path tiny_spec(const fs::path& dir, const std::string& extra = "") {
  const fs::path spec = dir / "tiny.json";
  write_text_file(spec.string(), R"({"name": "tiny", "scenes": [")" + test::scene_path("shadow.json") +
                                     R"("], "params": ["occluder.translate.x"], "estimators": ["naive", "fd"],
    "spp": [4, 8], "size": [8, 8], "reference_spp": 64)" +
                                     extra + "}");
  return spec;
}

}  // namespace

TEST(Experiment, BadSpecsAreRefusedBeforeAnythingRuns) {
  const fs::path dir = test::fresh_dir("experiment-bad");
  const fs::path out = dir / "out";
  const std::pair<std::string, std::string> cases[] = {
      {R"(, "spp_typo": 3)", "spp_typo: unknown key"},
      {R"(, "runs": 0)", "runs"},
      {R"(, "quick": {"size": [4, 4], "warp": 1})", "quick.warp: unknown key"},
  };
  for (const auto& [extra, expected] : cases) {
    const test::CommandResult r =
        test::run_visgrad("experiment " + tiny_spec(dir, extra).string() + " --out " + out.string() +
                          (extra.find("quick") != std::string::npos ? " --quick" : ""));
    EXPECT_NE(r.exit_code, 0) << extra;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "output written for a bad spec: " << extra;
  }
  // An unknown parameter, estimator or estimator option is caught by the up-front check too.
  for (const std::string& bad :
       {std::string(R"({"name": "b", "scenes": [")") + test::scene_path("shadow.json") +
            R"("], "params": ["occluder.translate.w"], "estimators": ["naive"], "spp": [4]})",
        std::string(R"({"name": "b", "scenes": [")") + test::scene_path("shadow.json") +
            R"("], "params": ["occluder.translate.x"], "estimators": [{"estimator": "reparam",
                                     "options": ["--no-such-option"]}], "spp": [4]})"}) {
    write_text_file((dir / "bad.json").string(), bad);
    const test::CommandResult r =
        test::run_visgrad("experiment " + (dir / "bad.json").string() + " --out " + out.string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("visgrad: error:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

// --emit-jobs writes one command per cell; running those lines by hand and then --collect gives the table,
// with the same numbers as a local parallel run (same seeds, same cached reference).
TEST(Experiment, EmitJobsThenCollectMatchesALocalRun) {
  const fs::path dir = test::fresh_dir("experiment-emit");
  const fs::path spec = tiny_spec(dir);
  const std::string cache = " --cache " + (dir / "cache").string();
  const test::CommandResult emitted =
      test::run_visgrad("experiment " + spec.string() + " --emit-jobs " + (dir / "jobs.txt").string() +
                        " --out " + (dir / "remote").string() + cache);
  ASSERT_EQ(emitted.exit_code, 0) << emitted.err;
  std::istringstream jobs(read_text_file((dir / "jobs.txt").string()));
  std::vector<std::string> lines;
  for (std::string line; std::getline(jobs, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 2u);  // spp 4 and 8; naive and fd share a cell
  // Collecting before the cells ran fails and names what is missing.
  const test::CommandResult early =
      test::run_visgrad("experiment " + spec.string() + " --collect --out " + (dir / "remote").string());
  EXPECT_NE(early.exit_code, 0);
  EXPECT_NE(early.err.find("2 of 2 cells have no result"), std::string::npos) << early.err;
  for (const auto& line : lines) ASSERT_EQ(std::system((line + " > /dev/null").c_str()), 0) << line;
  const test::CommandResult collected =
      test::run_visgrad("experiment " + spec.string() + " --collect --out " + (dir / "remote").string());
  ASSERT_EQ(collected.exit_code, 0) << collected.err;

  const test::CommandResult local = test::run_visgrad(
      "experiment " + spec.string() + " --jobs 2 --quiet --out " + (dir / "local").string() + cache);
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const auto remote_rows = test::read_csv(dir / "remote" / "table.csv"),
             local_rows = test::read_csv(dir / "local" / "table.csv");
  ASSERT_EQ(remote_rows.size(), 5u);  // header + 2 spp × 2 estimators
  ASSERT_EQ(local_rows.size(), remote_rows.size());
  const auto header = remote_rows[0];
  const size_t mae = std::find(header.begin(), header.end(), "mae_rel") - header.begin();
  ASSERT_LT(mae, header.size());
  for (size_t i = 1; i < remote_rows.size(); ++i) EXPECT_EQ(remote_rows[i][mae], local_rows[i][mae]);
  const auto meta = nlohmann::json::parse(read_text_file((dir / "local" / "meta.json").string()));
  EXPECT_GT(meta.at("wall_time_s").get<double>(), 0);
  EXPECT_EQ(meta.at("commit").get<std::string>().size(), 40u);
  EXPECT_EQ(meta.at("cells").get<int>(), 2);
}

// Every shipped spec runs in --quick mode; every row has finite, plausible numbers.
TEST(Experiment, EveryShippedSpecRunsQuick) {
  const fs::path dir = test::fresh_dir("experiment-quick");
  int specs = 0;
  std::vector<std::string> refusals;
  for (const auto& entry : fs::directory_iterator(fs::path(VISGRAD_SOURCE_DIR) / "experiments")) {
    if (entry.path().extension() != ".json") continue;
    ++specs;
    const fs::path out = dir / entry.path().stem();
    const test::CommandResult r =
        test::run_visgrad("experiment " + entry.path().string() + " --quick --jobs 2 --quiet --out " +
                          out.string() + " --cache " + (dir / "cache").string());
    ASSERT_EQ(r.exit_code, 0) << entry.path() << ": " << r.err;
    const auto rows = test::read_csv(out / "table.csv");
    ASSERT_GE(rows.size(), 2u) << entry.path();
    const auto& header = rows[0];
    const size_t mae = std::find(header.begin(), header.end(), "mae_rel") - header.begin();
    const size_t nonfinite = std::find(header.begin(), header.end(), "nonfinite") - header.begin();
    const size_t refused = std::find(header.begin(), header.end(), "refused") - header.begin();
    ASSERT_LT(refused, header.size());
    for (size_t i = 1; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].size(), header.size()) << entry.path() << " row " << i;
      if (!rows[i][refused].empty()) {  // a recorded refusal has no numbers, and names what it refuses
        refusals.push_back(rows[i][0] + " " + rows[i][3]);
        EXPECT_EQ(rows[i][mae], "");
        EXPECT_TRUE(rows[i][refused].find("point light") != std::string::npos ||
                    rows[i][refused].find("pixel filter") != std::string::npos)
            << rows[i][refused];
        continue;
      }
      // A parameter whose reference is zero in view has no relative error, only its plain one.
      const size_t plain = std::find(header.begin(), header.end(), "mae") - header.begin();
      ASSERT_LT(plain, header.size());
      const double v = std::stod(rows[i][rows[i][mae].empty() ? plain : mae]);
      EXPECT_TRUE(std::isfinite(v) && v >= 0) << entry.path() << " row " << i;
      EXPECT_EQ(rows[i][nonfinite], "0") << entry.path() << " row " << i;
    }
    EXPECT_TRUE(fs::exists(out / "table.md"));
    EXPECT_TRUE(fs::exists(out / "meta.json"));
  }
  EXPECT_GE(specs, 6);
  // Only the boundary methods refuse: the point light, and reparam the box and the steep Gaussian.
  EXPECT_EQ(refusals, (std::vector<std::string>{"filter_box reparam", "filter_gaussian_steep reparam",
                                                "stab_point_light reparam", "stab_point_light edge",
                                                "stab_point_light hybrid"}));
  // The charts are drawn from those tables.
  const std::string plots = "VISGRAD_RESULTS=" + dir.string() + " VISGRAD_PLOTS=" + dir.string() + " " +
                            VISGRAD_SOURCE_DIR + "/plots/make_all > /dev/null";
  ASSERT_EQ(std::system(plots.c_str()), 0) << plots;
  for (const char* chart : {"fig3_mae.png", "fig3_grid.png", "fig6_cv.png", "fig10_complexity.png",
                            "fig11_bias.png", "convergence.png", "stability.png", "many_params.png"})
    EXPECT_GT(fs::file_size(dir / chart), 1000u) << chart;
}

}  // namespace vg
