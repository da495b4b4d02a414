#pragma once
// The path tracer of Loubet et al. 2019: every integral with small angular support (pixel filter, emitter
// solid angle, narrow BSDF lobe) is reparameterized by a rotation that follows the occluder found by
// auxiliary rays (§4.1, §4.3); large-support BSDF integrals are first convolved with a vMF kernel (§4.2, App.
// D); each sample is a pair of correlated paths combined with control variates (§5.3–5.4). Sampling decisions
// are all made at θ₀ (detached); only the rotations and the weights carry derivatives. An integral whose
// inputs carry no derivative and whose auxiliary rays found only meshes the parameter does not move is
// constant in θ: it is evaluated in double (the value the Jet would compute, without its derivative half).
#include <algorithm>
#include <atomic>
#include <boost/container/static_vector.hpp>
#include <optional>
#include <span>

#include "core/rng.h"
#include "estimators/reparam/emitter_kernel.h"
#include "estimators/reparam/hemisphere_correction.h"
#include "estimators/reparam/light_border.h"
#include "estimators/reparam/occluder.h"
#include "estimators/reparam/path_pair.h"
#include "estimators/reparam/reparam_options.h"
#include "estimators/reparam/rotation.h"
#include "render/camera.h"
#include "render/emitters.h"
#include "render/pixel_filter.h"
#include "render/shading.h"
#include "scene/accel.h"

namespace vg {

namespace reparam_dims {
// Dimensions of the per-path stream (Stream::kPair): what the two paths of a pair do not share.
constexpr uint32_t kPixel = 0;  // 2 per auxiliary camera ray
constexpr uint32_t kFirstBounce = 64, kPerBounce = 64;
constexpr uint32_t kLightSamples = 0;  // 4 per light sample
constexpr uint32_t kBsdfSamples = 32;  // 3 per BSDF / vMF sample
constexpr uint32_t kSearchTurn = 56;   // the turn of the emitter convolution's ring of search rays
constexpr uint32_t kLightBorder = 57;  // 3: the light, the border edge, the point along it
inline uint32_t bounce(int depth, uint32_t offset) { return kFirstBounce + depth * kPerBounce + offset; }
}  // namespace reparam_dims

constexpr int kMaxAuxRays = 8;
constexpr int kMaxEmitterSearchRays = 16;

/// Per-integral arrays (the auxiliary rays' hits, light samples): on the stack, as many as any option allows
/// (the CLI bounds both counts). As std::vector they cost a dozen heap allocations per sample, 2–3 % of a
/// reparam render; as small_vector the capacity checks of push_back another 1.4 %.
template <class V>
using Scratch = boost::container::static_vector<V, kMaxAuxRays + kMaxEmitterSearchRays>;
/// A Scratch as a span.
template <class V>
std::span<const V> view(const Scratch<V>& s) {
  return {s.data(), s.size()};
}

template <class T>
class ReparamTracer {
 public:
  /// state0 is the scene at θ₀ in double: detached sampling decisions need no derivatives and are made there.
  ReparamTracer(const Scene& scene, const SceneState<T>& state, const SceneState<double>& state0,
                const Accel& accel, const PixelFilter& filter, const ReparamOptions& options,
                const HemisphereCorrection& correction)
      : scene_(scene),
        state_(state),
        state0_(state0),
        accel_(accel),
        filter_(filter),
        opt_(options),
        correction_(correction),
        moves_(moving_meshes(state)),
        only_geometry_moves_(options.double_where_constant && only_geometry_moves(state)) {
    // Uniform area lights: their outline is a discontinuity of the emitter integral that the rotations do
    // not follow (light_border.h).
    if (opt_.light_border)
      for (size_t i = 0; i < scene.emitters.size(); ++i) {
        const Emitter& e = scene.emitters[i];
        if (e.type != EmitterType::kArea) continue;
        borders_.push_back({int(i), LightBorder(scene, e.mesh)});
      }
    // Emitter integrals are convolved when every emitter is a rectangle (the choice of emitter is then the
    // outer sample's); otherwise they are all left as light samples.
    if (!opt_.emitter_convolution) return;
    for (const Emitter& e : scene.emitters) {
      std::optional<EmitterPlane> plane;
      if (e.is_area()) plane = EmitterPlane::of(scene.meshes[e.mesh], state0.positions[e.mesh]);
      if (!plane) {
        planes_.clear();
        return;
      }
      planes_.push_back(*plane);
    }
  }

  /// One sample of pixel (px, py): a pair of paths sharing the numbers of `shared`, each with its own stream.
  Vec3<T> sample_pixel(int px, int py, uint64_t seed, uint64_t pixel, int sample, uint64_t& rays) const {
    const SampleRng shared(seed, pixel, sample, Stream::kPath);
    PathContributions<T> path[2] = {{scene_.render.max_depth, opt_.aux_rays},
                                    {scene_.render.max_depth, opt_.aux_rays}};
    for (int q = 0; q < 2; ++q) {
      const SampleRng own(seed, pixel, 2 * uint64_t(sample) + q, Stream::kPair);
      trace(px, py, shared, own, path[q], rays);
    }
    return combine_pair(path[0], path[1], opt_.control_variates);
  }

 private:
  // Records a hit of a detached direction as a point attached to the surface (fixed barycentrics, vertices
  // in T), so that it moves with the object as P(θ) must (§4.3), unlike a point sliding along the ray.
  void record(const RayHit& rh, AuxHit<T>& aux) const {
    if (!rh.hit()) return;
    aux.hit = true;
    aux.object = rh.mesh;
    if (moves_[rh.mesh]) {
      surface_position(scene_, state_, rh.mesh, rh.triangle, rh.b1, rh.b2, aux.p, aux.n);
    } else {  // a still mesh: the same point in double, without the Jet arithmetic
      Vec3d p, n;
      surface_position(scene_, state0_, rh.mesh, rh.triangle, rh.b1, rh.b2, p, n);
      aux.p = Vec3<T>(p), aux.n = Vec3<T>(n);
    }
  }

