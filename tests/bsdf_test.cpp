// Physical properties of the BSDFs: reciprocity (generalised, with the squared index ratio, for the
// dielectric's transmission), energy conservation of the sample weights, consistency of sample() with eval()
// integrated by quadrature, and forward-mode derivatives with respect to the roughness.
#include "render/bsdf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/rng.h"

namespace vg {
namespace {

constexpr uint64_t kSeed = 0xb5dfULL;

Vec3d direction_from(double z, double phi) {
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3d uniform_direction(const SampleRng& rng, uint32_t d) {
  return direction_from(1 - 2 * rng.get(d), 2 * kPi * rng.get(d + 1));
}

constexpr double kGlX[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
constexpr double kGlW[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};

using SphereIntegrand = std::function<Vec3d(double z, double phi)>;

Vec3d gl_cell(const SphereIntegrand& f, double x0, double x1, double y0, double y1) {
  const double hx = 0.5 * (x1 - x0), hy = 0.5 * (y1 - y0), cx = x0 + hx, cy = y0 + hy;
  Vec3d sum;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) sum += f(cx + hx * kGlX[a], cy + hy * kGlX[b]) * (kGlW[a] * kGlW[b]);
  return sum * (hx * hy);
}

Vec3d adaptive_cell(const SphereIntegrand& f, double x0, double x1, double y0, double y1, const Vec3d& whole,
                    double tol, int depth) {
  const double mx = 0.5 * (x0 + x1), my = 0.5 * (y0 + y1);
  const Vec3d q[4] = {gl_cell(f, x0, mx, y0, my), gl_cell(f, mx, x1, y0, my), gl_cell(f, x0, mx, my, y1),
                      gl_cell(f, mx, x1, my, y1)};
  const Vec3d sum = q[0] + q[1] + q[2] + q[3], d = sum - whole;
  if (depth == 0 || std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) <= tol) return sum;
  return adaptive_cell(f, x0, mx, y0, my, q[0], tol / 2, depth - 1) +
         adaptive_cell(f, mx, x1, y0, my, q[1], tol / 2, depth - 1) +
         adaptive_cell(f, x0, mx, my, y1, q[2], tol / 2, depth - 1) +
         adaptive_cell(f, mx, x1, my, y1, q[3], tol / 2, depth - 1);
}

/// ∫ f(w) dω over the sphere (three components at once) by adaptive cubature in (cos θ, φ): a 20 × 24 grid
/// of cells with the horizon and the `jumps` (cos θ values where f is discontinuous) as cell edges, each
/// refined as a quadtree of 4 × 4 Gauss–Legendre cells to an absolute tolerance of about `tol` overall.
/// (BSDF lobes at grazing angles are much narrower in φ than a fixed grid resolves.)
Vec3d integrate_sphere(const std::function<Vec3d(const Vec3d&)>& f, std::vector<double> jumps = {},
                       double tol = 1e-5) {
  std::vector<double> edges;
  for (int k = 0; k <= 20; ++k) edges.push_back(-1 + 0.1 * k);
  edges[10] = 0;
  for (double x : jumps)
    if (x > -1 && x < 1) edges.push_back(x);
  std::sort(edges.begin(), edges.end());
  const int n_phi = 24;
  const double cell_tol = tol / double(edges.size() * n_phi);
  SphereIntegrand g = [&](double z, double phi) { return f(direction_from(z, phi)); };
  Vec3d sum;
  for (size_t c = 0; c + 1 < edges.size(); ++c)
    for (int j = 0; j < n_phi; ++j) {
      const double z0 = edges[c], z1 = edges[c + 1], p0 = 2 * kPi * j / n_phi, p1 = 2 * kPi * (j + 1) / n_phi;
      if (z1 - z0 < 1e-12) continue;
      sum += adaptive_cell(g, z0, z1, p0, p1, gl_cell(g, z0, z1, p0, p1), cell_tol, 12);
    }
  return sum;
}

/// Where the dielectric's pdf and eval jump (see SamplingBsdf): the generalised half vector etap wi + wo
/// turns horizontal at wi.z = -wo.z / etap, and D(m) does not vanish as m.z -> 0+.
std::vector<double> dielectric_jumps(const Vec3d& wo, double ior) {
  return {wo.z > 0 ? -wo.z / ior : -wo.z * ior};
}

/// Directional albedo of the white GGX conductor at normal incidence, from a 1-D integral independent of
/// Bsdf: with t = tan² θm, the visible-normal density at normal incidence is α² / (α² + t)² dt, the reflected
/// direction has tan² θi = 4t / (1 - t)² and survives only for t < 1; substituting x = t / (α² + t):
/// E = ∫_0^{1 / (1 + α²)} G1(θi(x)) dx.
double conductor_albedo_normal_incidence(double alpha) {
  const double a2 = alpha * alpha, x_max = 1 / (1 + a2);
  const int n = 2000;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) {
      const double x = x_max * (i + 0.5 + 0.5 * kGlX[k]) / n;
      const double t = a2 * x / (1 - x);
      const double tan2_i = 4 * t / ((1 - t) * (1 - t));
      sum += 0.5 * kGlW[k] * 2 / (1 + std::sqrt(1 + a2 * tan2_i));
    }
  return sum * x_max / n;
}

MaterialState<double> make_material(double roughness, double ior = 1.5,
                                    Vec3d specular = Vec3d(1.0, 0.8, 0.6)) {
  MaterialState<double> m;
  m.albedo = Vec3d(0.8, 0.5, 0.2);
  m.specular = specular;
  m.roughness = roughness;
  m.ior = ior;
  return m;
}

/// Relative comparison, with an absolute floor far below any value that matters (where 1 - F cancels near
/// the critical angle, values of ~1e-11 agree only to ~1e-7 relative).
bool near_rel(double a, double b, double rel) {
  return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + 1e-15;
}

// ---------------------------------------------------------------------------------------------------------
// Reciprocity. Bsdf::eval(wo, wi) = f(wo, wi) |cos θi|.

Vec3d f_of(const Bsdf<double>& bsdf, const Vec3d& wo, const Vec3d& wi) {
  return bsdf.eval(wo, wi) / std::abs(wi.z);
}

void check_reflection_reciprocity(MaterialType type, const MaterialState<double>& state,
                                  const std::string& name) {
  const Bsdf<double> bsdf(type, state);
  int nonzero = 0;
  for (int i = 0; i < 20000; ++i) {
    SampleRng rng(kSeed, 1, i);
    Vec3d wo = uniform_direction(rng, 0), wi = uniform_direction(rng, 2);
    if (type != MaterialType::kRoughDielectric) {
      // Two-sided materials are evaluated in the frame flipped towards wo: only the upper hemisphere.
      wo.z = std::abs(wo.z), wi.z = std::abs(wi.z);
    } else if (wo.z * wi.z < 0) {
      wi.z = -wi.z;  // reflection: same side (both outside or both inside)
    }
    const Vec3d a = f_of(bsdf, wo, wi), b = f_of(bsdf, wi, wo);
    if (max_component(a) > 0) ++nonzero;
    for (int c = 0; c < 3; ++c)
      ASSERT_TRUE(near_rel(a[c], b[c], 1e-9))
          << name << ": f(wo, wi) = " << a[c] << " but f(wi, wo) = " << b[c] << " (wo.z " << wo.z << ", wi.z "
          << wi.z << ")";
  }
  EXPECT_GT(nonzero, 15000) << name;
}

TEST(BsdfReciprocity, Diffuse) {
  check_reflection_reciprocity(MaterialType::kDiffuse, make_material(0.5), "diffuse");
}

TEST(BsdfReciprocity, RoughConductor) {
  for (double alpha : {0.05, 0.3, 1.0})
    check_reflection_reciprocity(MaterialType::kRoughConductor, make_material(alpha),
                                 "roughconductor alpha " + std::to_string(alpha));
}

TEST(BsdfReciprocity, RoughDielectricReflection) {
  for (double alpha : {0.05, 0.3, 1.0})
    check_reflection_reciprocity(MaterialType::kRoughDielectric, make_material(alpha),
                                 "roughdielectric reflection alpha " + std::to_string(alpha));
}

TEST(BsdfReciprocity, RoughDielectricTransmissionGeneralised) {
  // eval() is the radiance BTDF (it divides by etap² = (n_wi / n_wo)²), for which Veach's generalised
  // reciprocity reads f(wo, wi) / n_wo² = f(wi, wo) / n_wi², i.e. f(wi, wo) = f(wo, wi) · (n_wi / n_wo)².
  for (double ior : {1.5, 2.4})
    for (double alpha : {0.05, 0.3, 1.0}) {
      const MaterialState<double> state = make_material(alpha, ior);
      const Bsdf<double> bsdf(MaterialType::kRoughDielectric, state);
      int nonzero = 0;
      for (int i = 0; i < 20000; ++i) {
        SampleRng rng(kSeed, 2, i);
        Vec3d wo = uniform_direction(rng, 0), wi = uniform_direction(rng, 2);
        if (wo.z * wi.z > 0) wi.z = -wi.z;  // transmission: opposite sides
        const double n_wo = wo.z > 0 ? 1.0 : ior, n_wi = wi.z > 0 ? 1.0 : ior;
        const Vec3d a = f_of(bsdf, wo, wi), b = f_of(bsdf, wi, wo);
        if (a.x > 0) ++nonzero;
        const double expected = a.x * (n_wi / n_wo) * (n_wi / n_wo);
        // Conditioning: near a microfacet's critical angle one side computes cos θt = sqrt(1 - sin² θt) from
        // a difference of nearly equal numbers, with relative error ~1e-16 / cos² θt.
        Vec3d m = normalize(wi * (n_wi / n_wo) + wo);
        const double c = std::max(std::min(std::abs(dot(wo, m)), std::abs(dot(wi, m))), 1e-300);
        const double rel = 1e-9 + 1e-15 / (c * c);
        ASSERT_TRUE(near_rel(b.x, expected, rel))
            << "ior " << ior << " alpha " << alpha << ": f(wi, wo) = " << b.x
            << ", f(wo, wi) (n_wi/n_wo)² = " << expected << " (wo.z " << wo.z << ", wi.z " << wi.z << ")";
      }
      // Back-facing microfacet configurations have no density (most pairs when smooth); enough remain.
      EXPECT_GT(nonzero, 2000) << "ior " << ior << " alpha " << alpha;
    }
}

// ---------------------------------------------------------------------------------------------------------
// Energy and consistency of sample() with eval().

struct WeightStats {
  Vec3d mean, sigma;  ///< of the per-sample weight (invalid samples count as 0), and of the mean
  Vec3d mean_energy, sigma_energy;  ///< dielectric: transmission weights times etap² (importance albedo)
};

WeightStats sample_weights(const Bsdf<double>& bsdf, const MaterialState<double>& m, const Vec3d& wo, int n,
                           uint64_t stream) {
  Vec3d s1, s2, e1, e2;
  for (int i = 0; i < n; ++i) {
    SampleRng rng(kSeed, stream, i);
    BsdfSample<double> s = bsdf.sample(wo, rng.get(0), rng.get(1), rng.get(2));
    if (!s.valid) continue;
    Vec3d e = s.weight;
    if (wo.z * s.wi.z < 0) {
      const double etap = wo.z > 0 ? m.ior : 1 / m.ior;
      e = e * (etap * etap);
    }
    s1 += s.weight, s2 += s.weight * s.weight, e1 += e, e2 += e * e;
  }
  WeightStats w;
  for (int c = 0; c < 3; ++c) {
    w.mean[c] = s1[c] / n;
    w.sigma[c] = std::sqrt(std::max(0.0, s2[c] / n - w.mean[c] * w.mean[c]) / n);
    w.mean_energy[c] = e1[c] / n;
    w.sigma_energy[c] = std::sqrt(std::max(0.0, e2[c] / n - w.mean_energy[c] * w.mean_energy[c]) / n);
  }
  return w;
}

const double kCosines[] = {0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 1.0};

TEST(BsdfEnergy, DiffuseAlbedo) {
  const MaterialState<double> m = make_material(0.5);
  const Bsdf<double> bsdf(MaterialType::kDiffuse, m);
  for (double ct : kCosines) {
    const Vec3d wo = direction_from(ct, 0.4);
    WeightStats w = sample_weights(bsdf, m, wo, 20000, 10);
    const Vec3d quad = integrate_sphere([&](const Vec3d& wi) { return bsdf.eval(wo, wi); });
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(w.mean[c], m.albedo[c], 3 * w.sigma[c] + 1e-12) << "cos_o " << ct << " channel " << c;
      EXPECT_NEAR(quad[c], m.albedo[c], 1e-5) << "cos_o " << ct << " channel " << c;
    }
  }
}

