// The Python module `visgrad`: scenes, parameters, estimators, renders and comparisons as numpy arrays and
// dicts, through the library the command line uses (options through the same option table, so the same
// values are accepted and refused with the same messages).
#include <pybind11/eval.h>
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

#include "core/number_text.h"
#include "core/parallel_tiles.h"
#include "estimators/option_table.h"
#include "experiment/compare_run.h"
#include "optimize/scene_at.h"
#include "render/adjoint.h"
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
// A render's settings from keyword arguments and the options dict, checked by the library's option table
// (estimators/option_table.h) as the command line checks them: {"aux_rays": 4, "no_cv": True}.
// The option keys, for messages.
std::string option_keys() {
  std::string keys = "fd_eps";
  for (const OptionSpec& spec : estimator_options_table()) keys += ", " + spec.key();
  return keys;
}

// The option keys as the docstrings list them, one per line.
std::string options_doc() {
  std::string doc =
      "      fd_eps (float > 0, default 1e-3; fd): the finite-difference step, in the parameter's unit\n";
  for (const OptionSpec& spec : estimator_options_table()) {
    std::string kind = spec.kind == OptionSpec::Kind::kFlag  ? "bool"
                       : spec.kind == OptionSpec::Kind::kInt ? "int"
                                                             : "float";
    const std::string range =
        spec.kind == OptionSpec::Kind::kFlag ? "" : ", " + number_text(spec.lo) + "–" + number_text(spec.hi);
    doc += "      " + spec.key() + " (" + kind + range + ", default " + spec.default_text + "; " +
           spec.estimators + "): " + spec.help + "\n";
  }
  return doc;
}

struct Settings {
  EstimatorOptions options;
  int spp = 0;
  TileOptions tiles;
};

Settings settings_of(const Scene& scene, const py::dict& options, std::optional<int> spp, int threads,
                     std::optional<double> fd_eps, bool progress) {
  Settings s;
  s.spp = spp.value_or(scene.render.spp);
  if (s.spp < 1 || s.spp > (1 << 20)) throw py::value_error("spp: must be between 1 and 1048576");
  if (threads < 0 || threads > 1024) throw py::value_error("threads: must be between 0 (all cores) and 1024");
  s.tiles.threads = threads;
  s.tiles.progress = progress;
  // compare's fd_eps argument, or render's fd_eps option: one check.
  auto set_fd_eps = [&](double h) {
    if (!(h > 0)) throw py::value_error("fd_eps: must be positive");
    s.options.fd_eps = h;
  };
  if (fd_eps) set_fd_eps(*fd_eps);
  for (const auto& [key, value] : options) {
    const std::string name = py::str(key);
    if (name == "fd_eps") {  // render's fd step (compare has its own argument)
      if (!py::isinstance<py::float_>(value) && !py::isinstance<py::int_>(value))
        throw py::value_error("options: 'fd_eps' is a number");
      set_fd_eps(value.cast<double>());
      continue;
    }
    const OptionSpec* spec = find_estimator_option(name);
    if (!spec || name.find('-') != std::string::npos)
      throw py::value_error("options: unknown key '" + name + "' (keys: " + option_keys() +
                            "; spp, size, seed and threads are arguments of their own)");
    const bool is_bool = py::isinstance<py::bool_>(value);
    if (spec->kind == OptionSpec::Kind::kFlag && !is_bool)
      throw py::value_error("options: '" + name + "' is a flag: True or False");
    if (spec->kind != OptionSpec::Kind::kFlag &&
        (is_bool || (!py::isinstance<py::float_>(value) && !py::isinstance<py::int_>(value))))
      throw py::value_error("options: '" + name + "' is a number");
    try {
      set_estimator_option(s.options, *spec, value.cast<double>());
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("options: ") + e.what());
    }
  }
  return s;
}

EstimateRequest request_of(const Scene& scene, const std::vector<Parameter>& params, const Settings& settings,
                           uint64_t seed) {
  EstimateRequest req;
  req.scene = &scene;
  req.params = params;
  req.spp = settings.spp;
  req.seed = seed;
  req.tiles = settings.tiles;
  req.options = settings.options;
  return req;
}

