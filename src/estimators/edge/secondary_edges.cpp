#include "estimators/edge/secondary_edges.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "core/rng.h"
#include "estimators/edge/edge_tree.h"
#include "render/camera.h"
#include "render/emitters.h"
#include "render/path_tracer.h"
#include "render/render_image.h"

namespace vg {

namespace {

double arc_between(const Vec3d& a, const Vec3d& b) { return std::acos(std::clamp(dot(a, b), -1.0, 1.0)); }

// The point of segment v0 → v1 seen from x in direction w (closest points of the two lines).
Vec3d point_on_edge_towards(const Vec3d& x, const Vec3d& w, const Vec3d& v0, const Vec3d& v1) {
  const Vec3d e = v1 - v0, r = v0 - x;
  const double a = dot(e, e), b = dot(e, w), c = dot(w, w), d = dot(e, r), f = dot(w, r);
  const double denom = a * c - b * b;
  const double t = std::abs(denom) > 1e-300 ? std::clamp((b * f - c * d) / denom, 0.0, 1.0) : 0.5;
  return v0 + e * t;
}

// The light-sampled share of the emission a side ray from x meets, as a velocity. Next-event estimation
// integrates an area emitter over its surface at points that move with it (fixed barycentrics, emitters.h),
// so what a jump in its integrand adds to the derivative moves with the edge relative to those points:
// w_L E (v_n − v_y) rather than w_L E v_n, where v_y is the normal velocity on the sphere at x of the point
// the ray hit. (The BSDF-sampled share w_B E is over directions at x and moves with the edge: v_n.) On the
// light's own outline the point moves with the edge, v_y = v_n, and only w_B E remains; behind a still
// occluder, a moving light gives v_n = 0 and −w_L E v_y alone. Adds w_L E ρ v_y[k] · sign to share[k];
// nothing off area emitters.
template <class T>
void add_light_share(const Scene& scene, const SceneState<T>& state, const SceneState<double>& state0,
                     const RayHit& first, const Vec3d& origin, const Vec3d& w, const Vec3d& x0,
                     const Vec3<T>& x, const Vec3d& m, double bsdf_pdf, const Color& rho, double sign, int K,
                     Color* share, Vec3<T>& share_partials) {
  if (!first.hit()) return;
  const int index = scene.meshes[first.mesh].emitter;
  if (index < 0 || !scene.emitters[index].is_area()) return;
  const Emitter& e = scene.emitters[index];
  const SurfaceHit<double> y0 = reintersect(scene, state0, first.mesh, first.triangle, origin, w);
  const Color E = area_radiance(e, state0.emitters[index], y0, -w);
  const Vec3d to_light = y0.p - x0;
  const double dist2 = dot(to_light, to_light), cos_light = -dot(y0.ng, to_light) / std::sqrt(dist2);
  // Next-event estimation does not sample what it would see this close to grazing (emitters.h).
  if (!(max_component(E) > 0) || !(cos_light > kMinLightCosine)) return;
  const double w_light = power_heuristic(area_emitter_pdf(scene, e, y0, dist2, cos_light), bsdf_pdf);
  const Vec3<T> y = surface_point(scene, state, first.mesh, first.triangle, T(y0.b1), T(y0.b2)).p;
  const Vec3<T> wy = normalize(y - x);
  const Color weighted = rho * E * (w_light * sign);
  if constexpr (is_sparse_v<T>) {  // every parameter's v_y at once, as the partials of a T of value zero
    const T v_y = tangent(wy.x) * m.x + tangent(wy.y) * m.y + tangent(wy.z) * m.z;
    share_partials += Vec3<T>(v_y * weighted.x, v_y * weighted.y, v_y * weighted.z);
  }
  for (int k = 0; k < K; ++k) {
    const double v_y = m.x * derivative(wy.x, k) + m.y * derivative(wy.y, k) + m.z * derivative(wy.z, k);
    share[k] += weighted * v_y;
  }
}

// Dimensions of the secondary pass's own stream, per vertex.
constexpr uint32_t kEdgeDimsPerVertex = 16;
constexpr uint32_t kEdgePick = 0, kEdgeArc = 1;

}  // namespace

void EdgeArcs::build(const Scene& scene, const EdgeSet& set, const Vec3d& x, const Vec3d* above) {
  edge.clear();
  cdf.clear();
  total = 0;
  for (size_t i = 0; i < set.edges.size(); ++i) {
    const double arc = discontinuity_arc(set.edges[i], scene.meshes[set.edges[i].mesh], x, above);
    if (arc <= 0) continue;
    total += arc;
    edge.push_back(int(i));
    cdf.push_back(total);
  }
  for (double& c : cdf) c /= total;
}

size_t EdgeArcs::pick(double u) const {
  return std::min(edge.size() - 1, size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()));
}

