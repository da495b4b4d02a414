// Google Benchmark targets: every estimator on the default scene at 64×64, 4 spp, 1 and 2 threads.
#include <benchmark/benchmark.h>

#include "estimators/estimator.h"
#include "scene/scene_loader.h"

namespace {

void render_shadow(benchmark::State& state, const char* estimator) {
  vg::Scene scene = vg::load_scene(VISGRAD_SOURCE_DIR "/experiments/scenes/shadow.json");
  scene.camera.width = scene.camera.height = 64;
  const vg::Parameter param = vg::find_parameter(scene, "occluder.translate.x");
  const vg::Estimator& est = vg::find_estimator(estimator);
  vg::EstimateRequest req;
  req.scene = &scene;
  req.param = est.differentiates() ? &param : nullptr;
  req.spp = 4;
  req.tiles.threads = int(state.range(0));
  uint64_t rays = 0;
  for (auto _ : state) {
    vg::Estimate e = vg::run_estimator(est, req);
    rays += e.rays;
    benchmark::DoNotOptimize(e.primal.values().data());
  }
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(render_shadow, primal, "none")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(render_shadow, naive, "naive")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(render_shadow, fd, "fd")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(render_shadow, reparam, "reparam")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(render_shadow, edge, "edge")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