Scene sized(const Scene& scene, const std::optional<std::pair<int, int>>& size) {
  Scene s = scene;
  if (size) apply_size(s, std::to_string(size->first) + "x" + std::to_string(size->second));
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
  const Scene scene = sized(base, size);
  const Settings settings = settings_of(scene, options, spp, threads, std::nullopt, progress);
  const std::vector<Parameter> params = parameters_named(scene, param_names);
  const Estimator& est =
      render_estimator(estimator.value_or(""), !params.empty(), "params", "visgrad.params(scene)");
  est.check_supported(scene, params);
  EstimateRequest req = request_of(scene, params, settings, seed);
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
                   std::optional<double> fd_eps, const py::dict& options,
                   const std::optional<std::string>& cache, bool record_refusals, bool progress) {
  const Scene scene = sized(base, size);
  const Settings settings = settings_of(scene, options, spp, threads, fd_eps, progress);
  if (param_names.empty()) throw py::value_error("compare: params is empty");
  if (runs < 1) throw py::value_error("compare: runs must be at least 1");
  if (reference_spp < 1) throw py::value_error("compare: reference_spp must be at least 1");
  CompareSettings s;
  s.params = parameters_named(scene, param_names);
  s.estimators = estimators;
  s.spp = settings.spp;
  s.seed = seed;
  s.runs = runs;
  s.options = settings.options;
  s.tiles = settings.tiles;
  s.reference_file = reference.value_or("");
  s.reference_spp = reference_spp;
  s.cache_dir = cache.value_or("");  // references are cached only where asked
  s.richardson = reference_richardson;
  s.reference_error = reference_error && !reference;
  s.record_refusals = record_refusals;
  s.quiet = !progress;
  const CompareResult result = interruptible([&] { return compare_estimators(scene, s, scene.path); });
  return to_python(result.json);
}

// visgrad.backward: the adjoint request, as `visgrad render --adjoint`.
py::tuple backward(const Scene& base,
                   const py::array_t<double, py::array::c_style | py::array::forcecast>& adjoint,
                   const std::string& estimator, const std::vector<std::string>& param_names,
                   std::optional<int> spp, std::optional<std::pair<int, int>> size, uint64_t seed,
                   int threads, const py::dict& options, bool progress) {
  const Scene scene = sized(base, size);
  const Settings settings = settings_of(scene, options, spp, threads, std::nullopt, progress);
  if (param_names.empty()) throw py::value_error("backward: params is empty");
  const std::vector<Parameter> params = parameters_named(scene, param_names);
  const Estimator& est = render_estimator(estimator, true, "params", "visgrad.params(scene)");
  est.check_supported(scene, params);
  const Image a = from_array(adjoint);
  check_adjoint(scene, a);
  EstimateRequest req = request_of(scene, params, settings, seed);
  req.adjoint = &a;
  const Estimate e = interruptible([&] { return run_estimator(est, req); });
  py::list names;
  for (const Parameter& p : params) names.append(p.name);
  py::array_t<double> g(py::ssize_t(e.adjoint_gradient.size()));
  std::copy(e.adjoint_gradient.begin(), e.adjoint_gradient.end(), g.mutable_data());
  return py::make_tuple(names, g);
}

// The primal in float64 (render's arrays are the EXRs' float32), for visgrad.torch.
py::array_t<double> primal64(const Scene& scene, std::optional<int> spp, uint64_t seed, int threads) {
  const Settings settings = settings_of(scene, py::dict(), spp, threads, std::nullopt, false);
  EstimateRequest req;
  req.scene = &scene;
  req.spp = settings.spp;
  req.seed = seed;
  req.tiles = settings.tiles;
  const Estimate e = interruptible([&] { return run_estimator(find_estimator("none"), req); });
  py::array_t<double> a({py::ssize_t(e.primal.height()), py::ssize_t(e.primal.width()), py::ssize_t(3)});
  std::copy(e.primal.values().begin(), e.primal.values().end(), a.mutable_data());
  return a;
}

// visgrad.torch, in Python: torch is imported when it is first used, not with visgrad.
const char* kTorchModule = R"py(
"""visgrad.torch: scene parameters as a PyTorch tensor.

render(scene, params, values, ...) returns the image (H, W, 3) at θ₀ + values as a tensor whose backward
runs visgrad's adjoint pass: a loss written in PyTorch back-propagates into the scene's parameters in one
pass whatever their number. values are offsets from θ₀, each in its parameter's unit, as set_parameters
takes them; the gradient is the estimator's at that scene (for translations, texels, controls and radiance
exactly the derivative along values; rotations and scales are re-centred on the moved object).
"""
# _visgrad: the visgrad module itself, set before this runs (it is still being imported).
_function = None


