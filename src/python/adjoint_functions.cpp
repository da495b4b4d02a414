// visgrad.backward, the adjoint request, and visgrad.torch, the PyTorch bridge on it (docs/design.md §
// Adjoint gradients).
#include <pybind11/eval.h>
#include <pybind11/stl.h>

#include <algorithm>

#include "python/module_support.h"
#include "render/adjoint.h"

namespace vg::python {

namespace {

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
            ctx.device = values.device
            return torch.from_numpy(primal).to(dtype=values.dtype, device=values.device)

        @staticmethod
        def backward(ctx, grad_output):
            adjoint = grad_output.detach().to(torch.float64).cpu().numpy()
            _, g = _visgrad.backward(ctx.moved, adjoint, params=ctx.names, **ctx.settings)
            return torch.from_numpy(g).to(dtype=grad_output.dtype, device=ctx.device), None, None, None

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

}  // namespace

void add_adjoint_functions(py::module_& m) {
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
}

}  // namespace vg::python
