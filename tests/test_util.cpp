#include "test_util.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_file.h"
#include "estimators/reference_cache.h"

namespace vg::test {

RenderAgreement render_agreement(const Image& primal_a, const Image& gradient_a, const Image& primal_b,
                                 const Image& gradient_b) {
  RenderAgreement r;
  for (size_t i = 0; i < primal_a.values().size(); ++i) {
    r.primal_peak = std::max(r.primal_peak, std::abs(primal_a.values()[i]));
    r.gradient_peak = std::max(r.gradient_peak, std::abs(gradient_a.values()[i]));
    r.worst = std::max({r.worst, std::abs(primal_a.values()[i] - primal_b.values()[i]),
                        std::abs(gradient_a.values()[i] - gradient_b.values()[i])});
  }
  return r;
}

Image fd_reference_image(const Scene& scene, const Parameter& p, int spp, double eps) {
  ReferenceSettings rs;
  rs.spp = spp;
  rs.eps = eps;
  rs.seed = 1000003;
  rs.cache_dir = "";
  return fd_reference(scene, p, rs, TileOptions{}).gradient;
}

void expect_finite_on_shipped_scenes(const std::string& estimator) {
  for (const char* name : {"shadow.json", "fig3_sharp.json", "fig3_smooth.json", "fig3_shadow.json",
                           "fig3_glossy.json", "fig3_dielectric.json"}) {
    Scene scene = small_scene(name, 12);
    const Parameter p = find_parameter(
        scene, std::string(name) == "shadow.json" ? "occluder.translate.x" : "object.rotate.y");
    Estimate e = estimate(scene, estimator, &p, 2, 3);
    // Non-finite samples are dropped and counted, so the count is the check; the images must still hold a
    // render (a run that dropped everything would leave a finite, all-zero gradient).
    EXPECT_EQ(e.nonfinite_total(), 0u) << estimator << " on " << name;
    double largest = 0;
    for (double v : e.primal.values()) ASSERT_TRUE(std::isfinite(v)) << estimator << " on " << name;
    for (double v : e.gradient().values()) largest = std::max(largest, std::abs(v));
    EXPECT_GT(largest, 0) << estimator << " on " << name << ": an all-zero gradient";
  }
}

std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text_file(file.string()));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        row.back() += '"', ++i;
      else if (c == '"')
        quoted = !quoted;
      else if (c == ',' && !quoted)
        row.emplace_back();
      else
        row.back() += c;
    }
    rows.push_back(row);
  }
  return rows;
}

CommandResult run_visgrad(const std::string& args) {
  auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(std::rand());
  const auto out = dir / ("visgrad-out-" + tag), err = dir / ("visgrad-err-" + tag);
  const std::string cmd = std::string(VISGRAD_BIN) + " " + args + " >" + out.string() + " 2>" + err.string();
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text_file(out.string());
  r.err = read_text_file(err.string());
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace vg::test
