#include "estimators/option_table.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/number_text.h"

namespace vg {

namespace {

using Kind = OptionSpec::Kind;

std::vector<OptionSpec> make_table() {
  std::vector<OptionSpec> t;
  auto number = [&](const char* name, Kind kind, const char* estimators, const char* help, double lo,
                    double hi, const char* def, std::function<void(EstimatorOptions&, double)> set) {
    t.push_back({name, kind, estimators, help, lo, hi, def, std::move(set)});
  };
  auto flag = [&](const char* name, const char* estimators, const char* help,
                  std::function<void(EstimatorOptions&)> on) {
    t.push_back(
        {name, Kind::kFlag, estimators, help, 0, 1, "off", [on](EstimatorOptions& o, double) { on(o); }});
  };
  const char* reparam = "reparam, hybrid";
  number("aux-rays", Kind::kInt, reparam, "auxiliary rays per integral", 1, 8, "4",
         [](EstimatorOptions& o, double v) { o.reparam.aux_rays = int(v); });
  number("kappa", Kind::kReal, reparam, "vMF concentration of the convolution kernel", 1, 1e7, "1000",
         [](EstimatorOptions& o, double v) { o.reparam.kappa = v; });
  number("roughness-threshold", Kind::kReal, reparam,
         "microfacet α above which BSDF integrals are convolved (diffuse always is)", 0, 1, "0.15",
         [](EstimatorOptions& o, double v) { o.reparam.roughness_threshold = v; });
  flag("no-cv", reparam, "no path-pair control variates",
       [](EstimatorOptions& o) { o.reparam.control_variates = false; });
  flag("no-convolution", reparam, "no spherical convolution of large-support lobes",
       [](EstimatorOptions& o) { o.reparam.convolution = false; });
  flag("no-light-border", reparam,
       "no term for the border of uniform area lights, which rotated light samples cross",
       [](EstimatorOptions& o) { o.reparam.light_border = false; });
  flag("emitter-convolution", reparam,
       "each light sample convolved with a Gaussian over the emitter's uv square (σ = 1/√κ radians at its "
       "centre, normalised exactly over the square), so that its rotation follows the occluder outline near "
       "it; rectangle emitters only, other scenes are left as they are. Removes a wide light's shadow bias "
       "but adds variance",
       [](EstimatorOptions& o) { o.reparam.emitter_convolution = true; });
  number("emitter-search-rays", Kind::kInt, reparam,
         "with --emitter-convolution: a ring of shadow rays at 2σ that only look for occluders", 0, 16, "6",
         [](EstimatorOptions& o, double v) { o.reparam.emitter_search_rays = int(v); });
  number(
      "light-search-rays", Kind::kInt, reparam,
      "light samples: shadow rays to random points of the lights that only look for occluders, where at most "
      "one sample was occluded (each sample's rotation follows what the others found, and they miss an "
      "occluder that covers part of a small light)",
      0, 16, "4", [](EstimatorOptions& o, double v) { o.reparam.light_search_rays = int(v); });
  flag("grazing-light-occluder", reparam,
       "light samples: each rotated to follow the occluder hit most nearly tangent to its shadow ray instead "
       "of the mean of the hits, which also moves with occluder points below the silhouette that no shadow "
       "outline depends on (--emitter-convolution always follows the most grazing hit)",
       [](EstimatorOptions& o) { o.reparam.grazing_light_occluder = true; });
  number("edge-spp", Kind::kInt, "edge, hybrid",
         "primary edge samples per pixel (the interior term uses --spp)", 1, 1 << 20, "--spp",
         [](EstimatorOptions& o, double v) { o.edge.primary_spp = int(v); });
  flag("no-primary-edges", "edge, hybrid", "no primary boundary term",
       [](EstimatorOptions& o) { o.edge.primary = false; });
  number("edge-secondary-spp", Kind::kInt, "edge", "secondary-edge paths per pixel", 1, 1 << 20, "--spp",
         [](EstimatorOptions& o, double v) { o.edge.secondary_spp = int(v); });
  flag("no-secondary-edges", "edge", "no secondary boundary term",
       [](EstimatorOptions& o) { o.edge.secondary = false; });
  flag("edge-linear-scan", "edge",
       "secondary edges by an exact scan over every edge (cost grows with the edge count) instead of the "
       "hierarchy",
       [](EstimatorOptions& o) { o.edge.hierarchy = false; });
  return t;
}

}  // namespace

std::string OptionSpec::key() const {
  std::string k = name;
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}

const std::vector<OptionSpec>& estimator_options_table() {
  static const std::vector<OptionSpec> table = make_table();
  return table;
}

const OptionSpec* find_estimator_option(const std::string& name) {
  for (const OptionSpec& s : estimator_options_table())
    if (s.name == name || s.key() == name) return &s;
  return nullptr;
}

void set_estimator_option(EstimatorOptions& o, const OptionSpec& spec, double value) {
  const std::string flag = "--" + spec.name;
  if (spec.kind == Kind::kFlag) {
    if (value != 0) spec.set(o, 1);
    return;
  }
  if (!std::isfinite(value) || value < spec.lo || value > spec.hi)
    throw std::invalid_argument(flag + ": " + number_text(value) + " is not in [" + number_text(spec.lo) +
                                ", " + number_text(spec.hi) + "]");
  if (spec.kind == Kind::kInt && value != std::floor(value))
    throw std::invalid_argument(flag + ": " + number_text(value) + " is not an integer");
  spec.set(o, value);
}

std::string estimator_options_markdown() {
  std::string md = "| option | estimators | meaning | default |\n|---|---|---|---|\n";
  for (const OptionSpec& s : estimator_options_table()) {
    std::string option = "`--" + s.name +
                         (s.kind == Kind::kFlag  ? ""
                          : s.kind == Kind::kInt ? " N"
                                                 : " X") +
                         "`";
    std::string meaning = s.help;
    if (s.kind != Kind::kFlag) meaning += ", " + number_text(s.lo) + "–" + number_text(s.hi);
    md += "| " + option + " | " + s.estimators + " | " + meaning + " | " + s.default_text + " |\n";
  }
  return md;
}

}  // namespace vg
