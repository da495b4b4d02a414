// visgrad experiment SPEC: runs a sweep's cells (independent compare processes) with GNU parallel and merges
// them into tables; --emit-jobs writes the cells' command lines for other machines, --collect merges.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli/cli_common.h"
#include "core/atomic_file.h"
#include "experiment/experiment_spec.h"
#include "experiment/experiment_tables.h"
#include "scene/scene_loader.h"

namespace vg::cli {

namespace {

namespace fs = std::filesystem;

struct ExperimentOptions {
  std::string spec;
  bool quick = false, paper = false, collect = false, quiet = false, resume = false;
  int jobs = 0, threads = 0;
  std::string emit_jobs, out, cache_dir = "results/cache";
};

// Everything a cell could trip over is checked before any cell runs: each scene loads, each parameter
// exists, each estimator is registered and its options parse as compare options.
void check_cells(const ExperimentSpec& spec) {
  for (const auto& v : spec.estimators) {
    find_estimator(v.estimator);
    CLI::App parser;
    CommonOptions ignored;
    add_common_options(parser, ignored, "");
    std::vector<std::string> args(v.options.rbegin(), v.options.rend());
    args.push_back("scene.json");
    try {
      parser.parse(args);
      estimator_options(ignored);  // the values' ranges
    } catch (const CLI::ParseError& e) {
      throw std::runtime_error(spec.file + ": estimators: '" + v.label + "': " + e.what());
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(spec.file + ": estimators: '" + v.label + "': " + e.what());
    }
  }
  for (const auto& s : spec.scenes) {
    const Scene scene = load_scene(s.path);
    std::vector<Parameter> params;
    for (const auto& p : s.params) params.push_back(find_parameter(scene, p));
    for (const auto& v : spec.estimators) try {
        find_estimator(v.estimator).check_supported(scene, params);
      } catch (const Unsupported&) {
        if (!spec.record_refusals) throw;
      }
  }
}

// Whether a cell's compare.json was made with the spec's current settings (size, spp, runs, the reference's
// spp, step and kind, the estimators): --resume keeps only those; a changed spec re-runs its cells.
bool cell_is_current(const ExperimentSpec& spec, const Cell& cell, const fs::path& file) {
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text_file(file.string()));
    const nlohmann::json& ref = j.at("reference");
    if (j.at("size") != nlohmann::json{spec.width, spec.height} || ref.at("spp") != spec.reference_spp ||
        ref.at("eps").get<double>() != spec.fd_eps ||
        ref.value("richardson", false) != spec.reference_richardson)
      return false;
    for (const auto* v : cell.variants) {
      bool found = false;
      for (const auto& r : j.at("results"))
        if (r.at("estimator") == v->estimator && r.at("spp") == cell.spp &&
            (r.value("refused", "") != "" || r.at("runs") == spec.runs))
          found = true;
      if (!found) return false;
    }
    return true;
  } catch (const std::exception&) {
    return false;  // unreadable or of another format: run it again
  }
}

