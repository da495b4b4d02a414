// Google Benchmark targets: every estimator (and the variants whose cost matters: reparam without control
// variates or convolution, edge with only one boundary pass) on the benchmark scenes at 64×64, 4 spp, 1 and
// 2 threads, with the rays each traced per second (compare with bench_embree.cpp's raw throughput).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <functional>
#include <map>

#include "bench_common.h"
#include "estimators/estimator.h"
#include "render/render_image.h"
#include "scene/scene_loader.h"

namespace {

using Tweak = std::function<void(vg::EstimatorOptions&)>;

const vg::Scene& bench_scene(const std::string& name) {
  static std::map<std::string, vg::Scene> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  return cache.emplace(name, vg::bench::load_bench_scene(name)).first->second;
}

// CPU time of every thread of the process (user + system), in seconds.
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto sec = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

// "cores_busy": the process's CPU time over the wall time of the timing loop, i.e. how many cores the run
// kept busy on average (2.0: both, all the time). It tells a scheduling loss (serial set-up, idle workers:
// cores_busy well under 2) from a machine that gives a second thread less than a whole core (cores_busy
// near 2, speedup still short of it); TBB workers that spin briefly before sleeping count as busy.
class CoresBusy {
 public:
  CoresBusy() : cpu_(process_cpu_seconds()), wall_(std::chrono::steady_clock::now()) {}
  void report(benchmark::State& state) const {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count();
    state.counters["cores_busy"] = (process_cpu_seconds() - cpu_) / wall;
  }

