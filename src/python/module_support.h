#pragma once
// What the Python module's functions share (src/python/): Ctrl-C while rendering without the GIL, the
// settings a call's keyword arguments and options dict give (through the library's option table), numpy
// arrays, and parameter lists.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <csignal>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/number_text.h"
#include "core/parallel_tiles.h"
#include "estimators/estimator.h"
#include "estimators/option_table.h"
#include "scene/scene.h"

namespace vg::python {

namespace py = pybind11;

// ---- Ctrl-C -----------------------------------------------------------------------------------------------
// While a render runs without the GIL, Python's own SIGINT handler only sets a flag that nobody reads until
// the render returns. While any render runs, a handler of ours asks every tile loop to stop instead (one flag
// for the process: a Ctrl-C stops all renders of all threads, each raising KeyboardInterrupt); the first
// render to start installs it and the last to finish puts Python's back, so concurrent calls from several
// Python threads neither lose the handler nor clear each other's Ctrl-C.
inline void on_sigint(int) { request_cancel(true); }

inline std::mutex g_sigint_mutex;
inline int g_renders = 0;
inline struct sigaction g_python_handler {};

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
inline std::string option_keys() {
  std::string keys = "fd_eps";
  for (const OptionSpec& spec : estimator_options_table()) keys += ", " + spec.key();
  return keys;
}

// The option keys as the docstrings list them, one per line.
inline std::string options_doc() {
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

inline Settings settings_of(const Scene& scene, const py::dict& options, std::optional<int> spp, int threads,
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

inline EstimateRequest request_of(const Scene& scene, const std::vector<Parameter>& params,
                                  const Settings& settings, uint64_t seed) {
  EstimateRequest req;
  req.scene = &scene;
  req.params = params;
  req.spp = settings.spp;
  req.seed = seed;
  req.tiles = settings.tiles;
  req.options = settings.options;
  return req;
}

inline Scene sized(const Scene& scene, const std::optional<std::pair<int, int>>& size) {
  Scene s = scene;
  if (size) apply_size(s, std::to_string(size->first) + "x" + std::to_string(size->second));
  return s;
}

// ---- arrays -----------------------------------------------------------------------------------------------
// float32 (H, W, 3), the values the EXRs store.
inline py::array_t<float> to_array(const Image& image) {
  py::array_t<float> a({py::ssize_t(image.height()), py::ssize_t(image.width()), py::ssize_t(3)});
  float* out = a.mutable_data();
  const auto& v = image.values();
  for (size_t i = 0; i < v.size(); ++i) out[i] = float(v[i]);
  return a;
}

inline Image from_array(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 3 || a.shape(2) != 3) throw py::value_error("expected an (H, W, 3) array");
  Image image(int(a.shape(1)), int(a.shape(0)));
  std::copy(a.data(), a.data() + a.size(), image.values().begin());
  return image;
}

inline std::vector<Parameter> parameters_named(const Scene& scene, const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ",") + n;
  return names.empty() ? std::vector<Parameter>{} : find_parameters(scene, list);
}

}  // namespace vg::python
