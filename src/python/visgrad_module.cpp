// The Python module `visgrad`: scenes, parameters, estimators, renders and comparisons as numpy arrays and
// dicts, through the same code as the command line (options are parsed by the CLI's own parser, so the
// same values are accepted and refused with the same messages).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/cli_common.h"
#include "core/parallel_tiles.h"
#include "experiment/compare_run.h"
#include "optimize/scene_at.h"
#include "scene/scene_loader.h"

namespace py = pybind11;

namespace vg::python {

namespace {

// ---- Ctrl-C -----------------------------------------------------------------------------------------------
// While a render runs without the GIL, Python's own SIGINT handler only sets a flag that nobody reads until
// the render returns. While any render runs, a handler of ours asks every tile loop to stop instead (one flag
// for the process: a Ctrl-C stops all renders of all threads, each raising KeyboardInterrupt); the first
// render to start installs it and the last to finish puts Python's back, so concurrent calls from several
// Python threads neither lose the handler nor clear each other's Ctrl-C.
void on_sigint(int) { request_cancel(true); }

std::mutex g_sigint_mutex;
int g_renders = 0;
struct sigaction g_python_handler {};

struct SigintScope {
  SigintScope() {
    std::lock_guard<std::mutex> lock(g_sigint_mutex);
    if (g_renders++ > 0) return;
    request_cancel(false);
    struct sigaction ours {};
    ours.sa_handler = on_sigint;
    sigemptyset(&ours.sa_mask);
    sigaction(SIGINT, &ours, &g_python_handler);
  }
  ~SigintScope() {
    std::lock_guard<std::mutex> lock(g_sigint_mutex);
    if (--g_renders > 0) return;
    sigaction(SIGINT, &g_python_handler, nullptr);
    request_cancel(false);
  }
};

template <class F>
auto interruptible(F&& render) {
  const SigintScope scope;
  auto interrupted = [] {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    return py::error_already_set();
  };
  try {
    py::gil_scoped_release release;
    auto result = render();
    // A Ctrl-C after the last tile's check: the render finished, but it was asked to stop.
    if (cancel_requested()) throw Cancelled();
    return result;
  } catch (const Cancelled&) {
    throw interrupted();
  }
}

// ---- options --------------------------------------------------------------------------------------------
// A render's settings as the command line would have them: {"aux_rays": 4, "no_cv": True} becomes
// "--aux-rays 4 --no-cv", parsed by the CLI's parser.
cli::CommonOptions parse_options(const py::dict& options, std::optional<int> spp, uint64_t seed, int threads,
                                 std::optional<double> fd_eps) {
  CLI::App parser;
  cli::CommonOptions common;
  cli::add_common_options(parser, common, "");
  std::vector<std::string> args = {"<scene>"};
  auto known = [&](const std::string& flag) -> const CLI::Option* {
    for (const CLI::Option* opt : parser.get_options())
      if (opt->check_lname(flag.substr(2))) return opt;
    return nullptr;
  };
  for (const auto& [key, value] : options) {
    const std::string name = py::str(key);
    std::string flag = "--" + name;
    std::replace(flag.begin(), flag.end(), '_', '-');
    const CLI::Option* opt = known(flag);
    if (!opt || flag == "--out" || flag == "--size" || flag == "--spp" || flag == "--seed" ||
        flag == "--threads" || flag == "--quiet")
      throw py::value_error("options: unknown key '" + name +
                            "' (keys are compare's options without '--', '-' as '_', e.g. aux_rays, no_cv; "
                            "spp, size, seed and threads are arguments of their own)");
    if (opt->get_expected_min() == 0) {  // a flag
      if (!py::isinstance<py::bool_>(value))
        throw py::value_error("options: '" + name + "' is a flag: True or False");
      if (value.cast<bool>()) args.push_back(flag);
    } else {
      args.push_back(flag);
      args.push_back(py::str(value));
    }
  }
  if (spp) args.insert(args.end(), {"--spp", std::to_string(*spp)});
  if (threads > 0) args.insert(args.end(), {"--threads", std::to_string(threads)});
  if (fd_eps) args.insert(args.end(), {"--fd-eps", py::str(py::float_(*fd_eps))});
  args.insert(args.end(), {"--seed", std::to_string(seed)});
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last to first
  try {
    parser.parse(args);
  } catch (const CLI::ParseError& e) {
    throw py::value_error(std::string("options: ") + e.what());
  }
  return common;
}

Scene sized(const Scene& scene, const std::optional<std::pair<int, int>>& size) {
  Scene s = scene;
  if (size) cli::apply_size(s, std::to_string(size->first) + "x" + std::to_string(size->second));
  return s;
}

// ---- arrays -----------------------------------------------------------------------------------------------
// float32 (H, W, 3), the values the EXRs store.
py::array_t<float> to_array(const Image& image) {
  py::array_t<float> a({py::ssize_t(image.height()), py::ssize_t(image.width()), py::ssize_t(3)});
  float* out = a.mutable_data();
  const auto& v = image.values();
  for (size_t i = 0; i < v.size(); ++i) out[i] = float(v[i]);
  return a;
}

Image from_array(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 3 || a.shape(2) != 3) throw py::value_error("expected an (H, W, 3) array");
  Image image(int(a.shape(1)), int(a.shape(0)));
  std::copy(a.data(), a.data() + a.size(), image.values().begin());
  return image;
}

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

struct RenderResult {
  py::array_t<float> primal;
  py::dict gradients;
  double time_s = 0;
  uint64_t rays = 0, nonfinite = 0;
  py::dict nonfinite_per_param;
};

// ---- the functions --------------------------------------------------------------------------------------
Scene load(const py::object& source, const std::optional<std::string>& base_dir) {
  if (py::isinstance<py::dict>(source)) {
    const std::string text = py::str(py::module_::import("json").attr("dumps")(source));
    namespace fs = std::filesystem;
    const fs::path dir = base_dir ? fs::path(*base_dir) : fs::current_path();
    return load_scene_from_text(text, (dir / "<dict>").string());
  }
  if (base_dir) throw py::value_error("load_scene: base_dir is for dict scenes (a file's folder is its own)");
  return load_scene(py::str(source).cast<std::string>());
}

std::vector<Parameter> parameters_named(const Scene& scene, const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ",") + n;
  return names.empty() ? std::vector<Parameter>{} : find_parameters(scene, list);
}

