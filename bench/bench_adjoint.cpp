// The adjoint request against K (results/README.md § adjoint gradients): the gradient of one loss for K
// parameters from one pass, per estimator, beside the one-parameter forward pass and the primal render on the
// same scene and spp (64×64, 4 spp, 2 threads). Scenes: many_params.json with a 256² floor texture (K = 1 …
// 65,536 texels) and with 64 × 64 displacement controls on its sphere (K = 1 … 4,096), and fig3_sharp's 21
// pose parameters. The first K parameters of a kind, in `visgrad params` order, are requested.
#include <benchmark/benchmark.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "bench_common.h"
#include "estimators/estimator.h"
#include "scene/parameters.h"

namespace {

// many_params.json with its floor texture at texels² and its sphere's displacement controls at controls².
const vg::Scene& textured_scene(int texels, int controls) {
  static std::map<std::pair<int, int>, vg::Scene> cache;
  auto it = cache.find({texels, controls});
  if (it != cache.end()) return it->second;
  const std::string path = VISGRAD_SOURCE_DIR "/experiments/scenes/many_params.json";
  std::ifstream in(path);
  nlohmann::json j = nlohmann::json::parse(in);
  j["materials"]["floor_white"]["albedo"]["texture"]["resolution"] = {texels, texels};
  j["objects"]["object"]["shape"]["displace"]["controls"] = {controls, controls};
  j["camera"]["size"] = {64, 64};
  return cache.emplace(std::make_pair(texels, controls), vg::load_scene_from_text(j.dump(), path))
      .first->second;
}

const vg::Scene& sharp_scene() {
  static const vg::Scene scene = vg::bench::load_bench_scene("fig3_sharp.json");
  return scene;
}

// The first k parameters whose names start with prefix.
std::vector<vg::Parameter> first_params(const vg::Scene& scene, const std::string& prefix, size_t k) {
  std::vector<vg::Parameter> out;
  for (const vg::Parameter& p : vg::list_parameters(scene))
    if (p.name.rfind(prefix, 0) == 0 && out.size() < k) out.push_back(p);
  if (out.size() < k) throw std::logic_error("bench_adjoint: not enough parameters named " + prefix);
  return out;
}

vg::Image random_adjoint(const vg::Scene& scene) {
  vg::Image a(scene.camera.width, scene.camera.height);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double& v : a.values()) v = u(rng);
  return a;
}

// mode: "adjoint" (the gradient of ⟨A, I⟩ for every parameter), "forward" (K gradient images), "primal".
void run(benchmark::State& state, const vg::Scene& scene, std::vector<vg::Parameter> params,
         const char* estimator, const char* mode) {
  const std::string m = mode;
  const vg::Estimator& est = vg::find_estimator(m == "primal" ? "none" : estimator);
  const vg::Image adjoint = random_adjoint(scene);
  vg::EstimateRequest req;
  req.scene = &scene;
  if (m != "primal") req.params = std::move(params);
  req.spp = 4;
  req.tiles.threads = 2;
  if (m == "adjoint") req.adjoint = &adjoint;
  for (auto _ : state) {
    vg::Estimate e = vg::run_estimator(est, req);
    benchmark::DoNotOptimize(e.primal.values().data());
  }
  state.counters["params"] = double(req.params.size());
}

void texels(benchmark::State& state, const char* estimator, const char* mode) {
  const vg::Scene& scene = textured_scene(256, 16);
  run(state, scene, first_params(scene, "floor_white.albedo.", size_t(state.range(0))), estimator, mode);
}

void controls(benchmark::State& state, const char* estimator, const char* mode) {
  const vg::Scene& scene = textured_scene(16, 64);
  run(state, scene, first_params(scene, "object.displace.", size_t(state.range(0))), estimator, mode);
}

void pose(benchmark::State& state, const char* estimator, const char* mode) {
  const vg::Scene& scene = sharp_scene();
  std::vector<vg::Parameter> ps = vg::find_parameters(scene, "[!c]*.translate.?,*.rotate.?,*.scale");
  if (state.range(0) == 1) ps.resize(1);
  run(state, scene, ps, estimator, mode);
}

#define KS_TEXELS ->Arg(1)->Arg(16)->Arg(256)->Arg(4096)->Arg(65536)
#define ADJOINT_SWEEP(kind, estimator, ks)                            \
  BENCHMARK_CAPTURE(kind, adjoint_##estimator, #estimator, "adjoint") \
      ->ArgName("K") ks->Unit(benchmark::kMillisecond)                \
      ->UseRealTime();                                                \
  BENCHMARK_CAPTURE(kind, forward_##estimator, #estimator, "forward") \
      ->ArgName("K")                                                  \
      ->Arg(1)                                                        \
      ->Unit(benchmark::kMillisecond)                                 \
      ->UseRealTime()

#define KS_CONTROLS ->Arg(1)->Arg(16)->Arg(256)->Arg(4096)
#define KS_POSE ->Arg(1)->Arg(21)

BENCHMARK_CAPTURE(texels, primal, "none", "primal")
    ->ArgName("K")
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
ADJOINT_SWEEP(texels, naive, KS_TEXELS);
ADJOINT_SWEEP(texels, reparam, KS_TEXELS);
ADJOINT_SWEEP(texels, edge, KS_TEXELS);
ADJOINT_SWEEP(texels, hybrid, KS_TEXELS);
ADJOINT_SWEEP(texels, fd, ->Arg(1)->Arg(16));
BENCHMARK_CAPTURE(controls, primal, "none", "primal")
    ->ArgName("K")
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
ADJOINT_SWEEP(controls, naive, KS_CONTROLS);
ADJOINT_SWEEP(controls, reparam, KS_CONTROLS);
ADJOINT_SWEEP(controls, edge, KS_CONTROLS);
ADJOINT_SWEEP(controls, hybrid, KS_CONTROLS);
BENCHMARK_CAPTURE(pose, primal, "none", "primal")
    ->ArgName("K")
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
ADJOINT_SWEEP(pose, naive, KS_POSE);
ADJOINT_SWEEP(pose, reparam, KS_POSE);
ADJOINT_SWEEP(pose, edge, KS_POSE);
ADJOINT_SWEEP(pose, hybrid, KS_POSE);

}  // namespace
