// The Python module `visgrad`: scenes, parameters, estimators, renders and comparisons as numpy arrays and
// dicts, through the library the command line uses (options through the same option table, so the same
// values are accepted and refused with the same messages).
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

#include "experiment/compare_run.h"
#include "optimize/scene_at.h"
#include "python/module_support.h"
#include "scene/scene_loader.h"

namespace vg::python {

void add_adjoint_functions(py::module_& m);  // adjoint_functions.cpp

namespace {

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
  add_adjoint_functions(m);
  m.def("set_parameters", &set_parameters, py::arg("scene"), py::arg("values"),
        "The scene with each named parameter moved to its value (offsets from θ₀), as optimize evaluates an "
        "iterate: {'occluder.translate.x': 0.1}.");
}