  // The scene in U: the Jet state for U = T, the θ₀ state for double (the same values wherever an integral
  // evaluated in double looks: still meshes, materials, emitters and camera).
  template <class U>
  const SceneState<U>& state_of() const {
    if constexpr (std::is_same_v<U, T>)
      return state_;
    else
      return state0_;
  }

  // No auxiliary ray of the integral met a mesh the parameter moves.
  bool found_only_still(const Scratch<RayHit>& hits) const {
    for (const RayHit& h : hits)
      if (h.hit() && moves_[h.mesh]) return false;
    return true;
  }

  // A shading point (position, normals, outgoing direction) and path weights that carry no derivative: what
  // an integral's evaluation reads besides its auxiliary rays' hits.
  bool constant_vertex(const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Vec3<T>& beta,
                       const T& W) const {
    return only_geometry_moves_ && !has_derivative(hit.p) && !has_derivative(sf.ng) &&
           !has_derivative(sf.ns) && !has_derivative(sf.wo) && !has_derivative(beta) && !has_derivative(W);
  }

  static Scratch<AuxHit<double>> values_of(std::span<const AuxHit<T>> aux) {
    Scratch<AuxHit<double>> out(aux.size());
    for (size_t i = 0; i < aux.size(); ++i)
      out[i] = {aux[i].hit, aux[i].object, value(aux[i].p), value(aux[i].n)};
    return out;
  }

  // One auxiliary ray of an integral, for slot `slot` of its arrays.
  struct AuxRay {
    Ray ray;
    int slot;
  };

  // The auxiliary rays of one integral, all known before any is traced, as packets of four (they leave one
  // point in nearby directions): ray i's hit goes to hits[slot] and, recorded, to aux[slot].
  void trace_aux_rays(const Scratch<AuxRay>& batch, Scratch<AuxHit<T>>& aux, Scratch<RayHit>& hits,
                      uint64_t& rays) const {
    for (size_t i = 0; i < batch.size(); i += 4) {
      const int count = int(std::min<size_t>(4, batch.size() - i));
      Ray packet[4];
      RayHit found[4];
      for (int k = 0; k < count; ++k) packet[k] = batch[i + k].ray;
      accel_.intersect(packet, count, found);  // a packet from Accel::kMinPacket rays up
      rays += count;
      for (int k = 0; k < count; ++k) {
        const int slot = batch[i + k].slot;
        hits[slot] = found[k];
        record(found[k], aux[slot]);
      }
    }
  }

  // The rays that choose the occluder for sample 0: all but sample 0 itself (when there are others). A
  // rotation that depends on where the sample it rotates landed breaks E[∂W/∂θ] = 0, which biases both the
  // estimate and its control variate; the reference implementation likewise kept its own samples apart.
  template <class U>
  static std::span<const AuxHit<U>> others(std::span<const AuxHit<U>> aux) {
    return aux.size() < 2 ? aux : aux.subspan(1);
  }

  template <class U>
  static Rotation<U> follow(const Vec3<U>& x, const OccluderChoice<U>& c) {
    return c.which == OccluderCase::kNone ? Rotation<U>::identity() : rotation_following(x, c.p);
  }

  // Density of the pixel integral over solid angle, up to a constant: normalised filter × film/solid-angle
  // Jacobian (1 / cos³ for a pinhole).
  template <class U>
  U pixel_density(const Vec3<U>& dir, int px, int py) const {
    U fx, fy, c;
    if (!film_position(state_of<U>().camera, scene_.camera, dir, fx, fy, c)) return U(0.0);
    return filter_.eval_normalized(fx - U(px + 0.5), fy - U(py + 0.5)) / (c * c * c);
  }

  // The camera ray dir0 rotated to follow the occluder that `finders` (the other camera rays and the
  // pixel's probes) found, and its weight: Eq. 15 with the filter as kernel, W = density(Rω, θ) /
  // density(ω, θ₀).
  template <class U>
  void rotate_camera_ray(const Vec3<U>& origin, const Vec3d& dir0, std::span<const AuxHit<U>> finders, int px,
                         int py, Vec3<U>& dir, U& W) const {
    // A pixel whose rays and probes all met one plane of one object holds no edge of it: nothing to follow.
    dir = on_one_plane(finders) ? Vec3<U>(dir0)
                                : follow(origin, choose_occluder(origin, finders)).apply(Vec3<U>(dir0));
    const U density0 = pixel_density(Vec3<U>(dir0), px, py);
    W = value(density0) > 0 ? pixel_density(dir, px, py) / detach(density0) : U(1.0);
  }

