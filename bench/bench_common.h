#pragma once
// What the benchmark files share: the benchmark scenes at the benchmarks' size, and registration on 1 and 2
// threads.
#include <benchmark/benchmark.h>

#include <string>

#include "scene/scene_loader.h"

namespace vg::bench {

/// experiments/scenes/<name> at 64×64, the size every render and ray benchmark uses.
inline Scene load_bench_scene(const std::string& name) {
  Scene scene = load_scene(VISGRAD_SOURCE_DIR "/experiments/scenes/" + name);
  scene.camera.width = scene.camera.height = 64;
  return scene;
}

}  // namespace vg::bench

/// fn/tag with fn(state, args...), run on 1 and 2 threads (state.range(0)), in milliseconds of wall time.
#define ONE_AND_TWO_THREADS(fn, tag, ...) \
  BENCHMARK_CAPTURE(fn, tag, __VA_ARGS__)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()
