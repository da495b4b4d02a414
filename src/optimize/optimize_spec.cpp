#include "optimize/optimize_spec.h"

#include <cmath>
#include <filesystem>
#include <numeric>

#include "estimators/option_table.h"
#include "scene/json_reader.h"

namespace vg {

namespace {
using nlohmann::json;

template <class F>
void each_element(JsonObject& o, const std::string& key, const char* what, F f) {
  const json& v = o.require(key);
  if (!v.is_array() || v.empty()) o.fail(key, std::string("expected a non-empty list of ") + what);
  for (const json& e : v)
    if (!f(e)) o.fail(key, std::string("expected a non-empty list of ") + what);
}
void read_pose_parameters(JsonObject& o, OptimizeSpec& s) {
  each_element(o, "params", "parameter names", [&](const json& e) {
    if (!e.is_string()) return false;
    s.params.push_back(e.get<std::string>());
    return true;
  });
  each_element(o, "start", "non-zero finite numbers", [&](const json& e) {
    if (!e.is_number() || !std::isfinite(e.get<double>()) || e.get<double>() == 0) return false;
    s.start.push_back(e.get<double>());
    return true;
  });
  if (s.start.size() != s.params.size()) o.fail("start", "expected one value per parameter");
}

void read_heightfield_stages(JsonObject h, HeightfieldStages& hs) {
  hs.object = h.string("object");
  each_element(h, "controls", "control grid sizes (2–64)", [&](const json& e) {
    if (!e.is_number_integer() || e.get<int>() < 2 || e.get<int>() > 64) return false;
    hs.controls.push_back(e.get<int>());
    return true;
  });
  for (size_t k = 1; k < hs.controls.size(); ++k)
    if ((hs.controls[k] - 1) % (hs.controls[k - 1] - 1) != 0 || hs.controls[k] <= hs.controls[k - 1])
      h.fail("controls",
             "each grid must refine the one before: (n - 1) a multiple of (previous n - 1), e.g. "
             "[5, 9, 17]");
  each_element(h, "iterations", "iteration counts (1–10000)", [&](const json& e) {
    if (!e.is_number_integer() || e.get<int>() < 1 || e.get<int>() > 10000) return false;
    hs.iterations.push_back(e.get<int>());
    return true;
  });
  if (hs.iterations.size() != hs.controls.size()) h.fail("iterations", "expected one count per stage");
  hs.height_scale = h.number("height_scale", 0.1);
  if (!(hs.height_scale > 0 && hs.height_scale < 100))
    h.fail("height_scale", "expected a number in (0, 100)");
  hs.fix_border = h.boolean("fix_border", true);
  hs.smoothness = h.number("smoothness", 0);
  if (!(hs.smoothness >= 0 && hs.smoothness < 1e6)) h.fail("smoothness", "expected a number in [0, 1e6)");
  if (hs.fix_border && hs.controls.front() < 3)
    h.fail("controls", "with a fixed border every grid needs an interior: at least 3 nodes per side");
  h.finish();
}

std::vector<int> grid_list(JsonObject& o, const std::string& key, int lo, int hi) {
  std::vector<int> out;
  each_element(o, key, ("grid sizes (" + std::to_string(lo) + "–" + std::to_string(hi) + ")").c_str(),
               [&](const json& e) {
                 if (!e.is_number_integer() || e.get<int>() < lo || e.get<int>() > hi) return false;
                 out.push_back(e.get<int>());
                 return true;
               });
  return out;
}

std::vector<double> value_list(JsonObject& o, const std::string& key, size_t count) {
  std::vector<double> out;
  each_element(o, key, "finite numbers", [&](const json& e) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) return false;
    out.push_back(e.get<double>());
    return true;
  });
  if (out.size() != count)
    o.fail(key, "expected " + std::to_string(count) + " values (the truth grid, row-major), got " +
                    std::to_string(out.size()));
  return out;
}