  void trace(int px, int py, const SampleRng& shared, const SampleRng& own, PathContributions<T>& out,
             uint64_t& rays) const {
    // Pixel integral: n camera rays from the filter's footprint; ray 0 is the path's own (Fig. 5). Without
    // pixel reparameterization only ray 0 is traced.
    const int n = opt_.pixel ? opt_.aux_rays : 1;
    const Vec3<T> origin = state_.camera.origin;
    Scratch<AuxHit<T>> aux(n);
    Scratch<AuxRay> batch;
    Vec3d dir0;
    double fis_weight = 0;
    for (int k = 0; k < n; ++k) {
      // Reparameterized, the camera samples are the pair's own (§5.4); left alone (hybrid), the camera ray
      // is an ordinary sample, which the pair shares like every other one (and as naive and edge draw it).
      // Only ray 0's filter weight is used: the others are drawn without it.
      const double u1 = opt_.pixel ? own.get(reparam_dims::kPixel + 2 * k) : shared.get(dims::kFilterX);
      const double u2 = opt_.pixel ? own.get(reparam_dims::kPixel + 2 * k + 1) : shared.get(dims::kFilterY);
      PixelFilter::Sample fs;
      if (k == 0)
        fs = filter_.sample(u1, u2), fis_weight = fs.weight;
      else
        filter_.sample_offset(u1, u2, fs.dx, fs.dy);
      const Vec3d d = camera_direction(state_.camera, scene_.camera, px + 0.5 + fs.dx, py + 0.5 + fs.dy);
      batch.push_back({Ray{value(origin), d}, k});
      if (k == 0) dir0 = d;
    }
    Scratch<RayHit> hits(n);
    trace_aux_rays(batch, aux, hits, rays);
    const RayHit first = hits[0];
    if (!opt_.pixel) {
      path(origin, Vec3<T>(dir0), first, Vec3<T>(T(fis_weight)), T(1.0), shared, own, out, rays);
      return;
    }
    // What chooses the occluder: the other camera rays, and the pixel's fixed probes.
    const PixelProbes& probes = probes_of(px, py, rays);
    const size_t others = n > 1 ? 1 : 0;  // the camera rays but ray 0
    Vec3<T> dir;
    T W;
    if (only_geometry_moves_ && found_only_still(hits) && found_only_still(probes.hits)) {
      // Constant in θ (the camera does not move either): the finders in double, the probes' kept per pixel.
      Scratch<AuxHit<double>> finders0 = values_of(view(aux).subspan(others));
      finders0.insert(finders0.end(), probes.aux0.begin(), probes.aux0.end());
      Vec3d d;
      double w;
      rotate_camera_ray<double>(value(origin), dir0, view(finders0), px, py, d, w);
      dir = Vec3<T>(d), W = T(w);
    } else {
      Scratch<AuxHit<T>> finders(aux.begin() + others, aux.end());
      finders.insert(finders.end(), probes.aux.begin(), probes.aux.end());
      rotate_camera_ray<T>(origin, dir0, view(finders), px, py, dir, W);
    }
    path(origin, dir, first, Vec3<T>(T(fis_weight)), W, shared, own, out, rays);
  }

  // A fixed 4 × 4 grid of camera rays over a pixel's filter footprint, traced once per pixel, that help the
  // other camera rays find what the pixel's kernel holds. The leave-one-out choice sees only n − 1 rays: a
  // silhouette whose side covers a fraction q of the footprint goes unseen with probability (1 − q)^(n−1),
  // and ray 0, if it crossed, then loses the boundary term (shown on a receiver sliding under a still
  // occluder, its border: 16 % of the term lost with the 3 other rays alone). The probes do not depend on any
  // sample, so the rotation still does not depend on the ray it turns.
  static constexpr int kProbesPerSide = 4;
  struct PixelProbes {
    uint64_t tracer = 0;  ///< which tracer filled it (its id_)
    int px = -1, py = -1;
    Scratch<AuxHit<T>> aux;
    Scratch<AuxHit<double>> aux0;  ///< aux's values, for the pixels whose camera rays see nothing move
    Scratch<RayHit> hits;
  };
  const PixelProbes& probes_of(int px, int py, uint64_t& rays) const {
    // One pixel's samples are traced one after another by one thread: a per-thread cache of its probes.
    static thread_local PixelProbes cache;
    if (cache.tracer == id_ && cache.px == px && cache.py == py) return cache;
    cache.tracer = id_, cache.px = px, cache.py = py;
    constexpr int m = kProbesPerSide * kProbesPerSide;
    cache.aux.assign(m, AuxHit<T>{});
    cache.hits.assign(m, RayHit{});
    Scratch<AuxRay> batch;
    const double reach = 0.9 * filter_.radius();
    for (int j = 0; j < kProbesPerSide; ++j)
      for (int i = 0; i < kProbesPerSide; ++i) {
        const double dx = ((i + 0.5) / kProbesPerSide * 2 - 1) * reach,
                     dy = ((j + 0.5) / kProbesPerSide * 2 - 1) * reach;
        batch.push_back({Ray{value(state_.camera.origin),
                             camera_direction(state_.camera, scene_.camera, px + 0.5 + dx, py + 0.5 + dy)},
                         j * kProbesPerSide + i});
      }
    trace_aux_rays(batch, cache.aux, cache.hits, rays);
    cache.aux0 = values_of(view(cache.aux));
    return cache;
  }

  void path(Vec3<T> origin, Vec3<T> dir, RayHit rh, Vec3<T> beta, T W, const SampleRng& shared,
            const SampleRng& own, PathContributions<T>& out, uint64_t& rays) const {
    const int max_depth = scene_.render.max_depth, n = opt_.aux_rays;
    T prev_bsdf_pdf(0.0);
    for (int depth = 0;; ++depth) {
      // The slot's weight is the path's, whether or not it finds emission: the control variate of the other
      // path needs ∂W over every path that got here, or E[∂W] = 0 no longer holds for what it multiplies.
      out.emission(depth).W = W;
      if (!rh.hit()) {
        out.emission(depth).f +=
            beta * environment_radiance_mis(scene_, state_, dir, depth > 0, prev_bsdf_pdf, n);
        out.end_at(depth, 0, W);
        return;
      }
      // A vertex on a still mesh, reached by a segment and throughput without derivatives, is constant in θ:
      // found in double. hit0 is the vertex at θ₀ either way, for the detached sampling decisions.
      const bool constant = only_geometry_moves_ && !moves_[rh.mesh] && !has_derivative(origin) &&
                            !has_derivative(dir) && !has_derivative(beta) && !has_derivative(prev_bsdf_pdf);
      SurfaceHit<double> hit0;
      SurfaceHit<T> hit;
      if (constant) {
        hit0 = reintersect(scene_, state0_, rh.mesh, rh.triangle, value(origin), value(dir));
        hit = lift_hit<T>(hit0);
      } else {
        hit = reintersect(scene_, state_, rh.mesh, rh.triangle, origin, dir);
        hit0.p = value(hit.p), hit0.ng = value(hit.ng), hit0.ns = value(hit.ns);
        hit0.u = value(hit.u), hit0.v = value(hit.v);
      }
      const Mesh& mesh = scene_.meshes[rh.mesh];
      const Vec3<T> wo_world = -dir;
      if (constant)
        out.emission(depth).f +=
            Vec3<T>(value(beta) * area_emission_mis(scene_, state0_, hit0, value(wo_world), depth > 0,
                                                    value(prev_bsdf_pdf), n));
      else
        out.emission(depth).f +=
            beta * area_emission_mis(scene_, state_, hit, wo_world, depth > 0, prev_bsdf_pdf, n);
      if (depth + 2 > max_depth || mesh.material < 0) {
        out.end_at(depth, 0, W);
        return;
      }
      const Bsdf<T> bsdf(scene_.materials[mesh.material].type, state_.materials[mesh.material], hit.u, hit.v);
      // The same shading point at θ₀ in double, for the detached sampling.
      const Bsdf<double> bsdf0(scene_.materials[mesh.material].type, state0_.materials[mesh.material], hit0.u,
                               hit0.v);
      const Detached at0{bsdf0, hit0, shading_frame(bsdf0, hit0, value(wo_world)), value(wo_world)};
      const ShadingFrame<T> sf = constant ? lift_frame<T>(at0.sf) : shading_frame(bsdf, hit, wo_world);
      emitter_integral(hit, sf, bsdf, at0, beta, W, shared, own, depth, out, rays);
      if (!bsdf_integral(hit, sf, bsdf, at0, wo_world, beta, W, prev_bsdf_pdf, origin, dir, rh, shared, own,
                         depth, rays)) {
        out.end_at(depth, n, W);  // W includes the weight of the integral that ended the path, if it had one
        return;
      }
    }
  }