TEST(BsdfEnergy, RoughConductorConservesEnergy) {
  uint64_t stream = 20;
  for (double alpha : {0.05, 0.3, 0.8}) {
    const MaterialState<double> m = make_material(alpha);  // specular (1, 0.8, 0.6)
    const Bsdf<double> bsdf(MaterialType::kRoughConductor, m);
    for (double ct : kCosines) {
      const Vec3d wo = direction_from(ct, 0.4);
      const std::string where = "alpha " + std::to_string(alpha) + " cos_o " + std::to_string(ct);
      WeightStats w = sample_weights(bsdf, m, wo, 100000, stream++);
      // The mean sample weight must be ∫ eval dω, in every channel (Schlick with f0 < 1 makes the Fresnel
      // term vary over the lobe).
      const Vec3d quad = integrate_sphere([&](const Vec3d& wi) { return bsdf.eval(wo, wi); });
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(w.mean[c], 1 + 3 * w.sigma[c]) << where << " channel " << c;
        EXPECT_LE(quad[c], 1.0) << where << " channel " << c;
        EXPECT_NEAR(w.mean[c], quad[c], 0.01 * quad[c] + 3 * w.sigma[c])
            << "sample() vs ∫ eval: " << where << " channel " << c;
      }
    }
  }
}

TEST(BsdfEnergy, WhiteConductorAlbedoAtNormalIncidence) {
  // Compared with the independent 1-D integral: by sampling, and by quadrature of eval.
  for (double alpha : {0.05, 0.3, 0.8}) {
    const MaterialState<double> m = make_material(alpha, 1.5, Vec3d(1.0));
    const Bsdf<double> bsdf(MaterialType::kRoughConductor, m);
    const Vec3d wo(0, 0, 1);
    const double expected = conductor_albedo_normal_incidence(alpha);
    WeightStats w = sample_weights(bsdf, m, wo, 200000, 40);
    EXPECT_NEAR(w.mean.x, expected, 3 * w.sigma.x + 1e-9) << "alpha " << alpha;
    EXPECT_NEAR(integrate_sphere([&](const Vec3d& wi) { return bsdf.eval(wo, wi); }).x, expected, 1e-4)
        << "alpha " << alpha;
    if (alpha <= 0.05) {
      EXPECT_GT(w.mean.x, 0.95);
    }
  }
  // Sanity of the reference itself: no loss when smooth, ~8% lost to microfacets steeper than 45° at 0.3.
  EXPECT_NEAR(conductor_albedo_normal_incidence(1e-4), 1.0, 1e-6);
  EXPECT_NEAR(conductor_albedo_normal_incidence(0.3), 0.877, 0.01);
}