def _render_function():
    global _function
    if _function is not None:
        return _function
    import torch

    class Render(torch.autograd.Function):
        @staticmethod
        def forward(ctx, values, scene, names, settings):
            offsets = values.detach().to(torch.float64).cpu().numpy().tolist()
            moved = _visgrad.set_parameters(scene, dict(zip(names, offsets)))
            ctx.moved, ctx.names, ctx.settings = moved, names, settings
            primal = _visgrad._primal64(moved, spp=settings["spp"], seed=settings["seed"],
                                        threads=settings["threads"])
            return torch.from_numpy(primal).to(values.dtype)

        @staticmethod
        def backward(ctx, grad_output):
            adjoint = grad_output.detach().to(torch.float64).cpu().numpy()
            _, g = _visgrad.backward(ctx.moved, adjoint, params=ctx.names, **ctx.settings)
            return torch.from_numpy(g).to(grad_output.dtype), None, None, None

    _function = Render
    return _function


def render(scene, params, values, estimator="naive", spp=None, seed=0, threads=0, options=None):
    """The image at θ₀ + values, differentiable in values.

    scene: a visgrad.Scene; params: parameter names (visgrad.find_params expands globs), one per entry
    of values, a 1-D tensor of offsets; estimator, spp, seed, threads, options: as visgrad.backward's.
    The image is the path tracer's at the moved scene (spp and seed as given); its backward is the
    estimator's adjoint pass there, with the same seed.
    """
    params = list(params)
    if values.dim() != 1 or values.shape[0] != len(params):
        raise ValueError("visgrad.torch.render: values must be a 1-D tensor of %d offsets (one per parameter)"
                         % len(params))
    settings = {"estimator": estimator, "spp": spp, "seed": seed, "threads": threads,
                "options": dict(options or {})}
    return _render_function().apply(values, scene, params, settings)
)py";