std::string run_output(const std::string& command) {
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buf[256];
    while (fgets(buf, sizeof buf, pipe)) out += buf;
    pclose(pipe);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

nlohmann::json machine_and_commit() {
  nlohmann::json j;
  const std::string git = "git -C " + shell_quote(VISGRAD_SOURCE_DIR) + " ";
  const std::string commit = run_output(git + "rev-parse HEAD 2>/dev/null");
  j["commit"] = commit.empty() ? "unknown" : commit;
  j["commit_dirty"] = !run_output(git + "status --porcelain --untracked-files=no 2>/dev/null").empty();
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  std::string cpu;
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  j["machine"] = {{"hostname", host}, {"cpus", std::thread::hardware_concurrency()}, {"cpu_model", cpu}};
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  j["date"] = date;
  return j;
}

void run_experiment(const ExperimentOptions& o) {
  const std::string variant = o.quick ? "quick" : o.paper ? "paper" : "";
  ExperimentSpec spec = load_experiment_spec(o.spec, variant);
  expand_param_globs(spec);
  const std::vector<Cell> cells = expand_cells(spec);
  const std::string out =
      !o.out.empty() ? o.out : "results/" + spec.name + (variant.empty() ? "" : "-" + variant);
  nlohmann::json run = machine_and_commit();
  run["quick"] = o.quick;
  run["variant"] = variant;
  if (o.collect) {
    collect_experiment(spec, cells, out, run);
    if (!o.quiet)
      std::fprintf(stderr, "%s: %zu cells collected into %s/table.md\n", spec.name.c_str(), cells.size(),
                   out.c_str());
    return;
  }
  check_cells(spec);
  const int jobs = o.jobs > 0 ? o.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
  // Cells in parallel each get one thread, unless told otherwise; one cell at a time gets all cores.
  const int threads = o.threads > 0 ? o.threads : (jobs > 1 || !o.emit_jobs.empty() ? 1 : 0);
  const std::string exe = fs::canonical("/proc/self/exe").string();
  // --resume: a cell whose compare.json exists (compare writes it last) is done and is not run again.
  std::ostringstream lines;
  size_t done = 0;
  for (const auto& c : cells) {
    if (const fs::path done_file = fs::path(out) / "cells" / c.id / "compare.json";
        o.resume && fs::is_regular_file(done_file) && cell_is_current(spec, c, done_file)) {
      ++done;
      continue;
    }
    lines << cell_command(spec, c, exe, out, o.cache_dir, threads) << "\n";
  }
  if (!o.emit_jobs.empty()) {
    write_text_file(o.emit_jobs, lines.str());
    std::printf(
        "%zu cells written to %s. Run them, e.g. 'parallel --jobs J < %s' (add --sshlogin for other "
        "machines, or one line per Slurm array task), then: visgrad experiment %s%s --collect --out %s\n",
        cells.size(), o.emit_jobs.c_str(), o.emit_jobs.c_str(), o.spec.c_str(),
        variant.empty() ? "" : (" --" + variant).c_str(), out.c_str());
    return;
  }
  if (std::system("command -v parallel >/dev/null 2>&1") != 0)
    throw std::runtime_error("GNU parallel is not installed (Debian package 'parallel'); or use --emit-jobs");
  make_output_dir(out);
  const std::string jobs_file = (fs::path(out) / "jobs.txt").string();
  const std::string log_file = (fs::path(out) / "joblog.txt").string();
  write_text_file(jobs_file, lines.str());
  if (!o.quiet)
    std::fprintf(stderr, "%s: %zu cells (%zu done before, --resume), %d at a time, into %s\n",
                 spec.name.c_str(), cells.size() - done, done, jobs, out.c_str());
  const auto start = std::chrono::steady_clock::now();
  // The cells' own tables (stdout) go to a log beside the joblog; progress is parallel's bar.
  const std::string command = "parallel --jobs " + std::to_string(jobs) + " --halt soon,fail=1 --joblog " +
                              shell_quote(log_file) + (o.quiet || !isatty(2) ? "" : " --bar") + " < " +
                              shell_quote(jobs_file) + " > " +
                              shell_quote((fs::path(out) / "cells.log").string());
  const int status = std::system(command.c_str());
  run["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run["jobs"] = jobs;
  run["threads_per_cell"] = threads;
  if (status != 0)
    throw std::runtime_error("a cell failed; its command and exit status are in " + log_file +
                             " (re-run that line to see its message)");
  collect_experiment(spec, cells, out, run);
  if (!o.quiet)
    std::fprintf(stderr, "%s: done in %.1f s: %s/table.md\n", spec.name.c_str(),
                 run["wall_time_s"].get<double>(), out.c_str());
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  static ExperimentOptions o;
  auto* cmd = app.add_subcommand("experiment",
                                 "run an experiment spec (experiments/NAME.json): every cell (scene × param "
                                 "× spp × estimator group) is one\n"
                                 "'visgrad compare' process, run with GNU parallel; writes "
                                 "results/NAME/table.{csv,md}, meta.json and each\n"
                                 "cell's images under cells/");
  cmd->add_option("spec", o.spec, "experiment spec (JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--quick", o.quick,
                "the spec's reduced version (its \"quick\" settings), into results/NAME-quick");
  cmd->add_flag("--paper", o.paper,
                "the spec's paper-scale version (its \"paper\" settings: the paper's image size and sample "
                "counts), into results/NAME-paper")
      ->excludes("--quick");
  cmd->add_option("--jobs", o.jobs, "cells at a time (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->add_option("--threads", o.threads, "threads per cell (default: 1 with several jobs, else all)")
      ->check(CLI::Range(1, 1024));
  auto* emit =
      cmd->add_option("--emit-jobs", o.emit_jobs,
                      "write the cells' command lines to FILE (for parallel --sshlogin or Slurm) and stop");
  cmd->add_flag("--collect", o.collect,
                "merge the cells' results already in the output folder into the tables")
      ->excludes(emit);
  cmd->add_flag("--resume", o.resume,
                "run only the cells that have no compare.json in the output folder yet (after a run was "
                "stopped); the others keep their results");
  cmd->add_option("--out", o.out, "output folder (default results/NAME)");
  cmd->add_option("--cache", o.cache_dir, "folder of cached fd references")->capture_default_str();
  cmd->add_flag("--quiet", o.quiet, "no progress on stderr");
  cmd->callback([] { run_experiment(o); });
}

}  // namespace vg::cli
