#pragma once
// Embree 3 acceleration structure (float, robust build). It only answers "which triangle, roughly where";
// the hit is then recomputed in the scalar type T by reintersect() (docs/design.md § The scalar type).
#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core/vec3.h"
#include "scene/scene.h"

namespace vg {

struct RayHit {
  int mesh = -1, triangle = -1;
  double t = 0;
  double b1 = 0, b2 = 0;  ///< barycentrics of vertices 1 and 2 (Embree's u, v)
  bool hit() const { return mesh >= 0; }
};

/// A ray o + t d, t in (tmin, tmax).
struct Ray {
  Vec3d o, d;
  double tmin = 0, tmax = 1e30;
};

/// The queries an Accel answered, call by call (bench_embree.cpp replays a render's own rays through Embree
/// alone: the raw limit for exactly the rays the path tracer casts).
struct RayLog {
  struct Call {
    bool occluded;
    int count;  ///< 1 … 4 rays
    Ray rays[4];
  };
  std::vector<Call> calls;
  std::mutex mutex;
  void add(bool occluded, const Ray* rays, int count);
  /// The rays of every call.
  uint64_t ray_count() const;
};

class Accel {
 public:
  /// Builds over the meshes of scene with vertex positions `positions` (per mesh; the θ₀ positions or an fd
  /// state's).
  Accel(const Scene& scene, const std::vector<std::vector<Vec3d>>& positions);
  /// Builds over the meshes of scene at θ₀ (their own positions, without a copy).
  explicit Accel(const Scene& scene);
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  /// Closest hit along o + t d, t in (tmin, tmax).
  RayHit intersect(const Vec3d& o, const Vec3d& d, double tmin = 0, double tmax = 1e30) const;
  /// Closest hits of rays[0 … count) (count ≤ 4) as one Embree packet (rtcIntersect4): the auxiliary rays
  /// of one integral leave one point in nearby directions, and cost less together than one by one.
  void intersect4(const Ray* rays, int count, RayHit* out) const;
  /// True if anything is hit along o + t d with t in (tmin, tmax).
  bool occluded(const Vec3d& o, const Vec3d& d, double tmin, double tmax) const;
  /// occluded() of rays[0 … count) (count ≤ 4) as one Embree packet (rtcOccluded4).
  void occluded4(const Ray* rays, int count, bool* out) const;

  /// Closest hits (or occlusion) of rays[0 … count), count ≤ 4: one packet where that is cheaper than
  /// single rays (kMinPacket or more rays), single rays otherwise.
  void intersect(const Ray* rays, int count, RayHit* out) const;
  void occluded(const Ray* rays, int count, bool* out) const;
  /// One rtcIntersect4 of four rays costs what 2.7–3.3 rtcIntersect1 calls do (bench_embree.cpp); the path
  /// tracer's paths were as fast or faster with packets from two rays up as from three (bench/compare.py).
  static constexpr int kMinPacket = 2;
  /// The Embree scene itself, for the benchmark of raw ray throughput (bench/bench_embree.cpp).
  RTCScene embree_scene() const { return scene_; }
  /// Every later query through intersect() and occluded() is appended to log (nullptr: no more; the
  /// packet calls intersect4 / occluded4 are not logged). Set it while no render uses this Accel; renders
  /// on any number of threads may then append. For measurements: a log costs a lock per call.
  void log_rays_into(RayLog* log) { log_ = log; }

 private:
  /// The builder both constructors share: positions_of(m) is mesh m's vertex array.
  template <class PositionsOf>
  Accel(const Scene& scene, const PositionsOf& positions_of);

  RayHit intersect_one(const Ray& r) const;
  bool occluded_one(const Ray& r) const;

  RTCScene scene_ = nullptr;
  RayLog* log_ = nullptr;
};

}  // namespace vg
