#include "experiment/experiment_spec.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "scene/json_reader.h"
#include "scene/parameters.h"
#include "scene/scene_loader.h"

namespace vg {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> string_list(JsonObject& o, const std::string& key) {
  const json& v = o.require(key);
  if (!v.is_array() || v.empty()) o.fail(key, "expected a non-empty list of strings");
  std::vector<std::string> out;
  for (const json& s : v) {
    if (!s.is_string()) o.fail(key, "expected a non-empty list of strings");
    out.push_back(s.get<std::string>());
  }
  return out;
}

std::vector<EstimatorVariant> read_estimators(JsonObject& o) {
  const json& v = o.require("estimators");
  if (!v.is_array() || v.empty()) o.fail("estimators", "expected a non-empty list");
  std::vector<EstimatorVariant> out;
  for (size_t i = 0; i < v.size(); ++i) {
    EstimatorVariant e;
    if (v[i].is_string()) {
      e.label = e.estimator = v[i].get<std::string>();
    } else if (v[i].is_object()) {
      JsonObject eo(v[i], o.file(), o.path("estimators[" + std::to_string(i) + "]"));
      eo.allow_only({"label", "estimator", "options"});
      e.estimator = eo.string("estimator");
      e.label = eo.string("label", e.estimator);
      if (eo.has("options")) e.options = string_list(eo, "options");
      for (const auto& opt : e.options)
        if (opt.empty()) eo.fail("options", "empty option");
    } else {
      o.fail("estimators[" + std::to_string(i) + "]", "expected a name or {label, estimator, options}");
    }
    for (const auto& other : out) {
      if (other.label == e.label) o.fail("estimators", "label '" + e.label + "' appears twice");
      if (other.estimator == e.estimator && other.options == e.options)
        o.fail("estimators",
               "'" + e.label + "' and '" + other.label + "' are the same estimator and options");
    }
    out.push_back(e);
  }
  return out;
}

std::vector<SceneEntry> read_scenes(JsonObject& o, const fs::path& base,
                                    const std::vector<std::string>& default_params) {
  const json& v = o.require("scenes");
  if (!v.is_array() || v.empty()) o.fail("scenes", "expected a non-empty list");
  std::vector<SceneEntry> out;
  for (size_t i = 0; i < v.size(); ++i) {
    SceneEntry s;
    std::string rel;
    if (v[i].is_string()) {
      rel = v[i].get<std::string>();
      s.params = default_params;
    } else if (v[i].is_object()) {
      JsonObject so(v[i], o.file(), o.path("scenes[" + std::to_string(i) + "]"));
      so.allow_only({"scene", "params", "note", "together"});
      rel = so.string("scene");
      s.note = so.string("note", "");
      s.together = so.boolean("together", false);
      s.params = so.has("params") ? string_list(so, "params") : default_params;
    } else {
      o.fail("scenes[" + std::to_string(i) + "]", "expected a path or {scene, params, note, together}");
    }
    s.path = (base / rel).lexically_normal().string();
    if (!fs::is_regular_file(s.path)) o.fail("scenes[" + std::to_string(i) + "]", "no such scene: " + s.path);
    s.name = fs::path(rel).stem().string();
    if (s.params.empty()) o.fail("params", "no parameters for scene " + rel);
    out.push_back(s);
  }
  return out;
}

std::vector<int> int_list(JsonObject& o, const std::string& key, int lo, int hi) {
  const json& v = o.require(key);
  if (!v.is_array() || v.empty()) o.fail(key, "expected a non-empty list of integers");
  std::vector<int> out;
  for (const json& n : v) {
    if (!n.is_number_integer() || n.get<long long>() < lo || n.get<long long>() > hi)
      o.fail(key, "expected integers between " + std::to_string(lo) + " and " + std::to_string(hi));
    out.push_back(n.get<int>());
  }
  return out;
}

void read_size(JsonObject& o, ExperimentSpec& spec) {
  if (!o.has("size")) return;
  const json& v = o.require("size");
  if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
      v[0].get<int>() < 1 || v[1].get<int>() < 1 || v[0].get<int>() > 8192 || v[1].get<int>() > 8192)
    o.fail("size", "expected [width, height], each 1–8192");
  spec.width = v[0].get<int>(), spec.height = v[1].get<int>();
}

std::string sanitize(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  return out;
}

}  // namespace

