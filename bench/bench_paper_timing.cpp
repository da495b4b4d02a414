// The paper's own timing (§ 6): the Fig. 6c global-illumination scene at 512×512 with 3 bounces, 10 s for
// reparam at 16 pairs and 12 s for redner at 32 spp on a Titan RTX. paper/* renders it here on 2 threads
// with each estimator at the paper's sample counts, one iteration each (a render takes seconds), beside
// naive at 16 spp in the same run; bench_embree.cpp's replay/fig6gi_* gives Embree's rate on the rays of
// the same scene. Run: build/visgrad_bench --benchmark_filter='paper/|replay/fig6gi'
#include <benchmark/benchmark.h>

#include "estimators/estimator.h"
#include "scene/scene_loader.h"

namespace {

void paper_timing(benchmark::State& state, const char* estimator, int spp) {
  static const vg::Scene scene = [] {
    vg::Scene s = vg::load_scene(VISGRAD_SOURCE_DIR "/experiments/scenes/fig6_shadow_gi.json");
    s.camera.width = s.camera.height = 512;
    return s;
  }();
  vg::EstimateRequest req;
  req.scene = &scene;
  if (vg::find_estimator(estimator).differentiates()) req.params = {vg::find_parameter(scene, "object.translate.x")};
  req.spp = spp;
  req.tiles.threads = 2;
  uint64_t rays = 0;
  for (auto _ : state) {
    const vg::Estimate e = vg::run_estimator(vg::find_estimator(estimator), req);
    rays += e.rays;
    benchmark::DoNotOptimize(e.primal.values().data());
  }
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["spp"] = spp;
}

#define PAPER(tag, estimator, spp)                                                                     \
  BENCHMARK_CAPTURE(paper_timing, tag, estimator, spp)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime()

PAPER(fig6gi_512_naive_16spp, "naive", 16);
PAPER(fig6gi_512_reparam_16pairs, "reparam", 16);
PAPER(fig6gi_512_edge_32spp, "edge", 32);
PAPER(fig6gi_512_hybrid_16pairs, "hybrid", 16);
PAPER(fig6gi_512_primal_16spp, "none", 16);

}  // namespace
