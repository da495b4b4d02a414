#pragma once
// The pixel integral (paper §4.1, Fig. 5): n camera rays from the filter's footprint, ray 0 the path's own,
// rotated to follow the occluder that the other rays and a fixed grid of probe rays found, weighted by
// Eq. 15 with the filter as the kernel.
#include <atomic>
#include <optional>

#include "estimators/reparam/footprint_edge.h"
#include "estimators/reparam/reparam_context.h"
#include "render/camera.h"

namespace vg {

template <class T>
class PixelIntegral {
 public:
  explicit PixelIntegral(const ReparamContext<T>& ctx) : ctx_(ctx) {}

  /// The first segment of a path of pixel (px, py): its ray (s.origin, s.dir), the filter's importance
  /// weight as throughput and the rotation's weight W, and what the ray hit.
  void sample(int px, int py, const SampleRng& shared, const SampleRng& own, PathState<T>& s, RayHit& first,
              uint64_t& rays) const {
    // Pixel integral: n camera rays from the filter's footprint; ray 0 is the path's own (Fig. 5). Without
    // pixel reparameterization only ray 0 is traced.
    const int n = ctx_.opt.pixel ? ctx_.opt.aux_rays : 1;
    const Vec3<T> origin = ctx_.state.camera.origin;
    Scratch<AuxHit<T>> aux(n);
    Scratch<AuxRay> batch;
    Vec3d dir0;
    double fis_weight = 0;
    for (int k = 0; k < n; ++k) {
      // Reparameterized, the camera samples are the pair's own (§5.4); left alone (hybrid), the camera ray
      // is an ordinary sample, which the pair shares like every other one (and as naive and edge draw it).
      // Only ray 0's filter weight is used: the others are drawn without it.
      const double u1 = ctx_.opt.pixel ? own.get(reparam_dims::kPixel + 2 * k) : shared.get(dims::kFilterX);
      const double u2 =
          ctx_.opt.pixel ? own.get(reparam_dims::kPixel + 2 * k + 1) : shared.get(dims::kFilterY);
      PixelFilter::Sample fs;
      if (k == 0)
        fs = ctx_.filter.sample(u1, u2), fis_weight = fs.weight;
      else
        ctx_.filter.sample_offset(u1, u2, fs.dx, fs.dy);
      const Vec3d d =
          camera_direction(ctx_.state.camera, ctx_.scene.camera, px + 0.5 + fs.dx, py + 0.5 + fs.dy);
      batch.push_back({Ray{value(origin), d}, k});
      if (k == 0) dir0 = d;
    }
    Scratch<RayHit> hits(n);
    ctx_.trace_aux_rays(batch, aux, hits, rays);
    first = hits[0];
    s.origin = origin;
    s.beta = Vec3<T>(T(fis_weight));
    if (!ctx_.opt.pixel) {
      s.dir = Vec3<T>(dir0), s.W = T(1.0);
      return;
    }
    // What chooses the occluder: the other camera rays, and the pixel's fixed probes.
    const PixelProbes& probes = probes_of(px, py, rays);
    const size_t others = n > 1 ? 1 : 0;  // the camera rays but ray 0
    // Constant in θ when the camera rays and probes met only still meshes (the camera does not move either).
    const bool constant =
        ctx_.only_geometry_moves && ctx_.found_only_still(hits) && ctx_.found_only_still(probes.hits);
    evaluate_in_double_where<T>(constant, [&](auto tag) {
      using U = decltype(tag);
      Scratch<AuxHit<U>> finders;
      if constexpr (std::is_same_v<U, T>)
        finders.assign(aux.begin() + others, aux.end());
      else
        finders = values_of(view(aux).subspan(others));
      // The probes in U: kept per pixel in both, so that a pixel's samples do not convert them again.
      const Scratch<AuxHit<U>>& probes_u = probes.template in<U>();
      finders.insert(finders.end(), probes_u.begin(), probes_u.end());
      Vec3<U> d;
      U w;
      rotate_camera_ray<U>(in_scalar<U>(origin), dir0, view(finders), probes.template silhouette_in<U>(),
                           probes.edge_tangent, px, py, d, w);
      s.dir = Vec3<T>(d), s.W = T(w);
    });
  }

 private:
  // Density of the pixel integral over solid angle, up to a constant: normalised filter × film/solid-angle
  // Jacobian (1 / cos³ for a pinhole).
  template <class U>
  U pixel_density(const Vec3<U>& dir, int px, int py) const {
    U fx, fy, c;
    if (!film_position(ctx_.template state_of<U>().camera, ctx_.scene.camera, dir, fx, fy, c)) return U(0.0);
    return ctx_.filter.eval_normalized(fx - U(px + 0.5), fy - U(py + 0.5)) / (c * c * c);
  }

