// The machine's limit: raw Embree 3 ray throughput (rtcIntersect1, rtcOccluded1, rtcIntersect4 / 8 / 16
// packets) on the benchmark scenes' own BVHs, 1 and 2 threads, for coherent camera rays and incoherent bounce
// rays, and for the very rays one primal render casts (replay/*). The path tracer's rays/s
// (bench_render.cpp's tracing/*) is measured against these numbers.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "bench_common.h"
#include "core/rng.h"
#include "estimators/reparam/reparam.h"
#include "render/camera.h"
#include "render/render_image.h"
#include "scene/accel.h"
#include "scene/scene_loader.h"

namespace {

constexpr int kRays = 1 << 16;

struct RaySet {
  std::vector<float> o, d;  // xyz per ray
};

struct BenchScene {
  vg::Scene scene;
  std::unique_ptr<vg::Accel> accel;
  RaySet camera, bounce;
};

// Camera rays through uniformly random film positions; bounce rays from their hits in uniform directions.
BenchScene& bench_scene(const std::string& name) {
  static std::map<std::string, std::unique_ptr<BenchScene>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  slot = std::make_unique<BenchScene>();
  BenchScene& b = *slot;
  b.scene = vg::bench::load_bench_scene(name);
  b.accel = std::make_unique<vg::Accel>(b.scene);
  const vg::CameraState<double> cam = vg::camera_basis(b.scene.camera);
  vg::SampleRng rng(7, 0, 0, vg::Stream::kPath);
  for (int i = 0; b.camera.o.size() < 3 * size_t(kRays); ++i) {
    const double fx = 64 * rng.get(4 * i), fy = 64 * rng.get(4 * i + 1);
    const vg::Vec3d d = vg::camera_direction(cam, b.scene.camera, fx, fy);
    b.camera.o.insert(b.camera.o.end(), {float(cam.origin.x), float(cam.origin.y), float(cam.origin.z)});
    b.camera.d.insert(b.camera.d.end(), {float(d.x), float(d.y), float(d.z)});
    const vg::RayHit h = b.accel->intersect(cam.origin, d);
    const vg::Vec3d p = h.hit() ? cam.origin + d * (h.t * 0.999) : cam.origin + d;
    const double z = 2 * rng.get(4 * i + 2) - 1, phi = 2 * M_PI * rng.get(4 * i + 3),
                 r = std::sqrt(1 - z * z);
    b.bounce.o.insert(b.bounce.o.end(), {float(p.x), float(p.y), float(p.z)});
    b.bounce.d.insert(b.bounce.d.end(), {float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)});
  }
  return b;
}

enum class Query { kIntersect1, kOccluded1, kIntersect4, kIntersect8, kIntersect16 };

// Packets of W rays: rtcIntersect4 / 8 / 16 (Embree runs the wider ones on 8- and 16-lane units where the
// CPU has them, else as several narrower packets).
template <int W, class RayHitW, class Fn>
void cast_packets(RTCScene scene, const RaySet& rays, int begin, int end, Fn intersect) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (int i = begin; i + W <= end; i += W) {
    alignas(64) RayHitW rh;
    alignas(64) int valid[W];
    for (int k = 0; k < W; ++k) {
      const int j = 3 * (i + k);
      valid[k] = -1;
      rh.ray.org_x[k] = rays.o[j], rh.ray.org_y[k] = rays.o[j + 1], rh.ray.org_z[k] = rays.o[j + 2];
      rh.ray.dir_x[k] = rays.d[j], rh.ray.dir_y[k] = rays.d[j + 1], rh.ray.dir_z[k] = rays.d[j + 2];
      rh.ray.tnear[k] = 1e-4f, rh.ray.tfar[k] = 1e30f, rh.ray.mask[k] = ~0u, rh.ray.flags[k] = 0;
      rh.ray.time[k] = 0, rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    }
    intersect(valid, scene, &ctx, &rh);
    benchmark::DoNotOptimize(rh.hit.geomID[0]);
  }
}