ExperimentSpec load_experiment_spec(const std::string& path, const std::string& variant) {
  ExperimentSpec spec;
  spec.file = path;
  json effective = with_variant_settings(read_json_object(path), path, variant,
                                         {"size", "spp", "runs", "reference_spp", "reference_richardson",
                                          "fd_eps", "scenes", "params", "estimators"},
                                         {"quick", "paper"});
  JsonObject o(effective, path, "");
  o.allow_only({"name", "description", "scenes", "params", "estimators", "spp", "runs", "size",
                "reference_spp", "reference_richardson", "fd_eps", "seed", "record_refusals"});
  spec.name = o.string("name");
  if (spec.name.empty() || sanitize(spec.name) != spec.name)
    o.fail("name", "expected letters, digits, '.', '-' or '_'");
  spec.description = o.string("description", "");
  const std::vector<std::string> params =
      o.has("params") ? string_list(o, "params") : std::vector<std::string>{};
  spec.scenes = read_scenes(o, fs::path(path).parent_path(), params);
  spec.estimators = read_estimators(o);
  spec.spp = int_list(o, "spp", 1, 1 << 20);
  spec.runs = o.integer("runs", 1, 1, 10000);
  read_size(o, spec);
  spec.reference_spp = o.integer("reference_spp", 4096, 1, 1 << 24);
  spec.fd_eps = o.number("fd_eps", 0.03);
  if (!(spec.fd_eps > 0)) o.fail("fd_eps", "expected a positive number");
  spec.seed = uint64_t(o.integer("seed", 0, 0, 1 << 30));
  spec.record_refusals = o.boolean("record_refusals", false);
  spec.reference_richardson = o.boolean("reference_richardson", false);
  o.finish();
  effective["quick_mode"] = variant == "quick";
  effective["variant"] = variant;
  spec.settings = effective;
  return spec;
}

std::vector<Cell> expand_cells(const ExperimentSpec& spec) {
  // Variants with the same options share a compare call.
  std::vector<std::vector<const EstimatorVariant*>> groups;
  for (const auto& v : spec.estimators) {
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g[0]->options == v.options; });
    if (it == groups.end())
      groups.push_back({&v});
    else
      it->push_back(&v);
  }
  std::vector<Cell> cells;
  for (const auto& scene : spec.scenes) {
    std::vector<std::vector<std::string>> param_sets;
    if (scene.together)
      param_sets.push_back(scene.params);
    else
      for (const auto& param : scene.params) param_sets.push_back({param});
    for (const auto& params : param_sets)
      for (int spp : spec.spp)
        for (const auto& group : groups) {
          Cell c;
          c.scene = &scene, c.params = params, c.spp = spp, c.variants = group;
          // Several entries may render the same scene with as many parameters: the first one tells them
          // apart.
          const std::string what =
              params.size() == 1 ? params[0] : params[0] + "_" + std::to_string(params.size()) + "params";
          c.id = sanitize(scene.name + "__" + what + "__spp" + std::to_string(spp));
          if (!group[0]->options.empty()) {
            std::string opts;
            for (const auto& opt : group[0]->options) {
              if (!opts.empty()) opts += '_';
              opts += opt.substr(std::min(opt.size(), opt.find_first_not_of('-')));
            }
            c.id += "__" + sanitize(opts);
          }
          cells.push_back(c);
        }
  }
  return cells;
}

void expand_param_globs(ExperimentSpec& spec) {
  for (auto& entry : spec.scenes) {
    const bool globs = std::any_of(entry.params.begin(), entry.params.end(), [](const std::string& p) {
      return p.find_first_of("*?[") != std::string::npos;
    });
    if (!globs) continue;
    std::string list;
    for (const auto& p : entry.params) list += (list.empty() ? "" : ",") + p;
    std::vector<std::string> names;
    try {
      for (const Parameter& p : find_parameters(load_scene(entry.path), list)) names.push_back(p.name);
    } catch (const std::exception& e) {
      throw std::runtime_error(spec.file + ": scenes: " + entry.name + ": " + e.what());
    }
    entry.params = names;
  }
}

std::string join_params(const std::vector<std::string>& params) {
  std::string out;
  for (const auto& p : params) out += (out.empty() ? "" : ",") + p;
  return out;
}

std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                              "_-+=./:,@%") == std::string::npos)
    return word;
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string cell_command(const ExperimentSpec& spec, const Cell& cell, const std::string& visgrad_exe,
                         const std::string& out_dir, const std::string& cache_dir, int threads) {
  std::string estimators;
  for (const auto* v : cell.variants) {
    if (!estimators.empty()) estimators += ',';
    estimators += v->estimator;
  }
  std::vector<std::string> words = {visgrad_exe,
                                    "compare",
                                    cell.scene->path,
                                    "--param",
                                    join_params(cell.params),
                                    "--estimators",
                                    estimators,
                                    "--spp",
                                    std::to_string(cell.spp),
                                    "--runs",
                                    std::to_string(spec.runs),
                                    "--size",
                                    std::to_string(spec.width) + "x" + std::to_string(spec.height),
                                    "--reference-spp",
                                    std::to_string(spec.reference_spp),
                                    "--fd-eps",
                                    nlohmann::json(spec.fd_eps).dump(),
                                    "--seed",
                                    std::to_string(spec.seed),
                                    "--cache",
                                    cache_dir,
                                    "--out",
                                    (fs::path(out_dir) / "cells" / cell.id).string(),
                                    "--quiet"};
  if (threads > 0) words.insert(words.end(), {"--threads", std::to_string(threads)});
  if (spec.record_refusals) words.push_back("--record-refusals");
  if (spec.reference_richardson) words.push_back("--reference-richardson");
  for (const auto& opt : cell.variants[0]->options) words.push_back(opt);
  std::string line;
  for (const auto& w : words) {
    if (!line.empty()) line += ' ';
    line += shell_quote(w);
  }
  return line;
}

}  // namespace vg