template <class T>
void add_secondary_boundary(const Scene& scene, const EdgeSet& set, const EdgeTree* tree,
                            const SceneState<T>& state, const SceneState<double>& state0, const Accel& accel,
                            int samples_per_pixel, uint64_t seed, const TileOptions& tiles,
                            std::span<Image> gradients, RenderStats& stats, const AdjointSink* adjoint) {
  constexpr int N = derivative_count<T>::value;
  constexpr bool kAdjoint = is_sparse_v<T>;
  static constexpr int kSlots = N > 0 ? N : 1;  // array sizes (T = Sparse has no fixed number)
  if (kAdjoint != (adjoint != nullptr) || (kAdjoint && !gradients.empty()))
    throw std::logic_error("add_secondary_boundary: an adjoint sink, and no images, go with T = Sparse only");
  const int K = int(gradients.size());
  if (set.edges.empty() || samples_per_pixel <= 0) return;
  const Camera& cam = scene.camera;
  const PixelFilter filter(cam.filter);
  const PathTracer<double> tracer(scene, state0, accel, filter);
  const int max_depth = scene.render.max_depth;
  // A moving area light moves behind every edge, still ones too (add_light_share).
  bool light_moves = false;
  const std::vector<char> moving = moving_meshes(state);
  for (const Emitter& e : scene.emitters) light_moves |= e.is_area() && moving[e.mesh];
  TileOptions t = tiles;
  t.label = "edge secondary";
  // Each sample returns its boundary terms as the derivative components of a T of value zero, so that the
  // pixel loop sums them and drops non-finite ones component by component.
  RenderOutput out = render_samples<T>(
      scene, samples_per_pixel, t,
      [&](int px, int py, uint64_t pixel, int s, uint64_t& rays) {
        thread_local EdgeArcs arcs;
        const SampleRng rng(seed, pixel, s, Stream::kSecondaryEdge);
        PixelFilter::Sample fs = filter.sample(rng.get(dims::kFilterX), rng.get(dims::kFilterY));
        Vec3d origin = state0.camera.origin,
              dir = camera_direction(state0.camera, cam, px + 0.5 + fs.dx, py + 0.5 + fs.dy);
        Vec3<T> origin_dual = state.camera.origin;
        Color beta(fs.weight);
        Vec3<T> sum;
        for (int depth = 0; depth + 2 <= max_depth; ++depth) {
          ++rays;
          const RayHit rh = accel.intersect(origin, dir);
          if (!rh.hit()) break;
          const Mesh& mesh = scene.meshes[rh.mesh];
          if (mesh.material < 0) break;
          const SurfaceHit<double> hit = reintersect(scene, state0, rh.mesh, rh.triangle, origin, dir);
          // x(θ): the vertex slides along the (detached) ray with its moving surface, as in naive AD.
          const Vec3<T> x = reintersect(scene, state, rh.mesh, rh.triangle, origin_dual, Vec3<T>(dir)).p;
          const Bsdf<double> bsdf(scene.materials[mesh.material].type, state0.materials[mesh.material], hit.u,
                                  hit.v);
          const ShadingFrame<double> sf = shading_frame(bsdf, hit, -dir);
          const uint32_t base = dims::kFirstBounce + depth * kEdgeDimsPerVertex;
          const Vec3d reflecting_side = sf.ng;
          const Vec3d* above = bsdf.two_sided() ? &reflecting_side : nullptr;
          // One edge and its probability: from the hierarchy, or (the reference) by arc length over a scan.
          int edge_index = -1;
          double edge_pdf = 0;
          if (tree) {
            const bool diffuse = scene.materials[mesh.material].type == MaterialType::kDiffuse;
            const EdgeTree::Pick pick = tree->sample(hit.p, above, rng.get(base + kEdgePick), diffuse);
            edge_index = pick.edge, edge_pdf = pick.pdf;
          } else {
            arcs.build(scene, set, hit.p, above);
            if (!arcs.edge.empty()) {
              const size_t k = arcs.pick(rng.get(base + kEdgePick));
              edge_index = arcs.edge[k];
              edge_pdf = (k == 0 ? arcs.cdf[0] : arcs.cdf[k] - arcs.cdf[k - 1]);
            }
          }
          const MeshEdge* picked = edge_index >= 0 ? &set.edges[edge_index] : nullptr;
          const Vec3d* P0 = picked ? scene.meshes[picked->mesh].positions.data() : nullptr;
          // Only an edge that is a discontinuity seen from x contributes (the hierarchy's culling is
          // conservative).
          if (picked && edge_pdf > 0 && is_discontinuity(*picked, P0[picked->v0], hit.p)) {
            const MeshEdge& e = *picked;
            const Vec3d w0 = normalize(P0[e.v0] - hit.p), w1 = normalize(P0[e.v1] - hit.p);
            const double arc = arc_between(w0, w1), u = rng.get(base + kEdgeArc);
            // Uniform in arc length along the great circle from w0 to w1.
            const Vec3d w = normalize(w0 * (std::sin((1 - u) * arc) / std::sin(arc)) +
                                      w1 * (std::sin(u * arc) / std::sin(arc)));
            // Normal of the plane through x and the edge, and its motion: the circle moves along m by
            // −(∂m/∂θ)·ω.
            const auto& P = state.positions[e.mesh];
            const Vec3<T> m = normalize(cross(P[e.v0] - x, P[e.v1] - x));
            const Vec3d mv = value(m);
            double vn[kSlots] = {};
            // The light-sampled share moves wherever x or a light does, even across a still circle.
            bool moves = light_moves || has_derivative(x);
            // The adjoint pass: v_n for every parameter at once, as the partials of a T of value zero.
            const T vn_partials =
                kAdjoint ? -(tangent(m.x) * w.x + tangent(m.y) * w.y + tangent(m.z) * w.z) : T(0.0);
            if constexpr (kAdjoint) moves |= has_derivative(vn_partials);
            for (int k = 0; k < K; ++k)
              moves |= (vn[k] = -(derivative(m.x, k) * w.x + derivative(m.y, k) * w.y +
                                  derivative(m.z, k) * w.z)) != 0;
            if (moves && arc > 1e-12) {
              // The point on the edge in direction w, and points just either side of the edge's plane: side
              // rays aim at them, so the origin's offset from the surface cannot carry both to the same side.
              const Vec3d y = point_on_edge_towards(hit.p, w, P0[e.v0], P0[e.v1]);
              const double eps = 1e-5 * length(y - hit.p);
              const SampleRng side_rng(seed, pixel, uint64_t(s) * 64 + depth, Stream::kSecondaryEdge);
              // The sides the surface can reflect towards, their paths traced together (one packet, the
              // same random numbers): f[side] = ρ L.
              Color f[2], rho[2];
              Vec3d o[2], ws[2];
              const SampleRng rngs[2] = {side_rng, side_rng};
              int traced[2], count = 0;
              for (int side = 0; side < 2; ++side) {
                const Vec3d target = y + mv * (side == 0 ? -eps : eps);
                const Vec3d w_side = normalize(target - hit.p);
                f[side] = Color(0.0);
                if (!geometry_allows(bsdf, sf.ng, -dir, w_side)) continue;
                rho[side] = bsdf.eval(sf.wo, sf.frame.to_local(w_side));
                if (!(max_component(rho[side]) > 0)) continue;
                o[count] = sf.origin_towards(hit.p, w_side);
                ws[count] = normalize(target - o[count]);
                traced[count++] = side;
              }
              Color L[2];
              RayHit first[2];
              if (count > 0) tracer.radiance(o, ws, rngs, count, L, rays, depth + 1, first);
              Color share[kSlots] = {};
              Vec3<T> share_partials;
              for (int i = 0; i < count; ++i) {
                const int side = traced[i];
                f[side] = rho[side] * L[i];
                add_light_share(scene, state, state0, first[i], o[i], ws[i], hit.p, x, mv,
                                bsdf.pdf(sf.wo, sf.frame.to_local(ws[i])), rho[side], side == 0 ? 1.0 : -1.0,
                                K, share, share_partials);
              }
              // (f⁻ − f⁺) v_n / pdf, pdf per unit arc = P(edge) / arc, for every component, less the
              // light-sampled share's motion with the light.
              const Color jump = beta * (f[0] - f[1]);
              Vec3<T> term;
              if constexpr (kAdjoint) {
                const double per_arc = arc / edge_pdf;
                term = Vec3<T>(vn_partials * (jump.x * per_arc), vn_partials * (jump.y * per_arc),
                               vn_partials * (jump.z * per_arc)) -
                       Vec3<T>(share_partials.x * (beta.x * per_arc), share_partials.y * (beta.y * per_arc),
                               share_partials.z * (beta.z * per_arc));
              } else {
                for (int k = 0; k < K; ++k) {
                  Color t = jump * (vn[k] * arc / edge_pdf);
                  if (share[k].x != 0 || share[k].y != 0 || share[k].z != 0)
                    t -= beta * share[k] * (arc / edge_pdf);
                  term.x.v[k] = t.x, term.y.v[k] = t.y, term.z.v[k] = t.z;
                }
              }
              sum += term;
            }
          }
          // Continue the path by BSDF sampling (detached).
          BsdfSample<double> bs = bsdf.sample(sf.wo, rng.get(base + 2), rng.get(base + 3), rng.get(base + 4));
          if (!bs.valid) break;
          const Vec3d wi = sf.frame.to_world(bs.wi);
          if (!geometry_allows(bsdf, sf.ng, -dir, wi)) break;
          beta *= bs.weight;
          origin = sf.origin_towards(hit.p, wi);
          origin_dual = x + Vec3<T>(origin - hit.p);
          dir = wi;
        }
        return sum;
      },
      adjoint ? &adjoint->target : nullptr);
  if constexpr (kAdjoint) {
    for (size_t k = 0; k < out.gradient.size(); ++k) (*adjoint->gradient)[k] += out.gradient[k];
  } else {
    for (int k = 0; k < K; ++k) gradients[k] += out.derivatives[k];
    out.stats.nonfinite_derivative.resize(K);
  }
  stats.add(out.stats);
}

#define VG_SECONDARY_BOUNDARY(N)                                                                           \
  template void add_secondary_boundary<Jet<N>>(                                                            \
      const Scene&, const EdgeSet&, const EdgeTree*, const SceneState<Jet<N>>&, const SceneState<double>&, \
      const Accel&, int, uint64_t, const TileOptions&, std::span<Image>, RenderStats&, const AdjointSink*);
VG_SECONDARY_BOUNDARY(1)
VG_SECONDARY_BOUNDARY(4)
VG_SECONDARY_BOUNDARY(16)
#undef VG_SECONDARY_BOUNDARY
template void add_secondary_boundary<Sparse>(const Scene&, const EdgeSet&, const EdgeTree*,
                                             const SceneState<Sparse>&, const SceneState<double>&,
                                             const Accel&, int, uint64_t, const TileOptions&,
                                             std::span<Image>, RenderStats&, const AdjointSink*);

}  // namespace vg
