#include "scene/accel.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

namespace vg {

namespace {

// Embree's far limit for tmax (1e30 and beyond: unbounded).
float embree_tfar(double tmax) { return tmax > 3e38 ? std::numeric_limits<float>::infinity() : float(tmax); }

// Embree asserts that every ray it is given is valid — |origin| and |direction| per component at most its
// FLT_LARGE (1.844e18), tnear ≥ 0, no NaN — and aborts the process otherwise. The scene loader keeps every
// coordinate far inside that (coordinate_bound.h), but a NaN from a degenerate sample or a scene moved far
// by a parameter must not abort a render: such a ray is not cast, and misses (is not occluded).
bool embree_accepts(float ox, float oy, float oz, float dx, float dy, float dz, float tnear, float tfar) {
  constexpr float kLarge = 1.844e18f;
  const auto ok = [](float v) { return std::abs(v) <= kLarge; };
  return ok(ox) && ok(oy) && ok(oz) && ok(dx) && ok(dy) && ok(dz) && tnear >= 0 && !std::isnan(tfar);
}

// One Embree ray from o + t d, t in (tmin, tmax); false if Embree would refuse it (embree_accepts).
bool fill_ray(RTCRay& ray, const Vec3d& o, const Vec3d& d, double tmin, double tmax) {
  ray.org_x = float(o.x), ray.org_y = float(o.y), ray.org_z = float(o.z);
  ray.dir_x = float(d.x), ray.dir_y = float(d.y), ray.dir_z = float(d.z);
  ray.tnear = float(tmin);
  ray.tfar = embree_tfar(tmax);
  ray.mask = 0xffffffffu;
  ray.flags = 0;
  ray.time = 0;
  ray.id = 0;
  return embree_accepts(ray.org_x, ray.org_y, ray.org_z, ray.dir_x, ray.dir_y, ray.dir_z, ray.tnear,
                        ray.tfar);
}

// A packet of rays[0 … count) (count ≤ 4); the unused lanes, and rays Embree would refuse, are invalid
// (the unused ones copies of ray 0).
void fill_packet(RTCRay4& ray, int* valid, const Ray* rays, int count) {
  for (int k = 0; k < 4; ++k) {
    const Ray& r = rays[k < count ? k : 0];
    ray.org_x[k] = float(r.o.x), ray.org_y[k] = float(r.o.y), ray.org_z[k] = float(r.o.z);
    ray.dir_x[k] = float(r.d.x), ray.dir_y[k] = float(r.d.y), ray.dir_z[k] = float(r.d.z);
    ray.tnear[k] = float(r.tmin);
    ray.tfar[k] = embree_tfar(r.tmax);
    ray.mask[k] = 0xffffffffu;
    ray.flags[k] = 0;
    ray.time[k] = 0;
    ray.id[k] = unsigned(k);
    valid[k] = k < count && embree_accepts(ray.org_x[k], ray.org_y[k], ray.org_z[k], ray.dir_x[k],
                                           ray.dir_y[k], ray.dir_z[k], ray.tnear[k], ray.tfar[k])
                   ? -1
                   : 0;
  }
}

RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) throw std::runtime_error("cannot create Embree device");
    return d;
  }();
  return device;
}

}  // namespace

Accel::Accel(const Scene& scene)
    : Accel(
          scene, [&](size_t m) -> const auto& { return scene.meshes[m].positions; }) {}

Accel::Accel(const Scene& scene, const std::vector<std::vector<Vec3d>>& positions)
    : Accel(
          scene, [&](size_t m) -> const auto& { return positions[m]; }) {}

template <class PositionsOf>
Accel::Accel(const Scene& scene, const PositionsOf& positions_of) {
  RTCDevice device = shared_device();
  scene_ = rtcNewScene(device);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    const std::vector<Vec3d>& positions = positions_of(m);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), positions.size()));
    unsigned* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
    // Filled in parallel: for a million-triangle mesh these loops (and their page faults) were serial
    // milliseconds before Embree's parallel build.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, positions.size(), 1 << 14), [&](const auto& r) {
      for (size_t i = r.begin(); i != r.end(); ++i)
        for (int c = 0; c < 3; ++c) vb[3 * i + c] = float(positions[i][c]);
    });
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.triangles.size(), 1 << 14), [&](const auto& r) {
      for (size_t t = r.begin(); t != r.end(); ++t)
        for (int c = 0; c < 3; ++c) ib[3 * t + c] = mesh.triangles[t][c];
    });
    rtcCommitGeometry(geom);
    unsigned id = rtcAttachGeometry(scene_, geom);
    if (id != m) throw std::runtime_error("unexpected Embree geometry id");
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene_);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE)
    throw std::runtime_error("Embree failed to build the scene");
}