TEST(BsdfEnergy, RoughDielectricConservesEnergy) {
  uint64_t stream = 50;
  for (double alpha : {0.1, 0.5})
    for (double sign : {1.0, -1.0})
      for (double ct : kCosines) {
        const MaterialState<double> m = make_material(alpha, 1.5);
        const Bsdf<double> bsdf(MaterialType::kRoughDielectric, m);
        const Vec3d wo = direction_from(sign * ct, 0.4);
        const std::string where = "alpha " + std::to_string(alpha) + " cos_o " + std::to_string(sign * ct);
        const double etap = wo.z > 0 ? m.ior : 1 / m.ior;  // n_wi / n_wo for transmission
        WeightStats w = sample_weights(bsdf, m, wo, 100000, stream++);
        // Reflected plus transmitted energy (transmission weights are radiance, scaled by 1 / etap²).
        EXPECT_LE(w.mean_energy.x, 1 + 3 * w.sigma_energy.x) << where;
        // The mean sample weight must match eval integrated over the sphere, both as radiance throughput
        // and energy-weighted (transmission times etap²).
        const Vec3d quad = integrate_sphere(
            [&](const Vec3d& wi) {
              const double v = bsdf.eval(wo, wi).x;
              return Vec3d(v, v * (wo.z * wi.z < 0 ? etap * etap : 1.0), 0.0);
            },
            dielectric_jumps(wo, m.ior));
        EXPECT_NEAR(w.mean.x, quad.x, 0.01 * quad.x + 3 * w.sigma.x) << "sample() vs ∫ eval: " << where;
        EXPECT_NEAR(w.mean_energy.x, quad.y, 0.01 * quad.y + 3 * w.sigma_energy.x) << "energy: " << where;
        EXPECT_LE(quad.y, 1.0) << where;
        // A nearly smooth interface loses little away from grazing angles (Smith G2 / G1 < 1, and reflections
        // off steep microfacets that leave through the wrong side).
        if (alpha <= 0.1 && ct >= 0.5) {
          EXPECT_GT(w.mean_energy.x, 0.95) << where;
        }
      }
}

