// The estimator options are defined once (estimators/option_table.h): the command line takes every one of
// them with its range, docs/cli.md shows the table they make, and each sets what it says.
#include "estimators/option_table.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "test_util.h"

namespace vg {

TEST(OptionTable, DocsAgree) {
  const std::string docs = read_text_file(std::string(VISGRAD_SOURCE_DIR) + "/docs/cli.md");
  const std::string begin = "<!-- options:begin -->\n", end = "<!-- options:end -->";
  const size_t a = docs.find(begin), b = docs.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(docs.substr(a + begin.size(), b - a - begin.size()), estimator_options_markdown())
      << "docs/cli.md's option table is out of date: paste 'visgrad estimators --options-markdown'";
}

TEST(OptionTable, EachOptionSetsWhatItSaysAndChecksItsRange) {
  EstimatorOptions o;
  set_estimator_option(o, *find_estimator_option("aux-rays"), 2);
  set_estimator_option(o, *find_estimator_option("no_cv"), 1);  // the Python spelling finds it too
  set_estimator_option(o, *find_estimator_option("edge-spp"), 7);
  set_estimator_option(o, *find_estimator_option("edge-linear-scan"), 1);
  EXPECT_EQ(o.reparam.aux_rays, 2);
  EXPECT_FALSE(o.reparam.control_variates);
  EXPECT_EQ(o.edge.primary_spp, 7);
  EXPECT_FALSE(o.edge.hierarchy);
  auto message = [](const char* name, double v) {
    EstimatorOptions e;
    try {
      set_estimator_option(e, *find_estimator_option(name), v);
    } catch (const std::invalid_argument& x) {
      return std::string(x.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message("aux-rays", 9), "--aux-rays: 9 is not in [1, 8]");
  EXPECT_EQ(message("aux-rays", 2.5), "--aux-rays: 2.5 is not an integer");
  EXPECT_EQ(message("kappa", 0.5), "--kappa: 0.5 is not in [1, 10000000]");
  EXPECT_EQ(find_estimator_option("grazing-occluder"), nullptr);  // deleted: no test, no experiment used it
}

// Every option of the table is a flag of render and compare, refused out of its range with the table's
// message, before anything is written.
TEST(OptionTable, TheCommandLineTakesEveryOption) {
  const auto dir = test::fresh_dir("option-table");
  const std::string scene = test::scene_path("shadow.json");
  for (const OptionSpec& spec : estimator_options_table()) {
    const std::string value = spec.kind == OptionSpec::Kind::kFlag ? "" : " " + spec.default_text;
    const std::string given = spec.default_text == "--spp" ? " 2" : value;
    const test::CommandResult ok = test::run_visgrad("render " + scene +
                                                     " --param occluder.translate.x --size 4x4 "
                                                     "--spp 1 --quiet --out " +
                                                     (dir / "ok").string() + " --" + spec.name + given);
    EXPECT_EQ(ok.exit_code, 0) << spec.name << ": " << ok.err;
    if (spec.kind == OptionSpec::Kind::kFlag) continue;
    const test::CommandResult bad =
        test::run_visgrad("render " + scene + " --param occluder.translate.x --size 4x4 --quiet --out " +
                          (dir / "bad").string() + " --" + spec.name + " 1e9");
    EXPECT_NE(bad.exit_code, 0) << spec.name;
    EXPECT_NE(bad.err.find("--" + spec.name + ": 1000000000 is not in"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad")) << spec.name;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace vg