  // The shading point at θ₀ (double): what detached sampling decisions look at.
  struct Detached {
    const Bsdf<double>& bsdf;
    const SurfaceHit<double>& hit;  ///< position and normals only
    ShadingFrame<double> sf;
    Vec3d wo_world;
  };

  // The solid-angle density of sampling the emitter triangle that `es` chose, along direction w, from the
  // shading point x0 and the scene at θ₀: p = P(triangle) / area · t² / cos, with t and cos for the
  // triangle's plane (emitters are planar rectangles and disks), so that only w carries a derivative.
  template <class U>
  U area_pdf_seen_from_theta0(const Emitter& e, const EmitterSample<double>& es, const Vec3d& x0,
                              const Vec3<U>& w) const {
    const auto& P = state0_.positions[e.mesh];
    const auto& tri = scene_.meshes[e.mesh].triangles[es.triangle];
    const Vec3d c = cross(P[tri[1]] - P[tri[0]], P[tri[2]] - P[tri[0]]);
    const double area = 0.5 * length(c);
    const Vec3d n = c / (2 * area);
    const double d = dot(n, P[tri[0]] - x0);  // signed distance of the plane from x0
    const U cos_w = abs(dot(Vec3<U>(n), w));
    const double choice = emitter_choice_probability(scene_) * triangle_choice_probability(e, es.triangle);
    return U(choice * d * d / area) / (cos_w * cos_w * cos_w);
  }

  // Next-event estimation with n light samples, reparameterized by the mean of the occluders they hit (or the
  // most grazing of them).
  void emitter_integral(const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Bsdf<T>& bsdf,
                        const Detached& at0, const Vec3<T>& beta, const T& W, const SampleRng& shared,
                        const SampleRng& own, int depth, PathContributions<T>& out, uint64_t& rays) const {
    if (!planes_.empty()) {
      convolved_emitter_integral(hit, sf, bsdf, at0, beta, W, shared, own, depth, out, rays);
      return;
    }
    const int n = opt_.aux_rays;
    Scratch<EmitterSample<double>> samples(n);
    Scratch<AuxHit<T>> occluders(n);
    Scratch<char> visible(n, 0);
    Scratch<AuxRay> batch;
    for (int k = 0; k < n; ++k) {
      samples[k] = sample_emitter(scene_, state0_, value(hit.p), own,
                                  reparam_dims::bounce(depth, reparam_dims::kLightSamples + 4 * k));
      const EmitterSample<double>& es = samples[k];
      if (!es.valid || !geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, es.wi)) continue;
      if (const std::optional<Ray> r = shadow_ray_towards(hit, sf, es.wi, es.distance))
        batch.push_back({*r, k});
    }
    Scratch<RayHit> hits(n);
    trace_aux_rays(batch, occluders, hits, rays);
    for (const AuxRay& r : batch) visible[r.slot] = !hits[r.slot].hit();
    Scratch<Vec3d> directions;  // only the grazing choice looks at them
    if (opt_.grazing_emitter_occluder)
      for (int k = 0; k < n; ++k) directions.push_back(samples[k].wi);
    // Constant in θ when nothing it looks at moves: evaluated in double.
    bool constant = constant_vertex(hit, sf, beta, W) && found_only_still(hits);
    for (size_t k = 0; k < samples.size() && constant; ++k) {
      const Emitter& e = scene_.emitters[samples[k].emitter];
      if (samples[k].valid && e.is_area() && moves_[e.mesh]) constant = false;
    }
    if (constant) {
      const Scratch<AuxHit<double>> occluders0 = values_of(view(occluders));
      light_samples<double>(at0.hit, at0.sf, at0.bsdf, value(beta), value(W), view(occluders0), samples,
                            visible, view(directions), depth, out);
    } else {
      Scratch<Rotation<T>> rotations(n, Rotation<T>::identity());
      light_samples<T>(hit, sf, bsdf, beta, W, view(occluders), samples, visible, view(directions), depth,
                       out, borders_.empty() ? nullptr : &rotations);
      if (!borders_.empty()) add_light_border_term(hit, sf, bsdf, beta, rotations, own, depth, out, rays);
    }
  }