void cast(RTCScene scene, const RaySet& rays, int begin, int end, Query q) {
  if (q == Query::kIntersect4) return cast_packets<4, RTCRayHit4>(scene, rays, begin, end, rtcIntersect4);
  if (q == Query::kIntersect8) return cast_packets<8, RTCRayHit8>(scene, rays, begin, end, rtcIntersect8);
  if (q == Query::kIntersect16) return cast_packets<16, RTCRayHit16>(scene, rays, begin, end, rtcIntersect16);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (int i = begin; i < end; ++i) {
    const int j = 3 * i;
    RTCRayHit rh;
    rh.ray.org_x = rays.o[j], rh.ray.org_y = rays.o[j + 1], rh.ray.org_z = rays.o[j + 2];
    rh.ray.dir_x = rays.d[j], rh.ray.dir_y = rays.d[j + 1], rh.ray.dir_z = rays.d[j + 2];
    rh.ray.tnear = 1e-4f, rh.ray.tfar = 1e30f, rh.ray.mask = ~0u, rh.ray.flags = 0, rh.ray.time = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    if (q == Query::kOccluded1)
      rtcOccluded1(scene, &ctx, &rh.ray);
    else
      rtcIntersect1(scene, &ctx, &rh);
    benchmark::DoNotOptimize(rh.ray.tfar);
  }
}

void raw(benchmark::State& state, const char* scene_name, bool bounce, Query q) {
  BenchScene& b = bench_scene(scene_name);
  const RaySet& rays = bounce ? b.bounce : b.camera;
  tbb::task_arena arena(int(state.range(0)));
  for (auto _ : state)
    arena.execute([&] {
      tbb::parallel_for(0, kRays / 1024, [&](int chunk) {
        cast(b.accel->embree_scene(), rays, chunk * 1024, (chunk + 1) * 1024, q);
      });
    });
  state.counters["rays_per_s"] =
      benchmark::Counter(double(state.iterations()) * kRays, benchmark::Counter::kIsRate);
}

#define RAW(tag, scene, bounce, query) ONE_AND_TWO_THREADS(raw, tag, scene, bounce, query)

RAW(shadow_camera_intersect1, "shadow.json", false, Query::kIntersect1);
RAW(shadow_bounce_intersect1, "shadow.json", true, Query::kIntersect1);
RAW(shadow_bounce_occluded1, "shadow.json", true, Query::kOccluded1);
RAW(shadow_bounce_intersect4, "shadow.json", true, Query::kIntersect4);
RAW(shadow_bounce_intersect8, "shadow.json", true, Query::kIntersect8);
RAW(shadow_bounce_intersect16, "shadow.json", true, Query::kIntersect16);
RAW(shadow_camera_intersect4, "shadow.json", false, Query::kIntersect4);
RAW(shadow_camera_intersect8, "shadow.json", false, Query::kIntersect8);
RAW(glossy_bounce_intersect1, "fig3_glossy.json", true, Query::kIntersect1);
RAW(teapot1m_camera_intersect1, "fig10_teapot_1m.json", false, Query::kIntersect1);
RAW(teapot1m_bounce_intersect1, "fig10_teapot_1m.json", true, Query::kIntersect1);
RAW(teapot1m_bounce_intersect4, "fig10_teapot_1m.json", true, Query::kIntersect4);

// The rays of one render (64×64, 4 spp, seed 0, one thread, as bench_render.cpp renders it), in the calls
// the tracer made: closest-hit or occlusion, 1–4 rays each. `param` empty: the primal path tracer (what
// tracing/* times); otherwise reparam's renderer differentiating param (render/*_reparam).
const vg::RayLog& recorded_rays(const std::string& name, const std::string& param) {
  static std::map<std::string, std::unique_ptr<vg::RayLog>> cache;
  auto& slot = cache[name + "|" + param];
  if (slot) return *slot;
  slot = std::make_unique<vg::RayLog>();
  BenchScene& b = bench_scene(name);
  vg::TileOptions one_thread;
  one_thread.threads = 1;  // the calls in the order one thread makes them
  uint64_t traced = 0;
  b.accel->log_rays_into(slot.get());
  if (param.empty()) {
    traced = vg::render_image(b.scene, vg::lift<double>(b.scene), *b.accel, 4, 0, one_thread).stats.rays;
  } else {
    const vg::Parameter p = vg::find_parameter(b.scene, param);
    vg::EstimateRequest req;
    req.scene = &b.scene, req.params = {p}, req.spp = 4, req.tiles = one_thread;
    traced = vg::run_reparam(req, req.options.reparam, b.accel.get()).rays;
  }
  b.accel->log_rays_into(nullptr);
  if (slot->ray_count() != traced) throw std::logic_error("replay: the log does not hold the render's rays");
  return *slot;
}