RenderResult render(const Scene& base, const std::optional<std::string>& estimator,
                    const std::vector<std::string>& param_names, std::optional<int> spp,
                    std::optional<std::pair<int, int>> size, uint64_t seed, int threads,
                    const py::dict& options, bool progress) {
  const cli::CommonOptions common = parse_options(options, spp, seed, threads, std::nullopt);
  const Scene scene = sized(base, size);
  const std::vector<Parameter> params = parameters_named(scene, param_names);
  const Estimator& est =
      cli::render_estimator(estimator.value_or(""), !params.empty(), "params", "visgrad.params(scene)");
  est.check_supported(scene, params);
  EstimateRequest req;
  req.scene = &scene;
  req.params = params;
  req.spp = cli::effective_spp(common, scene);
  req.seed = seed;
  req.tiles = cli::tile_options(common);
  req.tiles.progress = progress;
  req.options = cli::estimator_options(common);
  const Estimate e = interruptible([&] { return run_estimator(est, req); });
  RenderResult r;
  r.primal = to_array(e.primal);
  for (size_t k = 0; k < params.size(); ++k) {
    r.gradients[py::str(params[k].name)] = to_array(e.gradients[k]);
    r.nonfinite_per_param[py::str(params[k].name)] = e.nonfinite[k];
  }
  r.time_s = e.time_s;
  r.rays = e.rays;
  r.nonfinite = e.nonfinite_total();
  return r;
}

py::object compare(const Scene& base, const std::vector<std::string>& param_names,
                   const std::vector<std::string>& estimators, std::optional<int> spp, int runs,
                   int reference_spp, std::optional<std::string> reference, bool reference_richardson,
                   bool reference_error, std::optional<std::pair<int, int>> size, uint64_t seed, int threads,
                   std::optional<double> fd_eps, const py::dict& options, const std::string& cache,
                   bool record_refusals, bool progress) {
  const cli::CommonOptions common = parse_options(options, spp, seed, threads, fd_eps);
  const Scene scene = sized(base, size);
  if (param_names.empty()) throw py::value_error("compare: params is empty");
  if (runs < 1) throw py::value_error("compare: runs must be at least 1");
  if (reference_spp < 1) throw py::value_error("compare: reference_spp must be at least 1");
  CompareSettings s;
  s.params = parameters_named(scene, param_names);
  s.estimators = estimators;
  s.spp = cli::effective_spp(common, scene);
  s.seed = seed;
  s.runs = runs;
  s.options = cli::estimator_options(common);
  s.tiles = cli::tile_options(common);
  s.tiles.progress = progress;
  s.reference_file = reference.value_or("");
  s.reference_spp = reference_spp;
  s.cache_dir = cache;
  s.richardson = reference_richardson;
  s.reference_error = reference_error && !reference;
  s.record_refusals = record_refusals;
  s.quiet = !progress;
  const CompareResult result = interruptible([&] { return compare_estimators(scene, s, scene.path); });
  return to_python(result.json);
}

Scene set_parameters(const Scene& base, const std::map<std::string, double>& values) {
  std::vector<Parameter> ps;
  std::vector<double> x;
  for (const auto& [name, value] : values) {
    ps.push_back(find_parameter(base, name));
    x.push_back(value);
  }
  return scene_at(base, ps, x);
}

}  // namespace

}  // namespace vg::python