Accel::~Accel() {
  if (scene_) rtcReleaseScene(scene_);
}

void RayLog::add(bool occluded, const Ray* rays, int count) {
  if (count == 0) return;  // the path tracer asks with no rays when no path has a shadow ray
  if (count > 4) throw std::logic_error("RayLog: a call of more than four rays");
  Call c{occluded, count, {}};
  std::copy(rays, rays + count, c.rays);
  std::lock_guard<std::mutex> lock(mutex);
  calls.push_back(c);
}

uint64_t RayLog::ray_count() const {
  uint64_t n = 0;
  for (const Call& c : calls) n += uint64_t(c.count);
  return n;
}

RayHit Accel::intersect(const Vec3d& o, const Vec3d& d, double tmin, double tmax) const {
  const Ray r{o, d, tmin, tmax};
  if (log_) [[unlikely]]
    log_->add(false, &r, 1);
  return intersect_one(r);
}

RayHit Accel::intersect_one(const Ray& r) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  RayHit out;
  if (!fill_ray(rh.ray, r.o, r.d, r.tmin, r.tmax)) [[unlikely]]
    return out;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &ctx, &rh);
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
    out.mesh = int(rh.hit.geomID);
    out.triangle = int(rh.hit.primID);
    out.t = rh.ray.tfar;
    out.b1 = rh.hit.u;
    out.b2 = rh.hit.v;
  }
  return out;
}

void Accel::intersect4(const Ray* rays, int count, RayHit* out) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(16) RTCRayHit4 rh;
  alignas(16) int valid[4];
  fill_packet(rh.ray, valid, rays, count);
  for (int k = 0; k < 4; ++k) {
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect4(valid, scene_, &ctx, &rh);
  for (int k = 0; k < count; ++k) {
    out[k] = RayHit{};
    if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
    out[k].mesh = int(rh.hit.geomID[k]);
    out[k].triangle = int(rh.hit.primID[k]);
    out[k].t = rh.ray.tfar[k];
    out[k].b1 = rh.hit.u[k];
    out[k].b2 = rh.hit.v[k];
  }
}

void Accel::occluded4(const Ray* rays, int count, bool* out) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(16) RTCRay4 ray;
  alignas(16) int valid[4];
  fill_packet(ray, valid, rays, count);
  rtcOccluded4(valid, scene_, &ctx, &ray);
  for (int k = 0; k < count; ++k) out[k] = valid[k] && ray.tfar[k] < 0;
}

void Accel::intersect(const Ray* rays, int count, RayHit* out) const {
  if (log_) [[unlikely]]
    log_->add(false, rays, count);
  if (count >= kMinPacket) return intersect4(rays, count, out);
  for (int k = 0; k < count; ++k) out[k] = intersect_one(rays[k]);
}

void Accel::occluded(const Ray* rays, int count, bool* out) const {
  if (log_) [[unlikely]]
    log_->add(true, rays, count);
  if (count >= kMinPacket) return occluded4(rays, count, out);
  for (int k = 0; k < count; ++k) out[k] = occluded_one(rays[k]);
}

bool Accel::occluded(const Vec3d& o, const Vec3d& d, double tmin, double tmax) const {
  const Ray r{o, d, tmin, tmax};
  if (log_) [[unlikely]]
    log_->add(true, &r, 1);
  return occluded_one(r);
}

bool Accel::occluded_one(const Ray& r) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray;
  if (!fill_ray(ray, r.o, r.d, r.tmin, r.tmax)) [[unlikely]]
    return false;
  rtcOccluded1(scene_, &ctx, &ray);
  return ray.tfar < 0;
}

}  // namespace vg