 private:
  double cpu_;
  std::chrono::steady_clock::time_point wall_;
};

// One request for the parameters `params` names (a --param list: names or globs).
void render(benchmark::State& state, const char* scene_name, const char* params, const char* estimator,
            Tweak tweak) {
  const vg::Scene& scene = bench_scene(scene_name);
  const vg::Estimator& est = vg::find_estimator(estimator);
  vg::EstimateRequest req;
  req.scene = &scene;
  if (est.differentiates()) req.params = vg::find_parameters(scene, params);
  state.counters["params"] = double(req.params.size());
  req.spp = 4;
  req.tiles.threads = int(state.range(0));
  if (tweak) tweak(req.options);
  uint64_t rays = 0;
  const CoresBusy busy;
  for (auto _ : state) {
    vg::Estimate e = vg::run_estimator(est, req);
    rays += e.rays;
    benchmark::DoNotOptimize(e.primal.values().data());
  }
  busy.report(state);
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_sample"] = double(rays) / double(state.iterations()) / (64.0 * 64 * req.spp);
}

// The primal path tracer alone, with the scene's state and BVH built once outside the timing loop (as
// bench_embree.cpp's raw casts are): its rays/s is what the ≥ 50 %-of-raw target compares. render/*_primal
// times the whole estimator call, BVH build and image set-up included.
void tracing(benchmark::State& state, const char* scene_name) {
  const vg::Scene& scene = bench_scene(scene_name);
  const vg::SceneState<double> scene_state = vg::lift<double>(scene);
  const vg::Accel accel(scene);
  vg::TileOptions tiles;
  tiles.threads = int(state.range(0));
  uint64_t rays = 0;
  const CoresBusy busy;
  for (auto _ : state) {
    vg::RenderOutput out = vg::render_image(scene, scene_state, accel, 4, 0, tiles);
    rays += out.stats.rays;
    benchmark::DoNotOptimize(out.primal.values().data());
  }
  busy.report(state);
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

// The fixed cost every render pays before its tiles start: the Embree BVH of the scene at θ₀.
void accel_build(benchmark::State& state, const char* scene_name) {
  const vg::Scene& scene = bench_scene(scene_name);
  tbb::task_arena arena(int(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] {
      vg::Accel accel(scene);
      benchmark::DoNotOptimize(&accel);
    });
  }
}

ONE_AND_TWO_THREADS(tracing, shadow_primal, "shadow.json");
ONE_AND_TWO_THREADS(tracing, glossy_primal, "fig3_glossy.json");
ONE_AND_TWO_THREADS(tracing, teapot1m_primal, "fig10_teapot_1m.json");
ONE_AND_TWO_THREADS(accel_build, shadow, "shadow.json");
ONE_AND_TWO_THREADS(accel_build, glossy, "fig3_glossy.json");
ONE_AND_TWO_THREADS(accel_build, teapot1m, "fig10_teapot_1m.json");

const Tweak none;
const Tweak no_cv = [](vg::EstimatorOptions& o) { o.reparam.control_variates = false; };
const Tweak no_convolution = [](vg::EstimatorOptions& o) { o.reparam.convolution = false; };
const Tweak emitter_convolution = [](vg::EstimatorOptions& o) { o.reparam.emitter_convolution = true; };
const Tweak primary_only = [](vg::EstimatorOptions& o) { o.edge.secondary = false; };
const Tweak secondary_only = [](vg::EstimatorOptions& o) { o.edge.primary = false; };

#define RENDER(tag, scene, param, estimator, tweak) \
  ONE_AND_TWO_THREADS(render, tag, scene, param, estimator, tweak)

RENDER(shadow_primal, "shadow.json", "occluder.translate.x", "none", none);
RENDER(shadow_naive, "shadow.json", "occluder.translate.x", "naive", none);
RENDER(shadow_fd, "shadow.json", "occluder.translate.x", "fd", none);
RENDER(shadow_reparam, "shadow.json", "occluder.translate.x", "reparam", none);
RENDER(shadow_reparam_no_cv, "shadow.json", "occluder.translate.x", "reparam", no_cv);
RENDER(shadow_reparam_no_convolution, "shadow.json", "occluder.translate.x", "reparam", no_convolution);
RENDER(shadow_reparam_emitter_convolution, "shadow.json", "occluder.translate.x", "reparam",
       emitter_convolution);
RENDER(shadow_edge, "shadow.json", "occluder.translate.x", "edge", none);
RENDER(shadow_edge_primary, "shadow.json", "occluder.translate.x", "edge", primary_only);
RENDER(shadow_edge_secondary, "shadow.json", "occluder.translate.x", "edge", secondary_only);
RENDER(shadow_hybrid, "shadow.json", "occluder.translate.x", "hybrid", none);
RENDER(glossy_primal, "fig3_glossy.json", "object.translate.x", "none", none);
RENDER(glossy_naive, "fig3_glossy.json", "object.translate.x", "naive", none);
RENDER(glossy_reparam, "fig3_glossy.json", "object.translate.x", "reparam", none);
RENDER(glossy_edge, "fig3_glossy.json", "object.translate.x", "edge", none);
RENDER(teapot1m_primal, "fig10_teapot_1m.json", "teapot.translate.x", "none", none);
RENDER(teapot1m_naive, "fig10_teapot_1m.json", "teapot.translate.x", "naive", none);
RENDER(teapot1m_reparam, "fig10_teapot_1m.json", "teapot.translate.x", "reparam", none);

// Many parameters in one request (results/README.md § many parameters): K = 1, 4, 16 displacement controls of
// many_params.json's sphere (one pass each, 1, 4 and 16 derivatives wide), and fig3_sharp's 21 pose
// parameters (two 16-wide passes) against one of them.
#define MANY(tag, scene, params)                         \
  RENDER(tag##_naive, scene, params, "naive", none);     \
  RENDER(tag##_reparam, scene, params, "reparam", none); \
  RENDER(tag##_edge, scene, params, "edge", none);       \
  RENDER(tag##_hybrid, scene, params, "hybrid", none);   \
  RENDER(tag##_fd, scene, params, "fd", none)
MANY(displace_k1, "many_params.json", "object.displace.4.7");
MANY(displace_k4, "many_params.json", "object.displace.[4-7].7");
MANY(displace_k16, "many_params.json", "object.displace.*.7");
MANY(pose_k1, "fig3_sharp.json", "object.translate.x");
MANY(pose_k21, "fig3_sharp.json", "[!c]*.translate.?,*.rotate.?,*.scale");

}  // namespace

BENCHMARK_MAIN();
