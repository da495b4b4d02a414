#include "estimators/edge/primary_edges.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "core/rng.h"
#include "render/camera.h"
#include "render/path_tracer.h"

namespace vg {

namespace {

// Film position of a world point (pixels); false behind the near plane.
bool project(const CameraState<double>& c, const Camera& cam, const Vec3d& p, Vec2d& out) {
  double fx, fy, cos_theta;
  if (!film_position(c, cam, p - c.origin, fx, fy, cos_theta)) return false;
  out = {fx, fy};
  return true;
}

// Liang–Barsky clipping of a → b to [lo, hi]²-style box; returns false if nothing is left.
bool clip(Vec2d& a, Vec2d& b, double x0, double y0, double x1, double y1) {
  double t0 = 0, t1 = 1;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {a.x - x0, x1 - a.x, a.y - y0, y1 - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0)
      t0 = std::max(t0, r);
    else
      t1 = std::min(t1, r);
    if (t0 > t1) return false;
  }
  const Vec2d a0 = a;
  a = {a0.x + t0 * dx, a0.y + t0 * dy};
  b = {a0.x + t1 * dx, a0.y + t1 * dy};
  return true;
}

constexpr double kNearPlane = 1e-4;
// Columns of a sample's filter footprint: at most 2r + 2, and the scene loader keeps the radius r ≤ 16.
constexpr int kMaxFootprint = 34;

// Parameter α of the point of segment v0 → v1 that lies on the camera ray through direction d (closest points
// of two lines).
double segment_parameter_on_ray(const Vec3d& o, const Vec3d& d, const Vec3d& v0, const Vec3d& v1) {
  const Vec3d e = v1 - v0, w = v0 - o;
  const double a = dot(e, e), b = dot(e, d), c = dot(d, d), dd = dot(e, w), ee = dot(d, w);
  const double denom = a * c - b * b;
  if (std::abs(denom) < 1e-300) return 0.5;
  return std::clamp((b * ee - c * dd) / denom, 0.0, 1.0);
}

}  // namespace

PrimaryEdgeSampler::PrimaryEdgeSampler(const Scene& scene, const EdgeSet& set) {
  const Camera& cam = scene.camera;
  const CameraState<double> c = camera_basis(cam);
  const double r = cam.filter.radius;
  for (size_t i = 0; i < set.edges.size(); ++i) {
    const MeshEdge& e = set.edges[i];
    const Mesh& mesh = scene.meshes[e.mesh];
    Vec3d v0 = mesh.positions[e.v0], v1 = mesh.positions[e.v1];
    if (!is_discontinuity(e, v0, c.origin)) continue;
    // Clip to the near plane in 3-D, then to the filter-extended image in 2-D.
    const double z0 = dot(v0 - c.origin, c.forward) - kNearPlane,
                 z1 = dot(v1 - c.origin, c.forward) - kNearPlane;
    if (z0 <= 0 && z1 <= 0) continue;
    if (z0 <= 0) v0 = v0 + (v1 - v0) * (z0 / (z0 - z1));
    if (z1 <= 0) v1 = v1 + (v0 - v1) * (z1 / (z1 - z0));
    ProjectedEdge pe;
    pe.edge = int(i);
    if (!project(c, cam, v0, pe.a) || !project(c, cam, v1, pe.b)) continue;
    if (!clip(pe.a, pe.b, -r, -r, cam.width + r, cam.height + r)) continue;
    pe.length = std::hypot(pe.b.x - pe.a.x, pe.b.y - pe.a.y);
    if (!(pe.length > 1e-9)) continue;
    total_length += pe.length;
    edges.push_back(pe);
    cdf.push_back(total_length);
  }
  for (double& v : cdf) v /= total_length;
}

const ProjectedEdge& PrimaryEdgeSampler::pick(double u) const {
  size_t i = size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
  return edges[std::min(i, edges.size() - 1)];
}