  // The term of the uniform area lights' own outlines that the rotated light samples cross (light_border.h):
  // ∮ g(ω) (∂ω_y − (1/n) Σ_k ∂R_k ω) · ν dℓ over the outline of one such light (chosen uniformly), at one
  // point of it uniform in arc length, with a shadow ray for its visibility at θ₀; g is the light
  // strategy's integrand f · Le · w_mis. A term of the derivative alone.
  void add_light_border_term(const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Bsdf<T>& bsdf,
                             const Vec3<T>& beta, const Scratch<Rotation<T>>& rotations, const SampleRng& own,
                             int depth, PathContributions<T>& out, uint64_t& rays) const {
    const int m = int(borders_.size());
    const uint32_t d = reparam_dims::bounce(depth, reparam_dims::kLightBorder);
    const Border& b = borders_[std::min(m - 1, int(own.get(d) * m))];
    const Emitter& e = scene_.emitters[b.emitter];
    // Zero where nothing moves: no rotation (nothing occluded the other samples: most lit points), a still
    // shading point and a still light.
    if (!has_derivative(hit.p) && !moves_[e.mesh] &&
        std::none_of(rotations.begin(), rotations.end(), [](const Rotation<T>& R) {
          return has_derivative(R.row[0]) || has_derivative(R.row[1]) || has_derivative(R.row[2]);
        }))
      return;
    const Vec3d x = value(hit.p);
    const std::optional<LightBorder::Sample> s = b.outline.sample(x, own.get(d + 1), own.get(d + 2));
    if (!s) return;
    const double cos_light = -dot(s->face_normal, s->w);
    if (!(cos_light > kMinLightCosine) ||
        !geometry_allows(bsdf, sf.ng, sf.frame.to_world(sf.wo), Vec3<T>(s->w)))
      return;
    const Vec3<T> wi_local = sf.frame.to_local(Vec3<T>(s->w));
    const Vec3d f = value(bsdf.eval(sf.wo, wi_local));
    if (!(max_component(f) > 0)) return;
    const std::optional<Ray> r = shadow_ray_towards(hit, sf, s->w, s->distance);
    if (!r) return;
    ++rays;
    if (accel_.occluded(r->o, r->d, r->tmin, r->tmax)) return;
    const int n = opt_.aux_rays;
    // MIS as the light samples have it: n samples of this density against the BSDF's.
    // (Triangles are chosen by area: P(triangle) / its area is 1 / the light's area.)
    const double light_pdf =
        emitter_choice_probability(scene_) / e.total_area * s->distance * s->distance / cos_light;
    const double w_mis = value(power_heuristic(T(n * light_pdf), bsdf.pdf(sf.wo, wi_local)));
    const Vec3d g = f * value(state_.emitters[b.emitter].radiance) * w_mis;
    // (∂ω_y − (1/n) Σ_k ∂R_k ω) · ν, as a T whose value is zero.
    const Vec3<T> nu(s->nu);
    const auto& Q = state_.positions[e.mesh];
    const T outline = dot(normalize(Q[s->a] * T(1 - s->t) + Q[s->b] * T(s->t) - hit.p), nu);
    T velocity = outline - detach(outline);
    for (const Rotation<T>& R : rotations) {
      const T along = dot(R.apply(Vec3<T>(s->w)), nu);
      velocity -= (along - detach(along)) * T(1.0 / n);
    }
    out.add_derivative(Vec3<T>(value(beta) * g * (double(m) / s->pdf)) * velocity);
  }

  // The light samples of emitter_integral, each rotated to follow the occluders the others found, into
  // out's slots (U: T, or double where the integral is constant in θ).
  template <class U>
  void light_samples(const SurfaceHit<U>& hit, const ShadingFrame<U>& sf, const Bsdf<U>& bsdf,
                     const Vec3<U>& beta, const U& W, std::span<const AuxHit<U>> occluders,
                     const Scratch<EmitterSample<double>>& samples, const Scratch<char>& visible,
                     std::span<const Vec3d> directions, int depth, PathContributions<T>& out,
                     Scratch<Rotation<U>>* rotations = nullptr) const {
    const int n = opt_.aux_rays;
    for (int k = 0; k < n; ++k) {
      const EmitterSample<double>& es = samples[k];
      // The light border's term needs every sample's rotation, the ones that missed the light too: it is the
      // rotation's, whatever this sample drew.
      if (!es.valid && !rotations) continue;
      // Leave-one-out: sample k is rotated by the occluders the other samples found, so its rotation does not
      // depend on where it landed and E[∂W_k/∂θ] = 0 holds. Occluded samples contribute nothing but keep
      // their weight, which the other path's control variate needs.
      const auto p = opt_.grazing_emitter_occluder ? most_grazing_occluder<U>(occluders, directions, k)
                                                   : mean_of_occluders<U>(occluders, k);
      const Rotation<U> R = p ? rotation_following(hit.p, *p) : Rotation<U>::identity();
      if (rotations) (*rotations)[k] = R;
      if (!es.valid) continue;
      const Emitter& e = scene_.emitters[es.emitter];
      const Vec3<U> wi = R.apply(Vec3<U>(es.wi));
      // The integrand at the rotated direction: the emitter is re-intersected along it.
      Vec3<U> Le;
      U light_pdf;
      if (e.is_area()) {
        SurfaceHit<U> y = reintersect(scene_, state_of<U>(), e.mesh, es.triangle, hit.p, wi);
        U cos_light = -dot(y.ng, wi);
        if (!(value(cos_light) > 0) || !(value(y.t) > 0)) continue;
        Le = state_of<U>().emitters[es.emitter].radiance * falloff_profile(e, y.u, y.v);
        light_pdf = area_emitter_pdf(scene_, e, y, y.t * y.t, cos_light);
      } else {
        Le = environment_radiance(e, state_of<U>().emitters[es.emitter], wi);
        light_pdf = U(emitter_choice_probability(scene_)) * environment_pdf(e, wi);
      }
      Contribution<T>& c = out.light_sample(depth, k);
      // The weight p(Rω) / p(ω) (Eq. 15, 20), with p the light's density as seen from the shading point at θ₀
      // (the estimate f / p(ω, θ₀) is the same whichever p is split off). Seen from the moving point, the
      // light's solid angle moves, and the density, non-zero at its border, would then have E[∂W] ≠ 0 —
      // which the other path's control variate (Eq. 28) assumes away. Seen from the point at θ₀, W changes
      // only through the rotation: E[∂W] = 0 exactly where no occluder rotates the samples, and otherwise
      // only the flux of the density across the light's outline under the rotation's (small) velocity
      // remains.
      const U p_fixed = e.is_area() ? area_pdf_seen_from_theta0(e, es, value(hit.p), wi) : light_pdf;
      c.W = T(W * p_fixed / detach(p_fixed));
      if (!visible[k]) continue;
      const Vec3<U> wi_local = sf.frame.to_local(wi);
      const Vec3<U> f = bsdf.eval(sf.wo, wi_local);
      const U w_mis = power_heuristic(U(double(n)) * light_pdf, bsdf.pdf(sf.wo, wi_local));
      c.f = Vec3<T>(beta * f * Le * (w_mis / (U(double(n)) * p_fixed)));
    }
  }