void read_surface_stages(JsonObject o, SurfaceStages& st) {
  st.object = o.string("object");
  st.material = o.string("material", "");
  st.controls = grid_list(o, "controls", 2, 64);
  if (st.textured())
    st.texture = grid_list(o, "texture", 1, 128);
  else if (o.has("texture"))
    o.fail("texture", "a surface problem without a \"material\" fits no texture");
  else
    st.texture.assign(st.controls.size(), 0);
  each_element(o, "iterations", "iteration counts (1–10000)", [&](const json& e) {
    if (!e.is_number_integer() || e.get<int>() < 1 || e.get<int>() > 10000) return false;
    st.iterations.push_back(e.get<int>());
    return true;
  });
  if (st.texture.size() != st.controls.size()) o.fail("texture", "expected one resolution per stage");
  if (st.iterations.size() != st.controls.size()) o.fail("iterations", "expected one count per stage");
  st.smoothness = o.number("smoothness", 0);
  if (!(st.smoothness >= 0 && st.smoothness < 1e6)) o.fail("smoothness", "expected a number in [0, 1e6)");
  const std::string fit = o.string("fit", st.textured() ? "both" : "shape");
  if (!st.textured() && fit != "shape")
    o.fail("fit", "without a \"material\" only the shape is fitted (\"shape\")");
  if (fit == "both")
    st.fitted = SurfaceStages::Fitted::kBoth;
  else if (fit == "shape")
    st.fitted = SurfaceStages::Fitted::kShape;
  else if (fit == "texture")
    st.fitted = SurfaceStages::Fitted::kTexture;
  else
    o.fail("fit", "expected \"both\", \"shape\" (the texture held at the truth) or \"texture\"");
  st.control_step = o.number("control_step", 0.1);
  st.texel_step = o.number("texel_step", 0.02);
  if (!(st.control_step > 0 && st.control_step < 100))
    o.fail("control_step", "expected a number in (0, 100)");
  if (!(st.texel_step > 0 && st.texel_step < 10)) o.fail("texel_step", "expected a number in (0, 10)");
  JsonObject t = o.object("truth");
  st.truth_controls = t.integer("controls", 0, 2, 64);
  st.truth_displace = value_list(t, "displace", size_t(st.truth_controls) * st.truth_controls);
  if (st.textured()) {
    st.truth_texture = t.integer("texture", 0, 1, 128);
    st.truth_albedo = value_list(t, "albedo", size_t(st.truth_texture) * st.truth_texture);
  }
  t.finish();
  o.finish();
}

}  // namespace

