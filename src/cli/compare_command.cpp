// visgrad compare SCENE --param P --estimators a,b,...: error of each estimator against an fd reference.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_common.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "estimators/reference_cache.h"
#include "metrics/error_metrics.h"

namespace vg::cli {

namespace {

struct CompareOptions {
  CommonOptions common;
  std::string param;
  std::vector<std::string> estimators;
  int runs = 1;
  std::string reference_file;
  int reference_spp = 1024;
  std::string cache_dir = "results/cache";
  bool json = false;
  bool record_refusals = false;
};

// The reference uses its own seed so that its noise is independent of the runs it judges.
constexpr uint64_t kReferenceSeedOffset = 1000003;

struct EstimatorResult {
  std::string name;
  int spp = 0;
  double time_s = 0;  // mean per run
  uint64_t nonfinite = 0;
  std::string refused;  ///< the estimator's Unsupported message, if it refused the scene
  RunStatistics stats;
  Image first_gradient, first_primal;
};

nlohmann::json or_null(double v) { return v >= 0 ? nlohmann::json(v) : nlohmann::json(nullptr); }

void run_compare(const CompareOptions& o) {
  Scene scene = prepare_scene(o.common);
  const Parameter param = find_parameter(scene, o.param);
  std::vector<const Estimator*> ests;
  std::vector<std::string> refusals;
  for (const auto& name : o.estimators) {
    const Estimator& e = find_estimator(name);
    if (!e.differentiates()) throw std::runtime_error("--estimators: '" + name + "' produces no gradient");
    try {
      e.check_supported(scene, &param);
      print_warnings(e, scene);
      refusals.emplace_back();
    } catch (const Unsupported& why) {
      if (!o.record_refusals) throw;
      refusals.push_back(why.what());
    }
    ests.push_back(&e);
  }
  const TileOptions tiles = tile_options(o.common);

  Reference ref;
  int ref_spp = o.reference_spp;
  if (!o.reference_file.empty()) {
    ref.gradient = read_exr(o.reference_file);
    ref.path = o.reference_file;
    ref_spp = 0;
    if (ref.gradient.width() != scene.camera.width || ref.gradient.height() != scene.camera.height)
      throw std::runtime_error(o.reference_file + ": reference is " + std::to_string(ref.gradient.width()) +
                               "x" + std::to_string(ref.gradient.height()) + " but the render is " +
                               std::to_string(scene.camera.width) + "x" +
                               std::to_string(scene.camera.height));
  } else {
    ReferenceSettings rs;
    rs.spp = o.reference_spp;
    rs.eps = o.common.fd_eps;
    rs.seed = o.common.seed + kReferenceSeedOffset;
    rs.cache_dir = o.cache_dir;
    TileOptions rt = tiles;
    ref = fd_reference(scene, param, rs, rt);
    if (!o.common.quiet)
      std::fprintf(stderr, "reference: fd, %d spp, eps %g, %s\n", rs.spp, rs.eps,
                   ref.from_cache ? ("cached " + ref.path).c_str() : "rendered");
  }

  std::vector<EstimatorResult> results;
  const int spp = effective_spp(o.common, scene);
  for (size_t i = 0; i < ests.size(); ++i) {
    const Estimator* est = ests[i];
    EstimatorResult r;
    r.name = est->name();
    r.spp = spp;
    r.refused = refusals[i];
    if (!r.refused.empty()) {
      results.push_back(std::move(r));
      continue;
    }
    std::vector<Image> grads;
    for (int k = 0; k < o.runs; ++k) {
      EstimateRequest req;
      req.scene = &scene;
      req.param = &param;
      req.spp = spp;
      req.seed = o.common.seed + k;
      req.tiles = tiles;
      req.options = estimator_options(o.common);
      Estimate e = run_estimator(*est, req);
      r.time_s += e.time_s / o.runs;
      r.nonfinite += e.nonfinite;
      if (k == 0) r.first_gradient = e.gradient, r.first_primal = e.primal;
      grads.push_back(std::move(e.gradient));
    }
    r.stats = run_statistics(grads, ref.gradient);
    results.push_back(std::move(r));
  }

  nlohmann::json j;
  j["scene"] = o.common.scene_path;
  j["param"] = param.name;
  j["size"] = {scene.camera.width, scene.camera.height};
  j["triangles"] = scene.triangle_count();
  j["edges"] = scene.edge_count();
  j["reference"] = {{"estimator", o.reference_file.empty() ? "fd" : "file"},
                    {"spp", ref_spp},
                    {"eps", o.common.fd_eps},
                    {"time_s", ref.time_s},
                    {"file", ref.path}};
  j["results"] = nlohmann::json::array();
  for (const auto& r : results) {
    if (!r.refused.empty()) {
      j["results"].push_back({{"estimator", r.name},
                              {"spp", r.spp},
                              {"runs", 0},
                              {"time_s", nullptr},
                              {"mae_rel", nullptr},
                              {"rmse", nullptr},
                              {"bias_rel", nullptr},
                              {"std_rel", nullptr},
                              {"max_rel", nullptr},
                              {"proj", nullptr},
                              {"nonfinite", 0},
                              {"refused", r.refused}});
      continue;
    }
    j["results"].push_back({{"estimator", r.name},
                            {"spp", r.spp},
                            {"runs", r.stats.runs},
                            {"time_s", r.time_s},
                            {"mae_rel", r.stats.mae_rel},
                            {"rmse", r.stats.rmse},
                            {"bias_rel", r.stats.bias_rel},
                            {"std_rel", or_null(r.stats.std_rel)},
                            {"max_rel", r.stats.max_rel},
                            {"proj", r.stats.projection},
                            {"nonfinite", r.nonfinite}});
  }
  std::vector<const EstimatorResult*> ran;
  for (const auto& r : results)
    if (r.refused.empty()) ran.push_back(&r);

  if (o.common.out != "") {
    make_output_dir(o.common.out);
    namespace fs = std::filesystem;
    const fs::path dir(o.common.out);
    write_text_file((dir / "compare.json").string(), j.dump(2) + "\n");
    std::ostringstream csv, md;
    csv << "estimator,spp,runs,time_s,mae_rel,rmse,bias_rel,std_rel,max_rel,proj,nonfinite,refused\n";
    md << "# " << param.name << " on " << o.common.scene_path << "\n\n"
       << "Reference: " << (o.reference_file.empty() ? "fd at " + std::to_string(ref_spp) + " spp" : ref.path)
       << ", eps " << o.common.fd_eps << ", " << scene.camera.width << "x" << scene.camera.height << ".\n\n"
       << "| estimator | spp | runs | time (s) | MAE_rel | RMSE | bias_rel | std_rel | max_rel | proj | "
          "non-finite |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : results) {
      if (!r.refused.empty()) {
        csv << r.name << ',' << r.spp << ",0,,,,,,,,0," << csv_quoted(r.refused) << "\n";
        md << "| " << r.name << " | " << r.spp << " | 0 | - | refused | - | - | - | - | - | - |\n";
        continue;
      }
      std::string std_rel = r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel) : "";
      csv << r.name << ',' << r.spp << ',' << r.stats.runs << ',' << r.time_s << ',' << r.stats.mae_rel << ','
          << r.stats.rmse << ',' << r.stats.bias_rel << ',' << std_rel << ',' << r.stats.max_rel << ','
          << r.stats.projection << ',' << r.nonfinite << ",\n";
      char line[512];
      std::snprintf(
          line, sizeof line, "| %s | %d | %d | %.3f | %.4f | %.4g | %.4f | %s | %.3g | %.3f | %llu |\n",
          r.name.c_str(), r.spp, r.stats.runs, r.time_s, r.stats.mae_rel, r.stats.rmse, r.stats.bias_rel,
          r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel).substr(0, 6).c_str() : "-", r.stats.max_rel,
          r.stats.projection, (unsigned long long)r.nonfinite);
      md << line;
    }
    for (const auto& r : results)
      if (!r.refused.empty()) md << "\n" << r.name << " refused: " << r.refused << "\n";
    md << "\n`gradients.png`, left to right: reference";
    for (const auto* r : ran) md << " | " << r->name;
    md << " (blue negative, white zero, red positive, one symmetric scale).\n";
    write_text_file((dir / "compare.csv").string(), csv.str());
    write_text_file((dir / "compare.md").string(), md.str());
    write_exr(ref.gradient, (dir / "reference.exr").string());
    if (!ran.empty()) {
      write_exr(ran.front()->first_primal, (dir / "primal.exr").string());
      write_png_radiance(ran.front()->first_primal, (dir / "primal.png").string());
    }
    const double scale = gradient_display_scale(ref.gradient);
    std::vector<const Image*> row = {&ref.gradient};
    for (const auto* r : ran) {
      write_exr(r->first_gradient, (dir / ("grad_" + r->name + ".exr")).string());
      write_png_gradient_row({&ref.gradient, &r->first_gradient},
                             (dir / ("grad_" + r->name + ".png")).string(), scale);
      row.push_back(&r->first_gradient);
    }
    write_png_gradient_row(row, (dir / "gradients.png").string(), scale);
  }

  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf(
        "%s  %s  (reference: %s)\n", o.common.scene_path.c_str(), param.name.c_str(),
        o.reference_file.empty() ? ("fd " + std::to_string(ref_spp) + " spp").c_str() : ref.path.c_str());
    std::printf("%-10s %6s %5s %10s %9s %10s %9s %9s %9s %7s %9s\n", "estimator", "spp", "runs", "time_s",
                "MAE_rel", "RMSE", "bias_rel", "std_rel", "max_rel", "proj", "nonfinite");
    for (const auto& r : results)
      if (!r.refused.empty())
        std::printf("%-10s %6d refused: %s\n", r.name.c_str(), r.spp, r.refused.c_str());
      else
        std::printf("%-10s %6d %5d %10.3f %9.4f %10.4g %9.4f %9s %9.3g %7.3f %9llu\n", r.name.c_str(), r.spp,
                    r.stats.runs, r.time_s, r.stats.mae_rel, r.stats.rmse, r.stats.bias_rel,
                    r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel).substr(0, 7).c_str() : "-",
                    r.stats.max_rel, r.stats.projection, (unsigned long long)r.nonfinite);
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  static CompareOptions o;
  auto* cmd = app.add_subcommand("compare", "compare gradient estimators against an fd reference");
  add_common_options(*cmd, o.common, "");
  cmd->add_option("--param", o.param, "parameter to differentiate (see 'visgrad params SCENE')")->required();
  cmd->add_option("--estimators", o.estimators, "comma-separated estimators, e.g. naive,fd")
      ->required()
      ->delimiter(',');
  cmd->add_option("--runs", o.runs, "independent runs per estimator (seeds seed..seed+runs-1)")
      ->check(CLI::Range(1, 10000));
  auto* ref_file = cmd->add_option("--reference", o.reference_file, "reference gradient (EXR) instead of fd")
                       ->check(CLI::ExistingFile);
  cmd->add_option("--reference-spp", o.reference_spp, "spp of the fd reference (default 1024)")
      ->check(CLI::Range(1, 1 << 24))
      ->excludes(ref_file);
  cmd->add_option("--cache", o.cache_dir, "folder of cached references ('' for none)")->capture_default_str();
  cmd->add_flag("--json", o.json, "print one JSON object on stdout");
  cmd->add_flag("--record-refusals", o.record_refusals,
                "an estimator that refuses the scene (e.g. a point light) is recorded as refused, with its "
                "message, instead of failing the command");
  cmd->callback([] { run_compare(o); });
}

}  // namespace vg::cli
