// visgrad compare SCENE --param P --estimators a,b,...: error of each estimator against an fd reference.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_common.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "experiment/compare_run.h"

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
  bool richardson = false, no_reference_error = false;
  bool json = false;
  bool record_refusals = false;
};

// "-" for a metric that was not measured (a zero reference's relative metrics, an unknown noise floor).
std::string maybe(double v, const char* format) {
  if (!(v >= 0)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void run_compare(const CompareOptions& o) {
  Scene scene = prepare_scene(o.common);
  CompareSettings s;
  s.params = find_parameters(scene, o.param);
  s.estimators = o.estimators;
  s.spp = effective_spp(o.common, scene);
  s.seed = o.common.seed;
  s.runs = o.runs;
  s.options = estimator_options(o.common);
  s.tiles = tile_options(o.common);
  s.reference_file = o.reference_file;
  s.reference_spp = o.reference_spp;
  s.cache_dir = o.cache_dir;
  s.richardson = o.richardson;
  s.reference_error = !o.no_reference_error && o.reference_file.empty();
  s.record_refusals = o.record_refusals;
  s.quiet = o.common.quiet;
  const CompareResult result = compare_estimators(scene, s, o.common.scene_path);
  const std::vector<Parameter>& params = s.params;
  const size_t K = params.size();
  const auto& refs = result.references;
  const auto& results = result.rows;
  const nlohmann::json& j = result.json;
  const int ref_spp = o.reference_file.empty() ? o.reference_spp : 0;
  const std::string ref_label = o.reference_file.empty()
                                    ? std::string(o.richardson ? "Richardson fd (4·g(h/2) − g(h))/3" : "fd") +
                                          " at " + std::to_string(ref_spp) + " spp"
                                    : refs[0].path;

  if (o.common.out != "") {
    make_output_dir(o.common.out);
    namespace fs = std::filesystem;
    const fs::path dir(o.common.out);
    std::ostringstream csv, md;
    csv << "estimator,param,spp,runs,time_s,mae_rel,rmse,bias_rel,std_rel,max_rel,proj,mae,ref_peak,"
           "nonfinite,refused,reference_error\n";
    md << "# " << (K == 1 ? params[0].name : std::to_string(K) + " parameters") << " on "
       << o.common.scene_path << "\n\n"
       << "Reference: " << ref_label << ", eps " << o.common.fd_eps << ", " << scene.camera.width << "x"
       << scene.camera.height << "; its error against an independent reference of the same settings "
       << "(reference_error): " << maybe(refs[0].reference_error, "%.4f")
       << (K > 1 ? "; time (s) is one run for all the parameters" : "") << ".\n\n"
       << "| estimator | param | spp | runs | time (s) | MAE_rel | RMSE | bias_rel | std_rel | max_rel | "
          "proj | "
          "non-finite |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    // The reference error of the row's parameter ("" when not measured).
    auto reference_error_of = [&](const std::string& param) {
      for (size_t k = 0; k < K; ++k)
        if (params[k].name == param && refs[k].reference_error >= 0)
          return std::to_string(refs[k].reference_error);
      return std::string();
    };
    for (const auto& r : results) {
      if (!r.refused.empty()) {
        csv << r.estimator << ',' << r.param << ',' << r.spp << ",0,,,,,,,,,,0," << csv_quoted(r.refused)
            << ',' << reference_error_of(r.param) << "\n";
        md << "| " << r.estimator << " | " << r.param << " | " << r.spp
           << " | 0 | - | refused | - | - | - | - | - | - |\n";
        continue;
      }
      std::string std_rel = r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel) : "";
      csv << r.estimator << ',' << r.param << ',' << r.spp << ',' << r.stats.runs << ',' << r.time_s << ','
          << r.stats.mae_rel << ',' << r.stats.rmse << ',' << r.stats.bias_rel << ',' << std_rel << ','
          << r.stats.max_rel << ',' << r.stats.projection << ',' << r.stats.mae << ',' << r.stats.ref_peak
          << ',' << r.nonfinite << ",," << reference_error_of(r.param) << "\n";
      char line[512];
      std::snprintf(
          line, sizeof line, "| %s | %s | %d | %d | %.3f | %.4f | %.4g | %.4f | %s | %.3g | %.3f | %llu |\n",
          r.estimator.c_str(), r.param.c_str(), r.spp, r.stats.runs, r.time_s, r.stats.mae_rel, r.stats.rmse,
          r.stats.bias_rel, r.stats.std_rel >= 0 ? std::to_string(r.stats.std_rel).substr(0, 6).c_str() : "-",
          r.stats.max_rel, r.stats.projection, (unsigned long long)r.nonfinite);
      md << line;
    }
    for (const auto& r : results)
      if (!r.refused.empty() && r.param == params[0].name)
        md << "\n" << r.estimator << " refused: " << r.refused << "\n";
    // Images: per parameter (suffixed _<param> when there are several) the reference, each estimator's first
    // run beside it, and one row of all of them.
    for (size_t k = 0; k < K; ++k) {
      const std::string suffix = K == 1 ? "" : "_" + params[k].name;
      std::vector<const CompareRow*> ran;
      for (const auto& r : results)
        if (r.refused.empty() && r.param == params[k].name) ran.push_back(&r);
      if (k == 0) {
        md << "\n`gradients" << (K == 1 ? "" : "_<param>") << ".png`, left to right: reference";
        for (const auto* r : ran) md << " | " << r->estimator;
        md << " (blue negative, white zero, red positive, one symmetric scale).\n";
        if (!ran.empty()) {
          write_exr(result.first_primal, (dir / "primal.exr").string());
          write_png_radiance(result.first_primal, (dir / "primal.png").string());
        }
      }
      write_exr(refs[k].gradient, (dir / ("reference" + suffix + ".exr")).string());
      const double scale = gradient_display_scale(refs[k].gradient);
      std::vector<const Image*> row = {&refs[k].gradient};
      for (const auto* r : ran) {
        write_exr(r->first_gradient, (dir / ("grad_" + r->estimator + suffix + ".exr")).string());
        write_png_gradient_row({&refs[k].gradient, &r->first_gradient},
                               (dir / ("grad_" + r->estimator + suffix + ".png")).string(), scale);
        row.push_back(&r->first_gradient);
      }
      write_png_gradient_row(row, (dir / ("gradients" + suffix + ".png")).string(), scale);
    }
    write_text_file((dir / "compare.csv").string(), csv.str());
    write_text_file((dir / "compare.md").string(), md.str());
    // Last: an experiment counts a cell with compare.json as done (--resume).
    write_text_file((dir / "compare.json").string(), j.dump(2) + "\n");
  }

  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s  (reference: %s; reference_error %s)\n", o.common.scene_path.c_str(), ref_label.c_str(),
                maybe(refs[0].reference_error, "%.4f").c_str());
    std::printf("%-10s %-24s %6s %5s %10s %9s %10s %9s %9s %9s %7s %9s\n", "estimator", "param", "spp",
                "runs", "time_s", "MAE_rel", "RMSE", "bias_rel", "std_rel", "max_rel", "proj", "nonfinite");
    for (const auto& r : results)
      if (!r.refused.empty())
        std::printf("%-10s %-24s %6d refused: %s\n", r.estimator.c_str(), r.param.c_str(), r.spp,
                    r.refused.c_str());
      else
        std::printf("%-10s %-24s %6d %5d %10.3f %9.4f %10.4g %9.4f %9s %9.3g %7.3f %9llu\n",
                    r.estimator.c_str(), r.param.c_str(), r.spp, r.stats.runs, r.time_s, r.stats.mae_rel,
                    r.stats.rmse, r.stats.bias_rel,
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
  cmd->add_flag("--reference-richardson", o.richardson,
                "the fd reference is Richardson-extrapolated, (4·g(h/2) − g(h))/3 with h = --fd-eps: the "
                "O(h²) bias of central differences cancels, the noise grows by about 4/3")
      ->excludes(ref_file);
  cmd->add_flag("--no-reference-error", o.no_reference_error,
                "do not render the independent reference (another seed) whose MAE_rel against the "
                "reference is reported as reference_error (the noise floor); halves the reference cost");
  cmd->add_option("--cache", o.cache_dir, "folder of cached references ('' for none)")->capture_default_str();
  cmd->add_flag("--json", o.json, "print one JSON object on stdout");
  cmd->add_flag("--record-refusals", o.record_refusals,
                "an estimator that refuses the scene (e.g. a point light) is recorded as refused, with its "
                "message, instead of failing the command");
  cmd->callback([] { run_compare(o); });
}

}  // namespace vg::cli
