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
  std::string param;
  int spp = 0;
  double time_s = 0;  // mean per run, for all the parameters of the run
  uint64_t nonfinite = 0;
  std::string refused;  ///< the estimator's Unsupported message, if it refused the scene
  RunStatistics stats;
  Image first_gradient, first_primal;  ///< first_primal: the first parameter's row only
};

nlohmann::json or_null(double v) { return v >= 0 ? nlohmann::json(v) : nlohmann::json(nullptr); }

void run_compare(const CompareOptions& o) {
  Scene scene = prepare_scene(o.common);
  const std::vector<Parameter> params = find_parameters(scene, o.param);
  const size_t K = params.size();
  std::vector<const Estimator*> ests;
  std::vector<std::string> refusals;
  for (const auto& name : o.estimators) {
    const Estimator& e = find_estimator(name);
    if (!e.differentiates()) throw std::runtime_error("--estimators: '" + name + "' produces no gradient");
    try {
      e.check_supported(scene, params);
      print_warnings(e, scene);
      refusals.emplace_back();
    } catch (const Unsupported& why) {
      if (!o.record_refusals) throw;
      refusals.push_back(why.what());
    }
    ests.push_back(&e);
  }
  const TileOptions tiles = tile_options(o.common);

  // One reference per parameter: a file (one parameter only), or fd, cached.
  std::vector<Reference> refs(K);
  int ref_spp = o.reference_spp;
  if (!o.reference_file.empty()) {
    if (K != 1)
      throw std::runtime_error(
          "--reference: a reference file holds one parameter's gradient, and --param names " +
          std::to_string(K));
    refs[0].gradient = read_exr(o.reference_file);
    refs[0].path = o.reference_file;
    ref_spp = 0;
    if (refs[0].gradient.width() != scene.camera.width || refs[0].gradient.height() != scene.camera.height)
      throw std::runtime_error(
          o.reference_file + ": reference is " + std::to_string(refs[0].gradient.width()) + "x" +
          std::to_string(refs[0].gradient.height()) + " but the render is " +
          std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height));
  } else {
    ReferenceSettings rs;
    rs.spp = o.reference_spp;
    rs.eps = o.common.fd_eps;
    rs.seed = o.common.seed + kReferenceSeedOffset;
    rs.cache_dir = o.cache_dir;
    for (size_t k = 0; k < K; ++k) {
      refs[k] = fd_reference(scene, params[k], rs, tiles);
      if (!o.common.quiet)
        std::fprintf(stderr, "reference %s: fd, %d spp, eps %g, %s\n", params[k].name.c_str(), rs.spp, rs.eps,
                     refs[k].from_cache ? ("cached " + refs[k].path).c_str() : "rendered");
    }
  }

  // Each run renders every parameter at once; its results are one row per (estimator, parameter).
  std::vector<EstimatorResult> results;
  const int spp = effective_spp(o.common, scene);
  for (size_t i = 0; i < ests.size(); ++i) {
    const Estimator* est = ests[i];
    std::vector<EstimatorResult> rows(K);
    for (size_t k = 0; k < K; ++k)
      rows[k].name = est->name(), rows[k].param = params[k].name, rows[k].spp = spp,
      rows[k].refused = refusals[i];
    if (!refusals[i].empty()) {
      results.insert(results.end(), rows.begin(), rows.end());
      continue;
    }
    std::vector<std::vector<Image>> grads(K);
    for (int run = 0; run < o.runs; ++run) {
      EstimateRequest req;
      req.scene = &scene;
      req.params = params;
      req.spp = spp;
      req.seed = o.common.seed + run;
      req.tiles = tiles;
      req.options = estimator_options(o.common);
      Estimate e = run_estimator(*est, req);
      if (run == 0) rows[0].first_primal = e.primal;  // primal.png: once, not once per parameter
      for (size_t k = 0; k < K; ++k) {
        rows[k].time_s += e.time_s / o.runs;
        rows[k].nonfinite += e.nonfinite[k];
        if (run == 0) rows[k].first_gradient = e.gradients[k];
        grads[k].push_back(std::move(e.gradients[k]));
      }
    }
    for (size_t k = 0; k < K; ++k) rows[k].stats = run_statistics(grads[k], refs[k].gradient);
    results.insert(results.end(), std::make_move_iterator(rows.begin()), std::make_move_iterator(rows.end()));
  }

  auto reference_json = [&](size_t k) {
    return nlohmann::json{{"estimator", o.reference_file.empty() ? "fd" : "file"},
                          {"param", params[k].name},
                          {"spp", ref_spp},
                          {"eps", o.common.fd_eps},
                          {"time_s", refs[k].time_s},
                          {"file", refs[k].path}};
  };
  nlohmann::json j;
  j["scene"] = o.common.scene_path;
  j["param"] = K == 1 ? nlohmann::json(params[0].name) : nlohmann::json(nullptr);
  j["params"] = nlohmann::json::array();
  for (const auto& p : params) j["params"].push_back(p.name);
  j["size"] = {scene.camera.width, scene.camera.height};
  j["triangles"] = scene.triangle_count();
  j["edges"] = scene.edge_count();
  j["reference"] = reference_json(0);
  j["references"] = nlohmann::json::array();
  for (size_t k = 0; k < K; ++k) j["references"].push_back(reference_json(k));
  j["results"] = nlohmann::json::array();
  for (const auto& r : results) {
    if (!r.refused.empty()) {
      j["results"].push_back({{"estimator", r.name},
                              {"param", r.param},
                              {"spp", r.spp},
                              {"runs", 0},
                              {"time_s", nullptr},
                              {"mae_rel", nullptr},
                              {"rmse", nullptr},
                              {"bias_rel", nullptr},
                              {"std_rel", nullptr},
                              {"max_rel", nullptr},
                              {"proj", nullptr},
                              {"mae", nullptr},
                              {"ref_peak", nullptr},
                              {"nonfinite", 0},
                              {"refused", r.refused}});
      continue;
    }
    j["results"].push_back({{"estimator", r.name},
                            {"param", r.param},
                            {"spp", r.spp},
                            {"runs", r.stats.runs},
                            {"time_s", r.time_s},
                            {"mae_rel", r.stats.mae_rel},
                            {"rmse", r.stats.rmse},
                            {"bias_rel", r.stats.bias_rel},
                            {"std_rel", or_null(r.stats.std_rel)},
                            {"max_rel", r.stats.max_rel},
                            {"proj", r.stats.projection},
                            {"mae", r.stats.mae},
                            {"ref_peak", r.stats.ref_peak},
                            {"nonfinite", r.nonfinite}});
  }

  if (o.common.out != "") {
    make_output_dir(o.common.out);
    namespace fs = std::filesystem;
    const fs::path dir(o.common.out);
    write_text_file((dir / "compare.json").string(), j.dump(2) + "\n");
    std::ostringstream csv, md;
    csv << "estimator,param,spp,runs,time_s,mae_rel,rmse,bias_rel,std_rel,max_rel,proj,mae,ref_peak,"
           "nonfinite,"
           "refused\n";
    md << "# " << (K == 1 ? params[0].name : std::to_string(K) + " parameters") << " on "
       << o.common.scene_path << "\n\n"
       << "Reference: "
       << (o.reference_file.empty() ? "fd at " + std::to_string(ref_spp) + " spp" : refs[0].path) << ", eps "
       << o.common.fd_eps << ", " << scene.camera.width << "x" << scene.camera.height
       << (K > 1 ? "; time (s) is one run for all the parameters" : "") << ".\n\n"
       << "| estimator | param | spp | runs | time (s) | MAE_rel | RMSE | bias_rel | std_rel | max_rel | "
          "proj | "
          "non-finite |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : results) {
      if (!r.refused.empty()) {
        csv << r.name << ',' << r.param << ',' << r.spp << ",0,,,,,,,,,,0," << csv_quoted(r.refused) << "\n";
        md << "| " << r.name << " | " << r.param << " | " << r.spp
           << " | 0 | - | refused | - | - | - | - | - | - |\n";
        continue;
      }
      std::string std_rel = r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel) : "";
      csv << r.name << ',' << r.param << ',' << r.spp << ',' << r.stats.runs << ',' << r.time_s << ','
          << r.stats.mae_rel << ',' << r.stats.rmse << ',' << r.stats.bias_rel << ',' << std_rel << ','
          << r.stats.max_rel << ',' << r.stats.projection << ',' << r.stats.mae << ',' << r.stats.ref_peak
          << ',' << r.nonfinite << ",\n";
      char line[512];
      std::snprintf(
          line, sizeof line, "| %s | %s | %d | %d | %.3f | %.4f | %.4g | %.4f | %s | %.3g | %.3f | %llu |\n",
          r.name.c_str(), r.param.c_str(), r.spp, r.stats.runs, r.time_s, r.stats.mae_rel, r.stats.rmse,
          r.stats.bias_rel, r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel).substr(0, 6).c_str() : "-",
          r.stats.max_rel, r.stats.projection, (unsigned long long)r.nonfinite);
      md << line;
    }
    for (const auto& r : results)
      if (!r.refused.empty() && r.param == params[0].name)
        md << "\n" << r.name << " refused: " << r.refused << "\n";
    // Images: per parameter (suffixed _<param> when there are several) the reference, each estimator's first
    // run beside it, and one row of all of them.
    for (size_t k = 0; k < K; ++k) {
      const std::string suffix = K == 1 ? "" : "_" + params[k].name;
      std::vector<const EstimatorResult*> ran;
      for (const auto& r : results)
        if (r.refused.empty() && r.param == params[k].name) ran.push_back(&r);
      if (k == 0) {
        md << "\n`gradients" << (K == 1 ? "" : "_<param>") << ".png`, left to right: reference";
        for (const auto* r : ran) md << " | " << r->name;
        md << " (blue negative, white zero, red positive, one symmetric scale).\n";
        if (!ran.empty()) {
          write_exr(ran.front()->first_primal, (dir / "primal.exr").string());
          write_png_radiance(ran.front()->first_primal, (dir / "primal.png").string());
        }
      }
      write_exr(refs[k].gradient, (dir / ("reference" + suffix + ".exr")).string());
      const double scale = gradient_display_scale(refs[k].gradient);
      std::vector<const Image*> row = {&refs[k].gradient};
      for (const auto* r : ran) {
        write_exr(r->first_gradient, (dir / ("grad_" + r->name + suffix + ".exr")).string());
        write_png_gradient_row({&refs[k].gradient, &r->first_gradient},
                               (dir / ("grad_" + r->name + suffix + ".png")).string(), scale);
        row.push_back(&r->first_gradient);
      }
      write_png_gradient_row(row, (dir / ("gradients" + suffix + ".png")).string(), scale);
    }
    write_text_file((dir / "compare.csv").string(), csv.str());
    write_text_file((dir / "compare.md").string(), md.str());
  }

  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf(
        "%s  (reference: %s)\n", o.common.scene_path.c_str(),
        o.reference_file.empty() ? ("fd " + std::to_string(ref_spp) + " spp").c_str() : refs[0].path.c_str());
    std::printf("%-10s %-24s %6s %5s %10s %9s %10s %9s %9s %9s %7s %9s\n", "estimator", "param", "spp",
                "runs", "time_s", "MAE_rel", "RMSE", "bias_rel", "std_rel", "max_rel", "proj", "nonfinite");
    for (const auto& r : results)
      if (!r.refused.empty())
        std::printf("%-10s %-24s %6d refused: %s\n", r.name.c_str(), r.param.c_str(), r.spp,
                    r.refused.c_str());
      else
        std::printf("%-10s %-24s %6d %5d %10.3f %9.4f %10.4g %9.4f %9s %9.3g %7.3f %9llu\n", r.name.c_str(),
                    r.param.c_str(), r.spp, r.stats.runs, r.time_s, r.stats.mae_rel, r.stats.rmse,
                    r.stats.bias_rel,
                    r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel).substr(0, 7).c_str() : "-",
                    r.stats.max_rel, r.stats.projection, (unsigned long long)r.nonfinite);
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  static CompareOptions o;
  auto* cmd = app.add_subcommand("compare", "compare gradient estimators against an fd reference");
  add_common_options(*cmd, o.common, "");
  cmd->add_option(
         "--param", o.param,
         "parameters to differentiate, comma-separated names or shell-style globs (see 'visgrad params "
         "SCENE'); every estimator run renders them all at once, and each gets its own fd reference")
      ->required();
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