TEST(BsdfEnergy, RoughDielectricSplitsLikeFresnelAtNormalIncidence) {
  // Nearly smooth, normal incidence from outside: reflection ~ F(0) = ((1.5 - 1) / 2.5)² = 0.04, the rest is
  // transmitted, and the transmitted radiance is compressed by 1 / 1.5².
  const MaterialState<double> m = make_material(0.02, 1.5);
  const Bsdf<double> bsdf(MaterialType::kRoughDielectric, m);
  const int n = 200000;
  double r = 0, t = 0;
  for (int i = 0; i < n; ++i) {
    SampleRng rng(kSeed, 70, i);
    BsdfSample<double> s = bsdf.sample(Vec3d(0, 0, 1), rng.get(0), rng.get(1), rng.get(2));
    if (!s.valid) continue;
    (s.wi.z > 0 ? r : t) += s.weight.x;
  }
  r /= n, t /= n;
  EXPECT_NEAR(r, 0.04, 0.002);
  EXPECT_NEAR(t, 0.96 / 2.25, 0.005);
}

// ---------------------------------------------------------------------------------------------------------
// Forward-mode derivative with respect to the roughness.

TEST(BsdfDerivative, RoughnessJetMatchesCentralDifference) {
  int checked = 0;
  for (MaterialType type : {MaterialType::kRoughConductor, MaterialType::kRoughDielectric})
    for (double alpha : {0.05, 0.3, 0.8})
      for (int i = 0; i < 200; ++i) {
        SampleRng rng(kSeed, 60, i);
        Vec3d wo = uniform_direction(rng, 0), wi = uniform_direction(rng, 2);
        if (type == MaterialType::kRoughConductor) wo.z = std::abs(wo.z), wi.z = std::abs(wi.z);
        MaterialState<Dual> md;
        md.albedo = Vec3<Dual>(Vec3d(0.8, 0.5, 0.2));
        md.specular = Vec3<Dual>(Vec3d(1.0, 0.8, 0.6));
        md.roughness = seed_variable<Dual>(alpha, 0);
        md.ior = Dual(1.5);
        const Bsdf<Dual> bd(type, md);
        const Vec3<Dual> jet = bd.eval(Vec3<Dual>(wo), Vec3<Dual>(wi));
        const double h = 1e-5 * alpha;
        const MaterialState<double> mp = make_material(alpha + h), mm = make_material(alpha - h);
        const Vec3d fp = Bsdf<double>(type, mp).eval(wo, wi), fm = Bsdf<double>(type, mm).eval(wo, wi);
        for (int c = 0; c < 3; ++c) {
          const double fd = (fp[c] - fm[c]) / (2 * h), ad = derivative(jet[c], 0);
          if (value(jet[c]) == 0) continue;
          EXPECT_NEAR(ad, fd, 1e-5 * std::abs(fd) + 1e-9 * value(jet[c]) / alpha)
              << "type " << int(type) << " alpha " << alpha << " wo.z " << wo.z << " wi.z " << wi.z;
          if (c == 0 && std::abs(ad) > 1e-3 * value(jet[c])) ++checked;
        }
      }
  EXPECT_GT(checked, 500);
}

}  // namespace
}  // namespace vg
