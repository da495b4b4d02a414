#include "experiment/compare_run.h"

#include <cstdio>

namespace vg {

namespace {

using nlohmann::json;

json or_null(double v) { return v >= 0 ? json(v) : json(nullptr); }

// fd at step h, or the Richardson combination of h and h/2, both cached (reference_cache.h).
CompareReference fd_or_richardson(const Scene& scene, const Parameter& param, const CompareSettings& s,
                                  uint64_t seed) {
  ReferenceSettings rs;
  rs.spp = s.reference_spp;
  rs.eps = s.options.fd_eps;
  rs.seed = seed;
  rs.cache_dir = s.cache_dir;
  Reference coarse = fd_reference(scene, param, rs, s.tiles);
  CompareReference out;
  auto say = [&](const Reference& r, double eps) {
    if (!s.quiet)
      std::fprintf(stderr, "reference %s: fd, %d spp, eps %g, seed %llu, %s\n", param.name.c_str(), rs.spp,
                   eps, (unsigned long long)seed, r.from_cache ? ("cached " + r.path).c_str() : "rendered");
  };
  say(coarse, rs.eps);
  if (!s.richardson) {
    out.gradient = std::move(coarse.gradient);
    out.time_s = coarse.time_s;
    out.path = coarse.path;
    return out;
  }
  rs.eps = s.options.fd_eps / 2;
  Reference fine = fd_reference(scene, param, rs, s.tiles);
  say(fine, rs.eps);
  out.gradient = fine.gradient;
  const auto& c = coarse.gradient.values();
  auto& g = out.gradient.values();
  for (size_t i = 0; i < g.size(); ++i) g[i] = (4 * g[i] - c[i]) / 3;  // (4·g(h/2) − g(h))/3
  out.time_s = coarse.time_s + fine.time_s;
  out.path = fine.path;
  return out;
}

json reference_json(const CompareSettings& s, const Parameter& p, const CompareReference& r) {
  const bool file = !s.reference_file.empty();
  return json{{"estimator", file ? "file" : (s.richardson ? "fd-richardson" : "fd")},
              {"param", p.name},
              {"spp", file ? 0 : s.reference_spp},
              {"eps", s.options.fd_eps},
              {"richardson", s.richardson},
              {"time_s", r.time_s},
              {"file", r.path},
              {"reference_error", or_null(r.reference_error)}};
}

json row_json(const CompareRow& r) {
  if (!r.refused.empty())
    return json{
        {"estimator", r.estimator}, {"param", r.param},   {"spp", r.spp},        {"runs", 0},
        {"time_s", nullptr},        {"mae_rel", nullptr}, {"rmse", nullptr},     {"bias_rel", nullptr},
        {"std_rel", nullptr},       {"max_rel", nullptr}, {"proj", nullptr},     {"mae", nullptr},
        {"ref_peak", nullptr},      {"nonfinite", 0},     {"refused", r.refused}};
  return json{{"estimator", r.estimator},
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
              {"nonfinite", r.nonfinite}};
}

}  // namespace

CompareResult compare_estimators(const Scene& scene, const CompareSettings& s,
                                 const std::string& scene_label) {
  const std::vector<Parameter>& params = s.params;
  const size_t K = params.size();
  if (K == 0) throw std::runtime_error("compare: no parameter to differentiate");
  if (s.estimators.empty()) throw std::runtime_error("compare: no estimator");
  std::vector<const Estimator*> ests;
  std::vector<std::string> refusals;
  for (const auto& name : s.estimators) {
    const Estimator& e = find_estimator(name);
    if (!e.differentiates()) throw std::runtime_error("--estimators: '" + name + "' produces no gradient");
    try {
      e.check_supported(scene, params);
      // Even when quiet, as on the command line (an experiment's cells are quiet).
      print_warnings(e, scene, s.options);
      refusals.emplace_back();
    } catch (const Unsupported& why) {
      if (!s.record_refusals) throw;
      refusals.push_back(why.what());
    }
    ests.push_back(&e);
  }

  CompareResult result;
  result.references.resize(K);
  if (!s.reference_file.empty()) {
    if (K != 1)
      throw std::runtime_error(
          "--reference: a reference file holds one parameter's gradient, and --param names " +
          std::to_string(K));
    if (s.richardson) throw std::runtime_error("--reference-richardson: needs an fd reference, not a file");
    CompareReference& r = result.references[0];
    r.gradient = read_exr(s.reference_file);
    r.path = s.reference_file;
    if (r.gradient.width() != scene.camera.width || r.gradient.height() != scene.camera.height)
      throw std::runtime_error(s.reference_file + ": reference is " + std::to_string(r.gradient.width()) +
                               "x" + std::to_string(r.gradient.height()) + " but the render is " +
                               std::to_string(scene.camera.width) + "x" +
                               std::to_string(scene.camera.height));
  } else {
    for (size_t k = 0; k < K; ++k) {
      result.references[k] = fd_or_richardson(scene, params[k], s, s.seed + kReferenceSeedOffset);
      if (s.reference_error) {
        const CompareReference twin =
            fd_or_richardson(scene, params[k], s, s.seed + kIndependentReferenceSeedOffset);
        try {
          result.references[k].reference_error = mae_rel(twin.gradient, result.references[k].gradient);
        } catch (const std::invalid_argument&) {
          // A reference that is zero everywhere has no relative error; left unmeasured (null).
        }
      }
    }
  }

  // Each run renders every parameter at once; its results are one row per (estimator, parameter).
  for (size_t i = 0; i < ests.size(); ++i) {
    std::vector<CompareRow> rows(K);
    for (size_t k = 0; k < K; ++k)
      rows[k].estimator = ests[i]->name(), rows[k].param = params[k].name, rows[k].spp = s.spp,
      rows[k].refused = refusals[i];
    if (!refusals[i].empty()) {
      result.rows.insert(result.rows.end(), rows.begin(), rows.end());
      continue;
    }
    std::vector<std::vector<Image>> grads(K);
    for (int run = 0; run < s.runs; ++run) {
      EstimateRequest req;
      req.scene = &scene;
      req.params = params;
      req.spp = s.spp;
      req.seed = s.seed + run;
      req.tiles = s.tiles;
      req.options = s.options;
      Estimate e = run_estimator(*ests[i], req);
      if (run == 0 && result.first_primal.width() == 0) result.first_primal = e.primal;
      for (size_t k = 0; k < K; ++k) {
        rows[k].time_s += e.time_s / s.runs;
        rows[k].nonfinite += e.nonfinite[k];
        if (run == 0) rows[k].first_gradient = e.gradients[k];
        grads[k].push_back(std::move(e.gradients[k]));
      }
    }
    for (size_t k = 0; k < K; ++k) rows[k].stats = run_statistics(grads[k], result.references[k].gradient);
    result.rows.insert(result.rows.end(), std::make_move_iterator(rows.begin()),
                       std::make_move_iterator(rows.end()));
  }

  json& j = result.json;
  j["scene"] = scene_label;
  j["param"] = K == 1 ? json(params[0].name) : json(nullptr);
  j["params"] = json::array();
  for (const auto& p : params) j["params"].push_back(p.name);
  j["size"] = {scene.camera.width, scene.camera.height};
  j["triangles"] = scene.triangle_count();
  j["edges"] = scene.edge_count();
  j["reference"] = reference_json(s, params[0], result.references[0]);
  j["references"] = json::array();
  for (size_t k = 0; k < K; ++k)
    j["references"].push_back(reference_json(s, params[k], result.references[k]));
  j["results"] = json::array();
  for (const auto& r : result.rows) j["results"].push_back(row_json(r));
  return result;
}

}  // namespace vg
