// The edge hierarchy at growing edge counts: shadow.json with its occluder replaced by a geodesic sphere of
// frequency f (30 f² edges: f = 23, 66, 183, 409 give about 16K, 130K, 1M, 5M). Measures the build, one
// hierarchy descent, and the whole secondary pass per path (its rays included), with the hierarchy and
// (up to 130K edges) with the linear scan it replaces.
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <map>
#include <memory>

#include "core/rng.h"
#include "estimators/edge/edge_tree.h"
#include "estimators/edge/secondary_edges.h"
#include "render/render_image.h"
#include "scene/accel.h"
#include "scene/parameters.h"
#include "scene/scene_loader.h"

namespace {

struct SphereScene {
  vg::Scene scene;
  vg::EdgeSet set;
  std::unique_ptr<vg::EdgeTree> tree;
};

// One scene per frequency, built on first use and kept for the other benchmarks.
SphereScene& sphere_scene(int frequency) {
  static std::map<int, std::unique_ptr<SphereScene>> cache;
  auto& slot = cache[frequency];
  if (!slot) {
    const std::string path = VISGRAD_SOURCE_DIR "/experiments/scenes/shadow.json";
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string coarse = R"("subdivisions": 3)";
    text.replace(text.find(coarse), coarse.size(), R"("frequency": )" + std::to_string(frequency));
    slot = std::make_unique<SphereScene>();
    slot->scene = vg::load_scene_from_text(text, path);
    slot->scene.camera.width = slot->scene.camera.height = 16;
    slot->set = vg::extract_edges(slot->scene);
    slot->tree = std::make_unique<vg::EdgeTree>(slot->scene, slot->set);
  }
  return *slot;
}

void edge_tree_build(benchmark::State& state) {
  SphereScene& s = sphere_scene(int(state.range(0)));
  for (auto _ : state) {
    vg::EdgeTree tree(s.scene, s.set);
    benchmark::DoNotOptimize(tree.node_count());
  }
  state.counters["edges"] = double(s.set.edges.size());
  state.counters["nodes"] = double(s.tree->node_count());
}

// One descent from points spread over the floor under the sphere (where its shadow falls).
void edge_tree_sample(benchmark::State& state) {
  SphereScene& s = sphere_scene(int(state.range(0)));
  const vg::Vec3d up(0, 0, 1);
  uint64_t i = 0, reached = 0;
  for (auto _ : state) {
    const vg::SampleRng rng(7, i, 0, vg::Stream::kSecondaryEdge);
    const vg::Vec3d x(3 * rng.get(0) - 1.5, 3 * rng.get(1) - 1.5, 0);
    const vg::EdgeTree::Pick p = s.tree->sample(x, &up, rng.get(2));
    reached += p.edge >= 0;
    ++i;
  }
  state.counters["edges"] = double(s.set.edges.size());
  state.counters["reached"] = double(reached) / double(i);
  state.SetItemsProcessed(int64_t(i));
}

// The secondary pass at 16×16 and 16 paths per pixel, one thread; items = paths.
void secondary_pass(benchmark::State& state, bool use_tree) {
  SphereScene& s = sphere_scene(int(state.range(0)));
  const vg::Parameter param = vg::find_parameter(s.scene, "occluder.translate.x");
  const vg::SceneState<vg::Dual> dual = vg::scene_state_at<vg::Dual>(s.scene, &param, vg::Dual(0.0, 0));
  const vg::SceneState<double> state0 = vg::lift<double>(s.scene);
  const vg::Accel accel(s.scene);
  vg::TileOptions tiles;
  tiles.threads = 1;
  tiles.progress = false;
  const int spp = 16;
  for (auto _ : state) {
    std::vector<vg::Image> gradient(1, vg::Image(16, 16));
    vg::RenderStats stats;
    vg::add_secondary_boundary(s.scene, s.set, use_tree ? s.tree.get() : nullptr, dual, state0, accel, spp, 1,
                               tiles, std::span<vg::Image>(gradient), stats);
    benchmark::DoNotOptimize(gradient[0].values().data());
  }
  state.counters["edges"] = double(s.set.edges.size());
  state.SetItemsProcessed(int64_t(state.iterations()) * 16 * 16 * spp);
}

}  // namespace

BENCHMARK(edge_tree_build)
    ->Arg(23)
    ->Arg(66)
    ->Arg(183)
    ->Arg(409)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(edge_tree_sample)->Arg(23)->Arg(66)->Arg(183)->Arg(409);
BENCHMARK_CAPTURE(secondary_pass, hierarchy, true)
    ->Arg(23)
    ->Arg(66)
    ->Arg(183)
    ->Arg(409)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(secondary_pass, linear_scan, false)
    ->Arg(23)
    ->Arg(66)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