  // The camera ray dir0 rotated to follow the occluder, and its weight: Eq. 15 with the filter as kernel,
  // W = density(Rω, θ) / density(ω, θ₀). The occluder's point is the one at the silhouette the probes
  // found, else the one that `finders` (the other camera rays and the pixel's probes) chose (App. C).
  template <class U>
  void rotate_camera_ray(const Vec3<U>& origin, const Vec3d& dir0, std::span<const AuxHit<U>> finders,
                         const std::optional<AuxHit<U>>& silhouette, const std::optional<Vec3d>& edge_tangent,
                         int px, int py, Vec3<U>& dir, U& W) const {
    // A pixel whose rays and probes all met one plane of one object holds no edge of it: nothing to follow.
    // Where the probes found one straight edge, only the occluder's motion across it is followed.
    if (on_one_plane(finders)) {
      dir = Vec3<U>(dir0);
    } else {
      const OccluderChoice<U> occluder = silhouette
                                             ? OccluderChoice<U>{OccluderCase::kSilhouette, silhouette->p}
                                             : choose_occluder(origin, finders);
      dir = follow(origin, occluder, edge_tangent).apply(Vec3<U>(dir0));
    }
    const U density0 = pixel_density(Vec3<U>(dir0), px, py);
    W = value(density0) > 0 ? pixel_density(dir, px, py) / detach(density0) : U(1.0);
  }

  // A fixed 4 × 4 grid of camera rays over a pixel's filter footprint, traced once per pixel, that help the
  // other camera rays find what the pixel's kernel holds. The leave-one-out choice sees only n − 1 rays: a
  // silhouette whose side covers a fraction q of the footprint goes unseen with probability (1 − q)^(n−1),
  // and ray 0, if it crossed, then loses the boundary term (shown on a receiver sliding under a still
  // occluder, its border: 16 % of the term lost with the 3 other rays alone). The probes do not depend on any
  // sample, so the rotation still does not depend on the ray it turns. The grid spans the whole support,
  // corners included: a straight edge that crosses the square support leaves corners on both of its sides,
  // so some probe always sees each side. A grid that stopped at 0.675 r missed an edge in the filter's tail
  // (0.8 px from the centre of a 1-px-radius Gaussian): a moving emitter's outline came out at 0.83 of fd.
  static constexpr int kProbesPerSide = 4;
  static double probe_offset(int k, double reach) { return footprint_probe_offset(k, kProbesPerSide, reach); }
  struct PixelProbes {
    uint64_t tracer = 0;  ///< which pixel integral filled it (its id_)
    int px = -1, py = -1;
    uint64_t tape_pixel = 0;  ///< T = Reverse: the tape's pixel count when the probes were recorded
    Scratch<AuxHit<T>> aux;
    Scratch<AuxHit<double>> aux0;  ///< aux's values, for the pixels whose camera rays see nothing move
    Scratch<RayHit> hits;
    /// The direction of the one straight edge the probes found (footprint_edge.h), as a direction at the
    /// camera through the pixel's centre; none where they found no single edge.
    std::optional<Vec3d> edge_tangent;
    /// The occluder's point at the silhouette nearest the pixel's centre (footprint_silhouette), and its
    /// value; none where the probes found no silhouette.
    std::optional<AuxHit<T>> silhouette;
    std::optional<AuxHit<double>> silhouette0;
    template <class U>
    const Scratch<AuxHit<U>>& in() const {
      if constexpr (std::is_same_v<U, T>)
        return aux;
      else
        return aux0;
    }
    template <class U>
    const std::optional<AuxHit<U>>& silhouette_in() const {
      if constexpr (std::is_same_v<U, T>)
        return silhouette;
      else
        return silhouette0;
    }
  };
  const PixelProbes& probes_of(int px, int py, uint64_t& rays) const {
    // One pixel's samples are traced one after another by one thread: a per-thread cache of its probes.
    // In Reverse the probes' values are on the tape: valid while it holds this pixel (core/reverse_scalar.h).
    static thread_local PixelProbes cache;
    uint64_t tape_pixel = 0;
    if constexpr (is_reverse_v<T>) tape_pixel = recording_tape() ? recording_tape()->pixel : 0;
    if (cache.tracer == id_ && cache.px == px && cache.py == py && cache.tape_pixel == tape_pixel)
      return cache;
    cache.tracer = id_, cache.px = px, cache.py = py, cache.tape_pixel = tape_pixel;
    constexpr int m = kProbesPerSide * kProbesPerSide;
    cache.aux.assign(m, AuxHit<T>{});
    cache.hits.assign(m, RayHit{});
    Scratch<AuxRay> batch;
    const double reach = ctx_.filter.radius();
    for (int j = 0; j < kProbesPerSide; ++j)
      for (int i = 0; i < kProbesPerSide; ++i) {
        const double dx = probe_offset(i, reach), dy = probe_offset(j, reach);
        batch.push_back({Ray{value(ctx_.state.camera.origin), camera_direction_at(px, py, dx, dy)},
                         j * kProbesPerSide + i});
      }
    ctx_.trace_aux_rays(batch, cache.aux, cache.hits, rays);
    cache.aux0 = values_of(view(cache.aux));
    FootprintHit seen_by_probe[kProbesPerSide * kProbesPerSide];
    for (int k = 0; k < m; ++k) seen_by_probe[k] = footprint_hit(cache.hits[k]);
    cache.edge_tangent = edge_tangent_of(px, py, cache, seen_by_probe, reach, rays);
    cache.silhouette = silhouette_of(px, py, seen_by_probe, reach, rays);
    cache.silhouette0.reset();
    if (const auto& h = cache.silhouette)
      cache.silhouette0 = AuxHit<double>{h->hit, h->object, value(h->p), value(h->n)};
    if constexpr (is_reverse_v<T>)
      if (ReverseTape* tape = recording_tape()) tape->share_so_far();
    return cache;
  }