  // The emitter integral convolved over the emitter's uv square (emitter_kernel.h): an outer point u_o,
  // uniform over the square and shared by the pair, and n inner samples uv' ~ k(· | u_o), each rotated to
  // follow the most grazing hit among the other samples' and the search rays'. With u_o uniform (density 1 in
  // uv), the estimate of inner sample ω̂ is f(Rω̂) k(uv(Rω̂)) / (C(uv(Rω̂)) · p(ω̂)), p = k · |duv/dω| its density
  // at θ₀; split as in emitter_integral into W = p(Rω̂) / p(ω̂) and f / (C |duv/dω|).
  void convolved_emitter_integral(const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Bsdf<T>& bsdf,
                                  const Detached& at0, const Vec3<T>& beta, const T& W,
                                  const SampleRng& shared, const SampleRng& own, int depth,
                                  PathContributions<T>& out, uint64_t& rays) const {
    const int n = opt_.aux_rays;
    const int ne = int(scene_.emitters.size());
    const int index = std::min(ne - 1, int(shared.get(dims::bounce(depth, dims::kEmitterChoice)) * ne));
    const Emitter& e = scene_.emitters[index];
    const EmitterPlane& plane = planes_[index];
    const double uo = shared.get(dims::bounce(depth, dims::kEmitterPoint));
    const double vo = shared.get(dims::bounce(depth, dims::kEmitterPoint + 1));
    const Vec3d x0 = value(hit.p);
    // σ fixed per shading point (not per u_o, or C would not be the kernel's mass): the paper's κ as an
    // angle, at the emitter's centre.
    const UvKernel kernel(plane, length(plane.point(0.5, 0.5) - x0) / std::sqrt(opt_.kappa));
    const double choice = emitter_choice_probability(scene_);
    const int m = opt_.emitter_search_rays;
    // Slots 0 … n − 1 are the inner samples, n … n + m − 1 the search rays below; all traced as one batch.
    Scratch<Vec3d> dirs(n + m);
    Scratch<char> valid(n, 0), visible(n, 0);
    Scratch<AuxHit<T>> occluders(n + m);
    Scratch<AuxRay> batch;
    for (int k = 0; k < n; ++k) {
      const uint32_t d = reparam_dims::bounce(depth, reparam_dims::kLightSamples + 4 * k);
      double u, v;
      kernel.sample(uo, vo, own.get(d), own.get(d + 1), u, v);
      const Vec3d to = plane.point(u, v) - x0;
      const double dist = length(to);
      dirs[k] = to / dist;
      // Off the square the emitter sends nothing, but the ray still looks for occluders.
      if (!(-dot(plane.normal, dirs[k]) > kMinLightCosine) ||
          !geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, dirs[k]))
        continue;
      valid[k] = 1;
      if (const std::optional<Ray> r = shadow_ray_towards(hit, sf, dirs[k], dist)) batch.push_back({*r, k});
    }
    // Search rays: a ring of m shadow rays at 2σ around u_o (randomly turned), never left out. With only the
    // n − 1 other samples to find the occluder, a kernel whose edge the outline crosses finds it with
    // probability 1 − (1 − q)^(n−1), q the kernel mass it covers, and the rotation misses the outline's
    // motion otherwise: for a straight outline, a fraction E[Φ(T)^(n−1)] = 1/n of the boundary term is lost
    // (measured on shadow.json's scale: MAE_rel 0.31 / 0.16 / 0.085 for n = 2 / 4 / 8). The ring finds any
    // outline within about 2σ cos(π/m) of u_o; the rotation still does not depend on the sample it turns.
    const double turn = own.get(reparam_dims::bounce(depth, reparam_dims::kSearchTurn));
    for (int j = 0; j < m; ++j) {
      const double phi = 2 * M_PI * (j + turn) / m;
      const Vec3d to =
          plane.point(uo + 2 * kernel.su * std::cos(phi), vo + 2 * kernel.sv * std::sin(phi)) - x0;
      const double dist = length(to);
      dirs[n + j] = to / dist;
      if (!geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, dirs[n + j])) continue;
      if (const std::optional<Ray> r = shadow_ray_towards(hit, sf, dirs[n + j], dist))
        batch.push_back({*r, n + j});
    }
    Scratch<RayHit> hits(n + m);
    trace_aux_rays(batch, occluders, hits, rays);
    for (const AuxRay& r : batch)
      if (r.slot < n) visible[r.slot] = !hits[r.slot].hit();
    // p(w) = P(emitter) k(uv(w) | u_o) |duv/dω|(w), seen from x0 at θ₀; only w carries a derivative.
    auto density = [&](const Vec3<T>& w, T& C, T& jacobian) {
      T u, v, t, cos;
      if (!plane.trace(x0, w, u, v, t, cos)) return T(0.0);
      C = kernel.mass_over_square(u, v);
      jacobian = t * t / (cos * T(plane.area));
      return T(choice) * kernel.density(u, v, uo, vo) * jacobian;
    };
    for (int k = 0; k < n; ++k) {
      if (!valid[k]) continue;
      // The most grazing hit but sample k's own, the one nearest the outline whose motion the rotation must
      // follow (translate.x on shadow.json at 2048 spp: 0.044, against 0.059 following the mean of the hits).
      const auto p = most_grazing_occluder<T>(view(occluders), view(dirs), k);
      const Rotation<T> R = p ? rotation_following(hit.p, *p) : Rotation<T>::identity();
      const Vec3<T> wi = R.apply(Vec3<T>(dirs[k]));
      T C0, J0, C, J;
      const T p0 = density(Vec3<T>(dirs[k]), C0, J0);
      if (!(value(p0) > 0)) continue;
      const T p_fixed = density(wi, C, J);
      Contribution<T>& c = out.light_sample(depth, k);
      c.W = W * p_fixed / detach(p0);
      if (!visible[k]) continue;
      // The integrand at the rotated direction, in T: the emitter's plane re-intersected along it (its uv
      // extends affinely past the triangle, and the profile is zero off the square).
      SurfaceHit<T> y = reintersect(scene_, state_, e.mesh, 0, hit.p, wi);
      const T cos_light = -dot(y.ng, wi);
      if (!(value(cos_light) > 0) || !(value(y.t) > 0)) continue;
      if (!(value(y.u) > 0 && value(y.u) < 1 && value(y.v) > 0 && value(y.v) < 1)) continue;
      const Vec3<T> Le = state_.emitters[index].radiance * falloff_profile(e, y.u, y.v);
      const T light_pdf = area_emitter_pdf(scene_, e, y, y.t * y.t, cos_light);
      const Vec3<T> wi_local = sf.frame.to_local(wi);
      const T w_mis = power_heuristic(T(double(n)) * light_pdf, bsdf.pdf(sf.wo, wi_local));
      c.f = beta * bsdf.eval(sf.wo, wi_local) * Le * (w_mis / (T(double(n) * choice) * C * J));
    }
  }

  // Samples the next direction; returns false when the path ends.
  bool bsdf_integral(const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Bsdf<T>& bsdf,
                     const Detached& at0, const Vec3<T>& wo_world, Vec3<T>& beta, T& W, T& prev_bsdf_pdf,
                     Vec3<T>& origin, Vec3<T>& dir, RayHit& next, const SampleRng& shared,
                     const SampleRng& own, int depth, uint64_t& rays) const {
    const int n = opt_.aux_rays;
    const Material& mat = scene_.materials[scene_.meshes[hit.mesh].material];
    const bool convolve =
        opt_.convolution && (mat.type == MaterialType::kDiffuse || mat.roughness > opt_.roughness_threshold);
    auto own_dim = [&](int k, int i) {
      return own.get(reparam_dims::bounce(depth, reparam_dims::kBsdfSamples + 3 * k + i));
    };
    Scratch<AuxHit<T>> aux(n);
    Scratch<AuxRay> batch;
    Scratch<RayHit> hits(n);
    if (!convolve) {
      // Small support: n samples of the lobe itself; sample 0 continues the path.
      Vec3d dir0;
      for (int k = 0; k < n; ++k) {
        BsdfSample<double> bs = at0.bsdf.sample(at0.sf.wo, own_dim(k, 0), own_dim(k, 1), own_dim(k, 2));
        if (!bs.valid) {
          if (k == 0) return false;
          continue;
        }
        const Vec3d w = at0.sf.frame.to_world(bs.wi);
        if (!geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, w)) {
          if (k == 0) return false;
          continue;
        }
        batch.push_back({Ray{value(sf.origin_towards(hit.p, Vec3<T>(w))), w}, k});
        if (k == 0) dir0 = w;
      }
      trace_aux_rays(batch, aux, hits, rays);
      next = hits[0];
      return step_path([&](const auto& hit, const auto& sf, const auto& bsdf, const auto& wo_world, auto aux,
                           auto& step) { return continue_in_lobe(hit, sf, bsdf, wo_world, aux, dir0, step); },
                       hit, sf, bsdf, at0, wo_world, aux, hits, beta, W, prev_bsdf_pdf, origin, dir);
    }
    // Large support (Eq. 18, App. D): outer direction ω by the BSDF's own sampling at θ₀ (shared by the
    // pair), inner direction μ ~ vMF(κ) around it (own), μ reparameterized; weight f(Rμ) k(Rμ, ω) / (C p(ω)
    // k(μ, ω)). ω and the hemisphere of C are detached: ∫_H0 dω ∫ f(μ, θ) k(μ, ω) / C_H0(μ) dμ is the
    // integral for every θ, so the outer sample need not move. Moving it with the shading frame (a point
    // sliding under a fixed ray, a rotating normal) puts κ · (μ − ω) · ∂ω into ∂k, noise the pair's control
    // variate cancels only where both paths see the same thing.
    const BsdfSample<double> outer =
        at0.bsdf.sample(at0.sf.wo, shared.get(dims::bounce(depth, dims::kBsdfLobe)),
                        shared.get(dims::bounce(depth, dims::kBsdfDirection)),
                        shared.get(dims::bounce(depth, dims::kBsdfDirection + 1)));
    if (!outer.valid) return false;
    const Vec3d omega = at0.sf.frame.to_world(outer.wi);
    const Frame<double> kernel_frame(omega);
    Vec3d mu0;
    for (int k = 0; k < n; ++k) {
      const Vec3d mu = kernel_frame.to_world(sample_vmf(opt_.kappa, own_dim(k, 0), own_dim(k, 1)));
      if (k == 0) mu0 = mu;
      if (!geometry_allows(bsdf, sf.ng, wo_world, Vec3<T>(mu))) continue;  // no surface behind: no hit to use
      batch.push_back({Ray{value(sf.origin_towards(hit.p, Vec3<T>(mu))), mu}, k});
    }
    trace_aux_rays(batch, aux, hits, rays);
    // μ0 below the surface traces nothing: the path ends there (below, whatever the rotation does to it).
    const bool traced0 = !batch.empty() && batch[0].slot == 0;
    next = hits[0];
    const Kernel kernel{omega, at0.sf.frame.n, mu0, outer.pdf, traced0};
    return step_path(
        [&](const auto& hit, const auto& sf, const auto& bsdf, const auto& wo_world, auto aux, auto& step) {
          return continue_in_kernel(hit, sf, bsdf, wo_world, aux, kernel, step);
        },
        hit, sf, bsdf, at0, wo_world, aux, hits, beta, W, prev_bsdf_pdf, origin, dir);
  }

  // What a BSDF integral reads and updates of its path: throughput and weight in; throughput, weight, the
  // next segment and the BSDF density for the next vertex's MIS out.
  template <class U>
  struct Step {
    Vec3<U> beta;
    U W;
    U prev_bsdf_pdf{0.0};
    Vec3<U> origin, dir;
  };

  // Runs eval (continue_in_lobe or continue_in_kernel) in double when the integral is constant in θ (a
  // constant vertex whose auxiliary rays met only still meshes), else in T, and writes the step back.
  template <class Eval>
  bool step_path(const Eval& eval, const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Bsdf<T>& bsdf,
                 const Detached& at0, const Vec3<T>& wo_world, const Scratch<AuxHit<T>>& aux,
                 const Scratch<RayHit>& hits, Vec3<T>& beta, T& W, T& prev_bsdf_pdf, Vec3<T>& origin,
                 Vec3<T>& dir) const {
    // The step in U written back to the path (T of a double is the value without derivatives).
    auto write_back = [&](bool go, const auto& s) {
      beta = Vec3<T>(s.beta), W = T(s.W);
      if (go) prev_bsdf_pdf = T(s.prev_bsdf_pdf), origin = Vec3<T>(s.origin), dir = Vec3<T>(s.dir);
      return go;
    };
    if (constant_vertex(hit, sf, beta, W) && found_only_still(hits)) {
      const Scratch<AuxHit<double>> aux0 = values_of(view(aux));
      Step<double> s;
      s.beta = value(beta), s.W = value(W);
      return write_back(eval(at0.hit, at0.sf, at0.bsdf, at0.wo_world, view(aux0), s), s);
    }
    Step<T> s;
    s.beta = beta, s.W = W;
    return write_back(eval(hit, sf, bsdf, wo_world, view(aux), s), s);
  }

  // Small support: the lobe sample dir0 rotated to follow the occluder the other samples found.
  template <class U>
  bool continue_in_lobe(const SurfaceHit<U>& hit, const ShadingFrame<U>& sf, const Bsdf<U>& bsdf,
                        const Vec3<U>& wo_world, std::span<const AuxHit<U>> aux, const Vec3d& dir0,
                        Step<U>& s) const {
    const Vec3<U> wi = follow(hit.p, choose_occluder(hit.p, others(aux))).apply(Vec3<U>(dir0));
    const Vec3<U> wi_local = sf.frame.to_local(wi);
    const U pdf = bsdf.pdf(sf.wo, wi_local);
    if (!(value(pdf) > 0)) return false;
    s.W *= pdf / detach(pdf);
    if (!geometry_allows(bsdf, sf.ng, wo_world, wi)) return false;
    s.beta *= bsdf.eval(sf.wo, wi_local) / pdf;
    s.prev_bsdf_pdf = pdf;
    s.origin = sf.origin_towards(hit.p, wi);
    s.dir = wi;
    return true;
  }

  // The convolved integral's detached pieces: outer direction ω, the shading normal at θ₀, the inner sample
  // μ0 that continues the path, the outer sample's density, and whether μ0 was above the surface.
  struct Kernel {
    Vec3d omega, normal0, mu0;
    double outer_pdf;
    bool traced0;
  };

  // Large support: μ0 rotated, weighted by the vMF kernel's ratio k(Rμ, ω) / k(μ, ω) and divided by C.
  template <class U>
  bool continue_in_kernel(const SurfaceHit<U>& hit, const ShadingFrame<U>& sf, const Bsdf<U>& bsdf,
                          const Vec3<U>& wo_world, std::span<const AuxHit<U>> aux, const Kernel& k,
                          Step<U>& s) const {
    const Vec3<U> wi = follow(hit.p, choose_occluder(hit.p, others(aux))).apply(Vec3<U>(k.mu0));
    const Vec3<U> wi_local = sf.frame.to_local(wi);
    const U kernel = pdf_vmf(opt_.kappa, dot(wi, Vec3<U>(k.omega)));
    const double kernel0 = pdf_vmf(opt_.kappa, dot(k.mu0, k.omega));
    s.W *= kernel / U(kernel0);
    if (!k.traced0 || !geometry_allows(bsdf, sf.ng, wo_world, wi)) return false;  // the kernel spilled below
    const U C = correction_(dot(wi, Vec3<U>(k.normal0)));
    s.beta *= bsdf.eval(sf.wo, wi_local) / (C * k.outer_pdf);
    // MIS falls back to the BSDF's own density, as the paper does (§6): consistent on both strategies.
    s.prev_bsdf_pdf = bsdf.pdf(sf.wo, wi_local);
    s.origin = sf.origin_towards(hit.p, wi);
    s.dir = wi;
    return true;
  }

  const Scene& scene_;
  const SceneState<T>& state_;
  const SceneState<double>& state0_;
  const Accel& accel_;
  const PixelFilter& filter_;
  const ReparamOptions& opt_;
  const HemisphereCorrection& correction_;
  std::vector<EmitterPlane> planes_;  ///< per emitter when emitter integrals are convolved, else empty
  struct Border {
    int emitter;
    LightBorder outline;
  };
  std::vector<Border> borders_;  ///< the uniform area lights (with light_border)
  std::vector<char> moves_;      ///< per mesh: whether the parameter moves it (moving_meshes)
  bool only_geometry_moves_;  ///< θ moves mesh vertices only (only_geometry_moves), and double_where_constant
  uint64_t id_ = next_id();   ///< tells this tracer's cached pixel probes from another's
  static uint64_t next_id() {
    static std::atomic<uint64_t> counter{0};
    return ++counter;
  }
};

}  // namespace vg