OptimizeSpec load_optimize_spec(const std::string& path, bool quick) {
  json effective = with_variant_settings(read_json_object(path), path, quick ? "quick" : "",
                                         {"size",           "spp",
                                          "target_spp",     "iterations",
                                          "estimators",     "snapshots",
                                          "heightfield",    "surface",
                                          "views",          "learning_rate",
                                          "solver",         "fresh_seeds",
                                          "rate_decay",     "rate_warmup",
                                          "rate_warmup_on", "time_budget",
                                          "equal_travel",   "match_mean_luminance",
                                          "target_scale",   "estimator_options"});
  JsonObject o(effective, path, "");
  o.allow_only({"name",         "description",   "scene",          "params",
                "start",        "heightfield",   "size",           "spp",
                "target",       "target_spp",    "iterations",     "seed",
                "solver",       "learning_rate", "estimators",     "snapshots",
                "surface",      "views",         "novel_view",     "fresh_seeds",
                "rate_decay",   "time_budget",   "equal_travel",   "match_mean_luminance",
                "target_scale", "rate_warmup",   "rate_warmup_on", "estimator_options"});
  OptimizeSpec s;
  s.file = path;
  s.name = o.string("name");
  s.description = o.string("description", "");
  s.scene = (std::filesystem::path(path).parent_path() / o.string("scene")).lexically_normal().string();
  if (!std::filesystem::is_regular_file(s.scene)) o.fail("scene", "no such scene: " + s.scene);
  if (o.has("target")) {
    s.target = (std::filesystem::path(path).parent_path() / o.string("target")).lexically_normal().string();
    if (!std::filesystem::is_regular_file(s.target)) o.fail("target", "no such image: " + s.target);
  }
  if (o.has("surface")) {
    if (o.has("params") || o.has("start") || o.has("iterations") || o.has("heightfield"))
      o.fail("surface",
             "a surface problem has no \"params\", \"start\", \"iterations\" or \"heightfield\" (its "
             "stages set them)");
    read_surface_stages(o.object("surface"), s.surface);
  } else if (o.has("heightfield")) {
    if (o.has("params") || o.has("start") || o.has("iterations"))
      o.fail("heightfield",
             "a heightfield problem has no \"params\", \"start\" or \"iterations\" (its stages "
             "set them)");
    read_heightfield_stages(o.object("heightfield"), s.heightfield);
  } else {
    read_pose_parameters(o, s);
  }
  if (o.has("size")) {
    const json& v = o.require("size");
    if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
        v[0].get<int>() < 1 || v[1].get<int>() < 1 || v[0].get<int>() > 4096 || v[1].get<int>() > 4096)
      o.fail("size", "expected [width, height], each 1–4096");
    s.width = v[0].get<int>(), s.height = v[1].get<int>();
  }
  s.spp = o.integer("spp", 16, 1, 1 << 16);
  s.target_spp = o.integer("target_spp", 256, 1, 1 << 20);
  if (!s.surface.object.empty())
    s.iterations = std::accumulate(s.surface.iterations.begin(), s.surface.iterations.end(), 0);
  else if (s.heightfield.object.empty())
    s.iterations = o.integer("iterations", 15, 1, 10000);
  else
    s.iterations = std::accumulate(s.heightfield.iterations.begin(), s.heightfield.iterations.end(), 0);
  if (o.has("views")) {
    const json& v = o.require("views");
    if (!v.is_array() || v.empty() || v.size() > 64) o.fail("views", "expected a list of 1–64 cameras");
    for (const json& c : v) {
      if (!c.is_object()) o.fail("views", "expected camera objects (as a scene's \"camera\")");
      s.views.push_back(c);
    }
    if (!s.target.empty()) o.fail("target", "a multi-view problem renders its targets from the scene");
  }
  if (o.has("novel_view")) {
    s.novel_view = o.require("novel_view");
    if (!s.novel_view.is_object()) o.fail("novel_view", "expected a camera object (as a scene's \"camera\")");
  }
  s.seed = uint64_t(o.integer("seed", 0, 0, 1 << 30));
  s.solver = o.string("solver", "levenberg_marquardt");
  if (s.solver != "levenberg_marquardt" && s.solver != "adam" && s.solver != "lbfgs")
    o.fail("solver", "expected \"levenberg_marquardt\", \"adam\" or \"lbfgs\"");
  s.learning_rate = o.number("learning_rate", 0.05);
  if (!(s.learning_rate > 0 && s.learning_rate < 10)) o.fail("learning_rate", "expected a number in (0, 10)");
  s.fresh_seeds = o.boolean("fresh_seeds", false);
  if (s.fresh_seeds && s.solver != "adam")
    o.fail("fresh_seeds", "only Adam takes a new seed every iteration");
  s.rate_decay = o.number("rate_decay", 1.0);
  if (!(s.rate_decay > 0 && s.rate_decay <= 1)) o.fail("rate_decay", "expected a fraction in (0, 1]");
  if (s.rate_decay != 1 && s.solver != "adam") o.fail("rate_decay", "only Adam has a learning rate");
  s.rate_warmup = o.integer("rate_warmup", 0, 0, 1000);
  if (s.rate_warmup != 0 && s.solver != "adam") o.fail("rate_warmup", "only Adam has a learning rate");
  const std::string warmup_on = o.string("rate_warmup_on", "all");
  if (warmup_on != "all" && warmup_on != "texels") o.fail("rate_warmup_on", "expected \"all\" or \"texels\"");
  if (o.has("rate_warmup_on") && s.rate_warmup == 0) o.fail("rate_warmup_on", "needs a rate_warmup");
  s.rate_warmup_texels_only = warmup_on == "texels";
  s.time_budget = o.number("time_budget", 0.0);
  if (!(s.time_budget >= 0 && s.time_budget <= 1e6))
    o.fail("time_budget", "expected seconds per estimator in [0, 1e6] (0: none)");
  if (s.time_budget > 0 && s.solver != "adam")
    o.fail("time_budget", "only Adam stops on time (Ceres' solvers stop on iterations)");
  s.equal_travel = o.boolean("equal_travel", false);
  if (s.equal_travel && !(s.time_budget > 0))
    o.fail("equal_travel", "needs a time_budget (Adam's steps are planned as a share of it)");
  s.match_mean_luminance = o.boolean("match_mean_luminance", false);
  s.target_scale = o.number("target_scale", 1.0);
  if (!(s.target_scale > 0 && s.target_scale <= 1e6)) o.fail("target_scale", "expected a factor in (0, 1e6]");
  each_element(o, "estimators", "estimator names", [&](const json& e) {
    if (!e.is_string()) return false;
    s.estimators.push_back(e.get<std::string>());
    return true;
  });
  if (o.has("estimator_options")) {
    const json& opts = o.require("estimator_options");
    if (!opts.is_object())
      o.fail("estimator_options", "expected an object of option names (the command line's, without --)");
    EstimatorOptions checked;  // only for the ranges: the fit takes them with the command line's
    for (const auto& [name, value] : opts.items()) {
      const std::string key = "estimator_options." + name;
      const OptionSpec* option = find_estimator_option(name);
      if (!option) o.fail(key, "unknown estimator option (visgrad optimize --help lists them)");
      if (option->kind == OptionSpec::Kind::kFlag) {
        if (!value.is_boolean()) o.fail(key, "expected true or false");
        if (value.get<bool>()) s.option_flags.insert(option->name);
        continue;
      }
      if (!value.is_number()) o.fail(key, "expected a number");
      try {
        set_estimator_option(checked, *option, value.get<double>());
      } catch (const std::invalid_argument& e) {
        o.fail(key, e.what());
      }
      s.option_numbers[option->name] = value.get<double>();
    }
  }
  if (o.has("snapshots"))
    each_element(o, "snapshots", "iteration numbers", [&](const json& e) {
      if (!e.is_number_integer() || e.get<int>() < 0) return false;
      s.snapshots.push_back(e.get<int>());
      return true;
    });
  o.finish();
  effective["quick_mode"] = quick;
  s.settings = effective;
  return s;
}

}  // namespace vg