// Replays calls [begin, end) of a log: every ray on its own (rtcIntersect1 / rtcOccluded1), or in the calls
// the path tracer made (Accel::intersect / occluded on arrays: rtcIntersect4 / rtcOccluded4 from two rays).
void replay_calls(const vg::Accel& accel, const vg::RayLog& log, size_t begin, size_t end, bool single) {
  vg::RayHit hits[4];
  bool occluded[4];
  for (size_t i = begin; i < end; ++i) {
    const vg::RayLog::Call& c = log.calls[i];
    if (!single) {
      if (c.occluded)
        accel.occluded(c.rays, c.count, occluded);
      else
        accel.intersect(c.rays, c.count, hits);
    } else {
      for (int k = 0; k < c.count; ++k) {
        const vg::Ray& r = c.rays[k];
        if (c.occluded)
          occluded[k] = accel.occluded(r.o, r.d, r.tmin, r.tmax);
        else
          hits[k] = accel.intersect(r.o, r.d, r.tmin, r.tmax);
      }
    }
    benchmark::DoNotOptimize(hits);
    benchmark::DoNotOptimize(occluded);
  }
}

// Embree alone on the rays tracing/<scene>_primal (or render/<scene>_reparam) casts: this one's rays/s over
// the renderer's, both in one run, is the renderer's share of the raw limit for the same rays.
void replay(benchmark::State& state, const char* scene_name, const char* param, bool single) {
  const vg::RayLog& log = recorded_rays(scene_name, param);
  const vg::Accel& accel = *bench_scene(scene_name).accel;
  const uint64_t rays = log.ray_count();
  tbb::task_arena arena(int(state.range(0)));
  constexpr size_t kChunk = 256;
  const size_t chunks = (log.calls.size() + kChunk - 1) / kChunk;
  for (auto _ : state)
    arena.execute([&] {
      tbb::parallel_for(size_t(0), chunks, [&](size_t i) {
        replay_calls(accel, log, i * kChunk, std::min(log.calls.size(), (i + 1) * kChunk), single);
      });
    });
  state.counters["rays_per_s"] =
      benchmark::Counter(double(state.iterations()) * double(rays), benchmark::Counter::kIsRate);
}

#define REPLAY(tag, scene, param, single) ONE_AND_TWO_THREADS(replay, tag, scene, param, single)

REPLAY(shadow_primal_single, "shadow.json", "", true);
REPLAY(shadow_primal_as_traced, "shadow.json", "", false);
REPLAY(glossy_primal_single, "fig3_glossy.json", "", true);
REPLAY(glossy_primal_as_traced, "fig3_glossy.json", "", false);
REPLAY(teapot1m_primal_single, "fig10_teapot_1m.json", "", true);
REPLAY(teapot1m_primal_as_traced, "fig10_teapot_1m.json", "", false);
// reparam's own rays: the floor Embree alone puts under render/shadow_reparam, against render/shadow_naive.
REPLAY(shadow_reparam_as_traced, "shadow.json", "occluder.translate.x", false);
REPLAY(glossy_reparam_as_traced, "fig3_glossy.json", "object.translate.x", false);
// The paper's timing scene (bench_paper_timing.cpp): Embree alone on its primal and reparam rays.
REPLAY(fig6gi_primal_single, "fig6_shadow_gi.json", "", true);
REPLAY(fig6gi_primal_as_traced, "fig6_shadow_gi.json", "", false);
REPLAY(fig6gi_reparam_as_traced, "fig6_shadow_gi.json", "object.translate.x", false);

}  // namespace