Scene set_parameters(const Scene& base, const std::map<std::string, double>& values) {
  std::vector<std::string> names;
  std::vector<double> x;
  for (const auto& [name, value] : values) names.push_back(name), x.push_back(value);
  return scene_at(base, parameters_named(base, names), x);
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
  const py::object param_tuple =
      py::module_::import("collections")
          .attr("namedtuple")("Param", py::make_tuple("name", "moves_edges", "unit"));
  m.attr("Param") = param_tuple;
  m.def(
      "params",
      [param_tuple](const Scene& s) {
        py::list out;
        for (const auto& p : list_parameters(s))
          out.append(param_tuple(p.name, p.moves_discontinuity, p.unit));
        return out;
      },
      py::arg("scene"),
      "The scene's parameters, as 'visgrad params' lists them.\n\n"
      "Returns: a list of Param(name, moves_edges, unit) named tuples: the parameter's name (for params=),\n"
      "whether it moves a visibility discontinuity, and its unit.");
  m.def(
      "estimators",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& e : estimator_registry()) out.emplace_back(e->name(), e->description());
        return out;
      },
      "[(name, description), ...], as 'visgrad estimators'");
  const std::string options_keys = options_doc();
  m.def(
      "render", &render, py::arg("scene"), py::arg("estimator") = py::none(),
      py::arg("params") = std::vector<std::string>{}, py::arg("spp") = py::none(),
      py::arg("size") = py::none(), py::arg("seed") = 0, py::arg("threads") = 0,
      py::arg("options") = py::dict(), py::arg("progress") = false,
      ("Renders the primal image and one gradient image per parameter, as 'visgrad render' (the same\n"
       "arrays as its EXRs). The GIL is released while it renders; Ctrl-C raises KeyboardInterrupt.\n\n"
       "Parameters:\n"
       "  scene: a Scene (load_scene)\n"
       "  estimator: a name from estimators(); default naive with params, none without\n"
       "  params: parameter names or shell-style globs (params(scene) lists them)\n"
       "  spp: samples per pixel, 1–1048576 (default the scene's render.spp)\n"
       "  size: (width, height), each 1–8192 (default the scene's camera.size)\n"
       "  seed: random seed; threads: 0 for all cores; progress: a progress line on stderr\n"
       "  options: a dict of estimator options, the command line's without '--' and with '_' for '-':\n" +
       options_keys +
       "\nReturns: a RenderResult: primal (float32 H×W×3), gradients {param: float32 H×W×3}, time_s, rays,\n"
       "nonfinite, nonfinite_per_param.\n\n"
       "Raises: RuntimeError with the command line's message (unknown parameter or estimator, bad size),\n"
       "ValueError for an unknown option key or a value out of its range, visgrad.Unsupported when the\n"
       "estimator refuses the scene.")
          .c_str());
  m.def(
      "compare", &compare, py::arg("scene"), py::arg("params"), py::arg("estimators"),
      py::arg("spp") = py::none(), py::arg("runs") = 1, py::arg("reference_spp") = 1024,
      py::arg("reference") = py::none(), py::arg("reference_richardson") = false,
      py::arg("reference_error") = true, py::arg("size") = py::none(), py::arg("seed") = 0,
      py::arg("threads") = 0, py::arg("fd_eps") = py::none(), py::arg("options") = py::dict(),
      py::arg("cache") = py::none(), py::arg("record_refusals") = false, py::arg("progress") = false,
      "Errors of estimators against an fd reference, as 'visgrad compare --json'.\n\n"
      "Parameters:\n"
      "  scene, params, estimators: a Scene, parameter names or globs, estimator names\n"
      "  spp, size, seed, threads, options, progress: as render(); runs: runs per estimator (seeds seed,\n"
      "    seed + 1, ...)\n"
      "  reference_spp: the fd reference's samples per pixel; reference: an EXR file to use instead (one\n"
      "    parameter); reference_richardson: the Richardson extrapolation of steps fd_eps and fd_eps / 2;\n"
      "    reference_error: also render a second reference and report the two's MAE_rel\n"
      "  fd_eps: the fd step of the estimator fd and of the references (default 1e-3)\n"
      "  cache: a folder to cache references in (default None: no cache)\n"
      "  record_refusals: an estimator that refuses the scene becomes a result with runs 0\n\n"
      "Returns: the dict 'visgrad compare --json' prints: scene, params, size, reference(s) and one result\n"
      "per (estimator, parameter) with mae_rel, bias_rel, std_rel, max_rel, proj, time_s, nonfinite.\n\n"
      "Raises: as render().");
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
  m.def(
      "backward", &backward, py::arg("scene"), py::arg("adjoint"), py::arg("estimator") = "naive",
      py::arg("params") = std::vector<std::string>{}, py::arg("spp") = py::none(),
      py::arg("size") = py::none(), py::arg("seed") = 0, py::arg("threads") = 0,
      py::arg("options") = py::dict(), py::arg("progress") = false,
      "The gradient of one loss for every parameter from one adjoint pass, as 'visgrad render --adjoint'.\n\n"
      "Parameters:\n"
      "  scene: a Scene; adjoint: dL/dI, an (H, W, 3) array of the image's size\n"
      "  estimator: naive, reparam, edge, hybrid or fd (fd: two renders per parameter)\n"
      "  params: parameter names or shell-style globs; spp, size, seed, threads, options, progress: as\n"
      "    render()\n\n"
      "Returns: (names, g): the parameters' names in request order and a float64 array of K,\n"
      "g[k] = sum over pixels and channels of adjoint * d(image)/d(theta_k).\n\n"
      "Raises: as render(), and RuntimeError for an adjoint of the wrong size or with non-finite values.");
  m.def(
      "find_params",
      [](const Scene& s, const std::vector<std::string>& names) {
        std::vector<std::string> out;
        for (const Parameter& p : parameters_named(s, names)) out.push_back(p.name);
        return out;
      },
      py::arg("scene"), py::arg("params"),
      "The parameter names that names and shell-style globs select, in the order a request takes them.");
  m.def("_primal64", &primal64, py::arg("scene"), py::arg("spp") = py::none(), py::arg("seed") = 0,
        py::arg("threads") = 0, "The path tracer's image in float64 (for visgrad.torch).");
  {
    py::module_ torch_module =
        m.def_submodule("torch", "visgrad.torch: scene parameters as a PyTorch tensor");
    py::module_::import("sys").attr("modules")["visgrad.torch"] = torch_module;
    torch_module.attr("__builtins__") = py::module_::import("builtins");
    torch_module.attr("_visgrad") = m;
    py::exec(kTorchModule, torch_module.attr("__dict__"));
  }
  m.def("set_parameters", &set_parameters, py::arg("scene"), py::arg("values"),
        "The scene with each named parameter moved to its value (offsets from θ₀), as optimize evaluates an "
        "iterate: {'occluder.translate.x': 0.1}.");
}