  static FootprintHit footprint_hit(const RayHit& h) {
    return h.hit() ? FootprintHit{h.mesh, h.t} : FootprintHit{};
  }

  // What a camera ray through offset (dx, dy) of pixel (px, py) sees, for the footprint's bisections.
  auto footprint_rays(int px, int py, uint64_t& rays) const {
    return [this, px, py, &rays](double dx, double dy) {
      ++rays;
      return footprint_hit(
          ctx_.accel.intersect(value(ctx_.state.camera.origin), camera_direction_at(px, py, dx, dy)));
    };
  }

  // The occluder's point at the footprint's silhouette nearest the centre, attached to its surface (an
  // auxiliary hit in T).
  std::optional<AuxHit<T>> silhouette_of(int px, int py, const FootprintHit* seen_by_probe, double reach,
                                         uint64_t& rays) const {
    const std::optional<Vec2d> at =
        footprint_silhouette(seen_by_probe, kProbesPerSide, reach, footprint_rays(px, py, rays));
    if (!at) return std::nullopt;
    Scratch<AuxRay> batch{
        {Ray{value(ctx_.state.camera.origin), camera_direction_at(px, py, at->x, at->y)}, 0}};
    Scratch<AuxHit<T>> aux(1);
    Scratch<RayHit> hits(1);
    ctx_.trace_aux_rays(batch, aux, hits, rays);
    if (!aux[0].hit) return std::nullopt;
    return aux[0];
  }

  // The footprint's one straight edge from the probes' hits, refined by bisection rays: its direction in 3D.
  std::optional<Vec3d> edge_tangent_of(int px, int py, const PixelProbes& probes,
                                       const FootprintHit* seen_by_probe, double reach,
                                       uint64_t& rays) const {
    const std::optional<FootprintEdge> edge =
        footprint_edge(seen_by_probe, kProbesPerSide, reach, footprint_rays(px, py, rays));
    if (!edge) return std::nullopt;
    // Each side on one plane of one object (or seeing nothing): a crease of the occluder (a cube's two
    // faces, shaded differently) is a discontinuity that moves with it along the edge too.
    Scratch<AuxHit<double>> side[2];
    for (int j = 0; j < kProbesPerSide; ++j)
      for (int i = 0; i < kProbesPerSide; ++i) {
        const int k = j * kProbesPerSide + i;
        if (!probes.aux0[k].hit) continue;
        side[edge->positive_side(probe_offset(i, reach), probe_offset(j, reach))].push_back(probes.aux0[k]);
      }
    for (const auto& hits_on_side : side)
      if (hits_on_side.size() > 1 && !on_one_plane(view(hits_on_side))) return std::nullopt;
    const Vec2d& n = edge->normal;
    constexpr double kStep = 1e-3;  // pixels: the image-space tangent (−n_y, n_x) as a direction difference
    return normalize(camera_direction_at(px, py, -kStep * n.y, kStep * n.x) -
                     camera_direction_at(px, py, 0, 0));
  }

  // The camera ray through offset (dx, dy) from pixel (px, py)'s centre.
  Vec3d camera_direction_at(int px, int py, double dx, double dy) const {
    return camera_direction(ctx_.state.camera, ctx_.scene.camera, px + 0.5 + dx, py + 0.5 + dy);
  }

  const ReparamContext<T>& ctx_;
  uint64_t id_ = next_id();  ///< tells this integral's cached pixel probes from another's
  static uint64_t next_id() {
    static std::atomic<uint64_t> counter{0};
    return ++counter;
  }
};

}  // namespace vg