template <class T>
void add_primary_boundary(const Scene& scene, const EdgeSet& set, const SceneState<T>& state,
                          const SceneState<double>& state0, const Accel& accel, int samples_per_pixel,
                          uint64_t seed, const TileOptions& tiles, std::span<Image> gradients,
                          RenderStats& stats, const AdjointSink* adjoint) {
  constexpr int N = derivative_count<T>::value;
  constexpr bool kAdjoint = is_sparse_v<T>;
  if (kAdjoint != (adjoint != nullptr) || (kAdjoint && !gradients.empty()))
    throw std::logic_error("add_primary_boundary: an adjoint sink, and no images, go with T = Sparse only");
  const int K = int(gradients.size());  // the components wanted, ≤ N
  const PrimaryEdgeSampler sampler(scene, set);
  if (sampler.empty() || samples_per_pixel <= 0) return;
  const Camera& cam = scene.camera;
  const CameraState<double> c0 = camera_basis(cam);
  const PixelFilter filter(cam.filter);
  const PathTracer<double> tracer(scene, state0, accel, filter);
  const uint64_t total = uint64_t(samples_per_pixel) * cam.width * cam.height;
  // Fixed chunks of samples, each splatting into its own lists, one per band of image rows; a wave of chunks
  // at a time (bounded memory), the bands are then applied in parallel, each in chunk order: every pixel
  // receives its splats in the same order for any thread count, so the image is identical. A wave's bands are
  // applied while the next wave is traced: a silhouette in few rows puts most splats in one band, which one
  // thread applies while the others trace.
  const uint64_t chunk = 256, chunks = (total + chunk - 1) / chunk, wave = 16;
  const int band_rows = 8, bands = (cam.height + band_rows - 1) / band_rows;
  struct Splat {
    Vec2d x;                    // film position of the edge sample
    std::array<Color, N> jump;  // per component: (L_A − L_B) v_n / (pdf N), zero where not finite
  };
  using ChunkSplats = std::vector<std::vector<Splat>>;  // per band
  std::vector<ChunkSplats> splats[2] = {std::vector<ChunkSplats>(wave, ChunkSplats(bands)),
                                        std::vector<ChunkSplats>(wave, ChunkSplats(bands))};
  std::atomic<uint64_t> rays{0};
  std::vector<std::atomic<uint64_t>> nonfinite(N);
  // The adjoint pass: each chunk's sums, added in chunk order (render/adjoint.h).
  GradientParts parts(kAdjoint ? chunks : 0);
  std::optional<NonfiniteCounts> nonfinite_partial;
  if (kAdjoint) nonfinite_partial.emplace(adjoint->target.params);
  const double r = cam.filter.radius;
  const double weight = sampler.total_length / double(total);  // 1 / (pdf · N)
  // Adds a sample's jump times the filter to the pixels of rows row0 … row1 − 1 it reaches. The filter is
  // separable: its 1-D profile once per column and per row of the footprint.
  auto splat = [&](const Splat& sp, int row0, int row1) {
    const int px0 = std::max(0, int(std::floor(sp.x.x - r))), px1 = std::min(cam.width - 1, int(sp.x.x + r));
    const int py0 = std::max(row0, int(std::floor(sp.x.y - r))), py1 = std::min(row1 - 1, int(sp.x.y + r));
    double fcol[kMaxFootprint];
    for (int px = px0; px <= px1; ++px) fcol[px - px0] = filter.eval_1d(sp.x.x - (px + 0.5));
    for (int py = py0; py <= py1; ++py) {
      const double frow = filter.eval_1d(sp.x.y - (py + 0.5));
      for (int px = px0; px <= px1; ++px) {
        const double f = frow * fcol[px - px0] * filter.inv_integral2();
        if (f > 0)
          for (int k = 0; k < K; ++k) gradients[k].set(px, py, gradients[k].get(px, py) + sp.jump[k] * f);
      }
    }
  };
  auto run_chunk = [&](uint64_t k, ChunkSplats& out) {
    uint64_t local_rays = 0, local_nonfinite[N > 0 ? N : 1] = {};
    GradientScratch& scratch = GradientScratch::local();
    if constexpr (kAdjoint) scratch.clear();
    for (uint64_t s = k * chunk; s < std::min(total, (k + 1) * chunk); ++s) {
      const SampleRng rng(seed, s, 0, Stream::kEdge);
      const ProjectedEdge& pe = sampler.pick(rng.get(0));
      const MeshEdge& e = set.edges[pe.edge];
      const double t = rng.get(1);
      const Vec2d x{pe.a.x + t * (pe.b.x - pe.a.x), pe.a.y + t * (pe.b.y - pe.a.y)};
      // Unit image-space normal of the edge; side A is x − δn, side B is x + δn.
      const Vec2d n{-(pe.b.y - pe.a.y) / pe.length, (pe.b.x - pe.a.x) / pe.length};
      // Image-space velocity of the edge point, from the Jet positions of its endpoints.
      const Mesh& mesh = scene.meshes[e.mesh];
      const double alpha = segment_parameter_on_ray(c0.origin, camera_direction(c0, cam, x.x, x.y),
                                                    mesh.positions[e.v0], mesh.positions[e.v1]);
      const auto& P = state.positions[e.mesh];
      const Vec3<T> X = P[e.v0] + (P[e.v1] - P[e.v0]) * T(alpha);
      T fx, fy, cos_theta;
      if (!film_position(state.camera, cam, X - state.camera.origin, fx, fy, cos_theta)) continue;
      double vn[N > 0 ? N : 1];
      bool moves = false;
      // The adjoint pass: v_n for every parameter at once, as the partials of a T of value zero.
      const T vn_partials = kAdjoint ? tangent(fx) * n.x + tangent(fy) * n.y : T(0.0);
      if constexpr (kAdjoint) moves = has_derivative(vn_partials);
      for (int k = 0; k < K; ++k) moves |= (vn[k] = derivative(fx, k) * n.x + derivative(fy, k) * n.y) != 0;
      // An edge that does not move (a still mesh seen by a still camera) adds (L_A − L_B) · 0: its side
      // paths are not traced. Without this, the Fig. 6 scene's floor border, which takes half of the
      // samples, costs as much as the moving sphere's outline.
      if (!moves) continue;
      const double delta = 1e-4;  // pixels
      // Both sides with the same random numbers, traced together.
      const SampleRng path_rng[2] = {SampleRng(seed, s, 1, Stream::kEdge),
                                     SampleRng(seed, s, 1, Stream::kEdge)};
      Vec3d origin[2], dir[2];
      for (int side = 0; side < 2; ++side) {
        const double sign = side == 0 ? -1.0 : 1.0;
        origin[side] = c0.origin;
        dir[side] = camera_direction(c0, cam, x.x + sign * delta * n.x, x.y + sign * delta * n.y);
      }
      Color L[2];
      tracer.radiance(origin, dir, path_rng, 2, L, local_rays);
      // dI/dθ = ∫ filter · (L_A − L_B) · v_n dℓ: moving towards +n, the edge turns B-side points into A.
      if constexpr (kAdjoint) {
        // Σ over the pixels the sample reaches of filter · ⟨A, L_A − L_B⟩, times each parameter's v_n.
        const Color jump = (L[0] - L[1]) * weight;
        const Image& a = *adjoint->target.adjoint;
        const int px0 = std::max(0, int(std::floor(x.x - r))), px1 = std::min(cam.width - 1, int(x.x + r));
        const int py0 = std::max(0, int(std::floor(x.y - r))), py1 = std::min(cam.height - 1, int(x.y + r));
        double weighted = 0;
        for (int py = py0; py <= py1; ++py) {
          const double frow = filter.eval_1d(x.y - (py + 0.5));
          for (int px = px0; px <= px1; ++px) {
            const double f = frow * filter.eval_1d(x.x - (px + 0.5)) * filter.inv_integral2();
            if (f > 0) weighted += f * dot(a.get(px, py), jump);
          }
        }
        for (const Partial& p : vn_partials.v) {
          if (std::isfinite(weighted * p.d))
            scratch.add(p.index, weighted * p.d);
          else
            nonfinite_partial->add(p.index);
        }
        continue;
      }
      Splat sp{x, {}};
      for (int k = 0; k < K; ++k) {
        sp.jump[k] = (L[0] - L[1]) * (vn[k] * weight);
        if (!all_finite(sp.jump[k])) ++local_nonfinite[k], sp.jump[k] = Color(0.0);
      }
      // One record per band of rows the filter footprint reaches; the pass over bands splats it.
      const int py0 = std::max(0, int(std::floor(x.y - r))), py1 = std::min(cam.height - 1, int(x.y + r));
      for (int band = py0 / band_rows; band <= py1 / band_rows; ++band) out[band].push_back(sp);
    }
    rays += local_rays;
    for (int k = 0; k < N; ++k) nonfinite[k] += local_nonfinite[k];
    if constexpr (kAdjoint) parts.set(k, scratch.take());
  };
  // Wave w's chunks (w < waves) into buffer w % 2.
  const uint64_t waves = (chunks + wave - 1) / wave;
  auto trace_wave = [&](uint64_t w) {
    if (w >= waves) return;
    std::vector<ChunkSplats>& buffer = splats[w % 2];
    tbb::parallel_for(uint64_t(0), std::min(wave, chunks - w * wave), [&](uint64_t i) {
      for (auto& band : buffer[i]) band.clear();
      run_chunk(w * wave + i, buffer[i]);
    });
  };
  auto apply_wave = [&](uint64_t w) {
    const std::vector<ChunkSplats>& buffer = splats[w % 2];
    const uint64_t count = std::min(wave, chunks - w * wave);
    tbb::parallel_for(0, bands, [&](int b) {
      const int row0 = b * band_rows, row1 = std::min(cam.height, row0 + band_rows);
      for (uint64_t i = 0; i < count; ++i)
        for (const Splat& sp : buffer[i][b]) splat(sp, row0, row1);
    });
  };
  with_thread_limit(tiles.threads, [&] {
    trace_wave(0);
    for (uint64_t w = 0; w < waves; ++w)
      tbb::parallel_invoke([&] { apply_wave(w); }, [&] { trace_wave(w + 1); });
  });
  RenderStats pass;
  pass.rays = rays;
  for (int k = 0; k < K; ++k) pass.nonfinite_derivative.push_back(nonfinite[k]);
  if constexpr (kAdjoint) {
    parts.add_to(*adjoint->gradient, 1.0);
    pass.nonfinite_derivative = nonfinite_partial->counts();
  }
  stats.add(pass);
}

#define VG_PRIMARY_BOUNDARY(N)                                                                               \
  template void add_primary_boundary<Jet<N>>(                                                                \
      const Scene&, const EdgeSet&, const SceneState<Jet<N>>&, const SceneState<double>&, const Accel&, int, \
      uint64_t, const TileOptions&, std::span<Image>, RenderStats&, const AdjointSink*);
VG_PRIMARY_BOUNDARY(1)
VG_PRIMARY_BOUNDARY(4)
VG_PRIMARY_BOUNDARY(16)
#undef VG_PRIMARY_BOUNDARY
template void add_primary_boundary<Sparse>(const Scene&, const EdgeSet&, const SceneState<Sparse>&,
                                           const SceneState<double>&, const Accel&, int, uint64_t,
                                           const TileOptions&, std::span<Image>, RenderStats&,
                                           const AdjointSink*);

}  // namespace vg