PYBIND11_MODULE(visgrad, m) {
  using namespace vg;
  using namespace vg::python;
  m.doc() =
      "visgrad: gradients of path-traced images with respect to scene parameters that move visibility "
      "(naive AD, finite differences, reparameterization, edge sampling), as numpy arrays.";
  py::register_exception<Unsupported>(m, "Unsupported", PyExc_RuntimeError);

  py::class_<Scene>(m, "Scene", "a loaded scene at θ₀ (visgrad.load_scene)")
      .def_property_readonly("path", [](const Scene& s) { return s.path; })
      .def_property_readonly("size",
                             [](const Scene& s) { return py::make_tuple(s.camera.width, s.camera.height); })
      .def_property_readonly("spp", [](const Scene& s) { return s.render.spp; })
      .def_property_readonly("max_depth", [](const Scene& s) { return s.render.max_depth; })
      .def_property_readonly("triangles", &Scene::triangle_count)
      .def_property_readonly("edges", &Scene::edge_count)
      .def("__repr__", [](const Scene& s) {
        return "<visgrad.Scene " + s.path + ", " + std::to_string(s.camera.width) + "x" +
               std::to_string(s.camera.height) + ", " + std::to_string(s.triangle_count()) + " triangles>";
      });

  py::class_<RenderResult>(m, "RenderResult", "what visgrad.render returns")
      .def_readonly("primal", &RenderResult::primal, "float32 (H, W, 3): the image")
      .def_readonly("gradients", &RenderResult::gradients, "{param: float32 (H, W, 3)}: d(image)/dθ")
      .def_readonly("time_s", &RenderResult::time_s)
      .def_readonly("rays", &RenderResult::rays)
      .def_readonly("nonfinite", &RenderResult::nonfinite, "samples dropped as non-finite, all parameters")
      .def_readonly("nonfinite_per_param", &RenderResult::nonfinite_per_param);

  m.def("load_scene", &load, py::arg("scene"), py::arg("base_dir") = py::none(),
        "Loads a scene file (a path) or a dict in the scene JSON schema; a dict's mesh paths are relative to "
        "base_dir (default: the current folder). Errors raise RuntimeError with the CLI's message.");
  m.def(
      "params",
      [](const Scene& s) {
        std::vector<std::tuple<std::string, bool, std::string>> out;
        for (const auto& p : list_parameters(s)) out.emplace_back(p.name, p.moves_discontinuity, p.unit);
        return out;
      },
      py::arg("scene"), "[(name, moves_edges, unit), ...], as 'visgrad params'");
  m.def(
      "estimators",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& e : estimator_registry()) out.emplace_back(e->name(), e->description());
        return out;
      },
      "[(name, description), ...], as 'visgrad estimators'");
  m.def("render", &render, py::arg("scene"), py::arg("estimator") = py::none(),
        py::arg("params") = std::vector<std::string>{}, py::arg("spp") = py::none(),
        py::arg("size") = py::none(), py::arg("seed") = 0, py::arg("threads") = 0,
        py::arg("options") = py::dict(), py::arg("progress") = false,
        "Renders the primal image and one gradient per parameter, as 'visgrad render' (same arrays as its "
        "EXRs). estimator: default naive with params, else none; options: compare's options without '--' "
        "('-' as '_'), e.g. {'aux_rays': 4, 'no_cv': True}. The GIL is released; Ctrl-C raises "
        "KeyboardInterrupt.");
  m.def("compare", &compare, py::arg("scene"), py::arg("params"), py::arg("estimators"),
        py::arg("spp") = py::none(), py::arg("runs") = 1, py::arg("reference_spp") = 1024,
        py::arg("reference") = py::none(), py::arg("reference_richardson") = false,
        py::arg("reference_error") = true, py::arg("size") = py::none(), py::arg("seed") = 0,
        py::arg("threads") = 0, py::arg("fd_eps") = py::none(), py::arg("options") = py::dict(),
        py::arg("cache") = "results/cache", py::arg("record_refusals") = false, py::arg("progress") = false,
        "Errors of estimators against an fd reference: the dict 'visgrad compare --json' prints.");
  m.def(
      "read_exr", [](const std::string& path) { return to_array(read_exr(path)); }, py::arg("path"),
      "An RGB EXR (the CLI's primal.exr, grad*.exr, reference*.exr) as a float32 (H, W, 3) array.");
  m.def(
      "mae_rel",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& g,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& ref) {
        return mae_rel(from_array(g), from_array(ref));
      },
      py::arg("g"), py::arg("ref"),
      "compare's MAE_rel: mean |g − ref| where |ref| > 1 % of max |ref|, over max |ref| (the paper's Fig. 3 "
      "metric).");
  m.def("set_parameters", &set_parameters, py::arg("scene"), py::arg("values"),
        "The scene with each named parameter moved to its value (offsets from θ₀), as optimize evaluates an "
        "iterate: {'occluder.translate.x': 0.1}.");
}
