// Physical properties of the BSDFs: the microfacet distributions themselves (normalisation, Smith masking),
// reciprocity (generalised, with the squared index ratio, for the dielectric's transmission), energy
// conservation of the sample weights, consistency of sample() with eval() integrated by quadrature, and
// forward-mode derivatives with respect to the roughness. Each rough material is tested with GGX and with
// Beckmann.
#include "render/bsdf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

/// Beckmann's Smith Λ, transcribed here from its definition (checked against the masking integral by
/// BsdfMicrofacet.SmithG1MatchesTheMaskingIntegral): a = 1 / (α tan θ).
double beckmann_lambda(double tan2, double alpha) {
  if (tan2 <= 0) return 0;
  const double a = 1 / (alpha * std::sqrt(tan2));
  return (std::erf(a) - 1) / 2 + std::exp(-a * a) / (2 * a * std::sqrt(kPi));
}

/// The same albedo for Beckmann: D(m) cos θm dωm is the exponential density e^{−t/α²} dt / α² in t = tan² θm,
/// so with x = 1 − e^{−t/α²}: E = ∫_0^{1 − e^{−1/α²}} G1(θi(t(x))) dx, t = −α² ln(1 − x).
double beckmann_albedo_normal_incidence(double alpha) {
  const double a2 = alpha * alpha, x_max = -std::expm1(-1 / a2);
  const int n = 2000;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) {
      const double x = x_max * (i + 0.5 + 0.5 * kGlX[k]) / n;
      const double t = -a2 * std::log1p(-x);
      const double tan2_i = 4 * t / ((1 - t) * (1 - t));
      sum += 0.5 * kGlW[k] / (1 + beckmann_lambda(tan2_i, alpha));
    }
  return sum * x_max / n;
}

constexpr MicrofacetDistribution kGgx = MicrofacetDistribution::kGgx;
constexpr MicrofacetDistribution kBeckmann = MicrofacetDistribution::kBeckmann;

std::string name_of(MicrofacetDistribution d) { return d == kBeckmann ? "beckmann" : "ggx"; }

MaterialState<double> make_material(double roughness, double ior = 1.5, Vec3d specular = Vec3d(1.0, 0.8, 0.6),
                                    MicrofacetDistribution distribution = kGgx) {
  MaterialState<double> m;
  m.albedo = Vec3d(0.8, 0.5, 0.2);
  m.specular = specular;
  m.roughness = roughness;
  m.ior = ior;
  m.distribution = distribution;
  return m;
}

/// Relative comparison, with an absolute floor far below any value that matters (where 1 - F cancels near
/// the critical angle, values of ~1e-11 agree only to ~1e-7 relative).
bool near_rel(double a, double b, double rel) {
  return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + 1e-15;
}

// ---------------------------------------------------------------------------------------------------------
// The distributions.

TEST(BsdfMicrofacet, DistributionsAreNormalised) {
  // ∫ D(m) cos θm dωm = 1 (projected microfacet area = macro area), and D at the pole is 1 / (π α²) for both.
  double worst = 0;
  for (MicrofacetDistribution d : {kGgx, kBeckmann})
    for (double alpha : {0.05, 0.2, 0.5, 1.0}) {
      const Microfacet<double> mf{d, alpha};
      const double area =
          integrate_sphere([&](const Vec3d& m) { return Vec3d(mf.D(m) * std::max(0.0, m.z)); }, {}, 1e-7).x;
      EXPECT_NEAR(area, 1.0, 1e-6) << name_of(d) << " alpha " << alpha;
      worst = std::max(worst, std::abs(area - 1));
      EXPECT_NEAR(mf.D(Vec3d(0, 0, 1)), 1 / (kPi * alpha * alpha), 1e-12 / (alpha * alpha)) << name_of(d);
    }
  std::printf("[ measured ] |∫ D(m) cos θm dωm − 1| at most %.2g\n", worst);
  // Beckmann's shape at one point: tan θm = α gives D = e^{-1} / (π α² cos⁴ θm), cos² θm = 1 / (1 + α²).
  const double alpha = 0.3, c2 = 1 / (1 + alpha * alpha);
  const Vec3d m(std::sqrt(1 - c2), 0, std::sqrt(c2));
  const Microfacet<double> beckmann{kBeckmann, alpha};
  EXPECT_NEAR(beckmann.D(m), std::exp(-1.0) / (kPi * alpha * alpha * c2 * c2), 1e-12);
}

TEST(BsdfMicrofacet, SmithG1MatchesTheMaskingIntegral) {
  // Smith's masking is fixed by the projected area of the visible microfacets: ∫ D(m) ⟨wo, m⟩⁺ dωm =
  // cos θo (1 + Λ(wo)), i.e. G1(wo) = cos θo / ∫ D(m) ⟨wo, m⟩⁺ dωm, for any distribution of slopes.
  // Beckmann's closed form with erf against that integral. (GGX's D jumps at the horizon, across the cells of
  // this quadrature about wo; its Λ is checked through the albedo integrals below.)
  double worst = 0;
  const MicrofacetDistribution d = kBeckmann;
  for (double alpha : {0.1, 0.5, 1.0})
    for (double ct : {0.02, 0.1, 0.3, 0.6, 0.9, 1.0}) {
      const Microfacet<double> mf{d, alpha};
      const Vec3d wo = direction_from(ct, 0.7);
      // Integrated about wo as the pole, so that the kink of ⟨wo, m⟩⁺ is a cell edge (the horizon).
      const Frame<double> around_wo(wo);
      const double visible = integrate_sphere(
                                 [&](const Vec3d& local) {
                                   return Vec3d(mf.D(around_wo.to_world(local)) * std::max(0.0, local.z));
                                 },
                                 {}, 1e-7)
                                 .x;
      const double g1 = ct / visible;
      worst = std::max(worst, std::abs(mf.G1(wo) - g1) / g1);
      EXPECT_NEAR(mf.G1(wo), g1, 1e-7 * g1) << name_of(d) << " alpha " << alpha << " cos_o " << ct;
    }
  std::printf("[ measured ] Smith G1 vs masking integral: worst relative error %.2g\n", worst);
  // A known value: Λ = (erf(1) − 1) / 2 + 1 / (2 e √π) = 0.0251273 at a = 1 / (α tan θ) = 1.
  const double alpha = 0.5, tan_theta = 2, c = 1 / std::sqrt(1 + tan_theta * tan_theta);
  const Vec3d w(std::sqrt(1 - c * c), 0, c);
  const Microfacet<double> beckmann{kBeckmann, alpha}, ggx{kGgx, alpha};
  EXPECT_NEAR(beckmann.lambda(w), 0.02512727083, 1e-10);
  // The two distributions differ here: Beckmann's light tails mask less (GGX: Λ = (√2 − 1) / 2 = 0.207).
  EXPECT_NEAR(ggx.lambda(w), (std::sqrt(2.0) - 1) / 2, 1e-12);
  EXPECT_GT(beckmann.G1(w), ggx.G1(w) + 0.1);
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

// Beckmann's D underflows (to an exact 0) for half vectors beyond about tan² θm = 700 α²: at α = 0.05 a
// quarter of the random pairs; from α = 0.1 the pairs with f > 0 are as many as GGX's.
const double kReciprocityAlphas[2][3] = {{0.05, 0.3, 1.0}, {0.1, 0.3, 1.0}};

void check_rough_reciprocity(MaterialType type, MicrofacetDistribution d) {
  for (double alpha : kReciprocityAlphas[d == kBeckmann])
    check_reflection_reciprocity(
        type, make_material(alpha, 1.5, Vec3d(1.0, 0.8, 0.6), d),
        std::string(type == MaterialType::kRoughConductor ? "roughconductor "
                                                          : "roughdielectric reflection ") +
            name_of(d) + " alpha " + std::to_string(alpha));
}

TEST(BsdfReciprocity, RoughConductor) { check_rough_reciprocity(MaterialType::kRoughConductor, kGgx); }
TEST(BsdfReciprocity, BeckmannConductor) {
  check_rough_reciprocity(MaterialType::kRoughConductor, kBeckmann);
}

TEST(BsdfReciprocity, RoughDielectricReflection) {
  check_rough_reciprocity(MaterialType::kRoughDielectric, kGgx);
}
TEST(BsdfReciprocity, BeckmannDielectricReflection) {
  check_rough_reciprocity(MaterialType::kRoughDielectric, kBeckmann);
}

void check_transmission_reciprocity(MicrofacetDistribution d) {
  // eval() is the radiance BTDF (it divides by etap² = (n_wi / n_wo)²), for which Veach's generalised
  // reciprocity reads f(wo, wi) / n_wo² = f(wi, wo) / n_wi², i.e. f(wi, wo) = f(wo, wi) · (n_wi / n_wo)².
  for (double ior : {1.5, 2.4})
    for (double alpha : kReciprocityAlphas[d == kBeckmann]) {
      SCOPED_TRACE(name_of(d));
      const MaterialState<double> state = make_material(alpha, ior, Vec3d(1.0, 0.8, 0.6), d);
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

TEST(BsdfReciprocity, RoughDielectricTransmissionGeneralised) { check_transmission_reciprocity(kGgx); }
TEST(BsdfReciprocity, BeckmannDielectricTransmissionGeneralised) {
  check_transmission_reciprocity(kBeckmann);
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

void check_conductor_energy(MicrofacetDistribution d, uint64_t stream) {
  for (double alpha : {0.05, 0.3, 0.8}) {
    const MaterialState<double> m = make_material(alpha, 1.5, Vec3d(1.0, 0.8, 0.6), d);
    const Bsdf<double> bsdf(MaterialType::kRoughConductor, m);
    for (double ct : kCosines) {
      const Vec3d wo = direction_from(ct, 0.4);
      const std::string where =
          name_of(d) + " alpha " + std::to_string(alpha) + " cos_o " + std::to_string(ct);
      WeightStats w = sample_weights(bsdf, m, wo, 100000, stream++);
      // The mean sample weight must be ∫ eval dω, in every channel (Schlick with f0 < 1 makes the Fresnel
      // term vary over the lobe).
      const Vec3d quad = integrate_sphere([&](const Vec3d& wi) { return bsdf.eval(wo, wi); });
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(w.mean[c], 1 + 3 * w.sigma[c]) << where << " channel " << c;
        // Up to the quadrature's tolerance (1e-5): a smooth Beckmann lobe loses almost nothing.
        EXPECT_LE(quad[c], 1.0 + 1e-5) << where << " channel " << c;
        EXPECT_NEAR(w.mean[c], quad[c], 0.01 * quad[c] + 3 * w.sigma[c])
            << "sample() vs ∫ eval: " << where << " channel " << c;
      }
    }
  }
}

TEST(BsdfEnergy, RoughConductorConservesEnergy) { check_conductor_energy(kGgx, 20); }
TEST(BsdfEnergy, BeckmannConductorConservesEnergy) { check_conductor_energy(kBeckmann, 120); }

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

TEST(BsdfEnergy, BeckmannWhiteConductorAlbedoAtNormalIncidence) {
  // The same against Beckmann's own 1-D integral, and against GGX: Beckmann's tails are light (e^{−tan²/α²}
  // against GGX's 1 / tan⁴), so it loses less to steep facets, and the two agree as α → 0.
  for (double alpha : {0.05, 0.3, 0.8}) {
    const MaterialState<double> m = make_material(alpha, 1.5, Vec3d(1.0), kBeckmann);
    const Bsdf<double> bsdf(MaterialType::kRoughConductor, m);
    const Vec3d wo(0, 0, 1);
    const double expected = beckmann_albedo_normal_incidence(alpha);
    WeightStats w = sample_weights(bsdf, m, wo, 200000, 140);
    const double quad = integrate_sphere([&](const Vec3d& wi) { return bsdf.eval(wo, wi); }).x;
    std::printf(
        "[ measured ] beckmann alpha %.2f: albedo at normal incidence %.6f (1-D), %.6f ± %.1g (sampled), "
        "%.6f (quadrature); GGX %.6f\n",
        alpha, expected, w.mean.x, w.sigma.x, quad, conductor_albedo_normal_incidence(alpha));
    EXPECT_NEAR(w.mean.x, expected, 3 * w.sigma.x + 1e-9) << "alpha " << alpha;
    EXPECT_NEAR(quad, expected, 1e-4) << "alpha " << alpha;
    EXPECT_LE(expected, 1.0);
    EXPECT_GE(expected, conductor_albedo_normal_incidence(alpha));
  }
  EXPECT_NEAR(beckmann_albedo_normal_incidence(0.05), conductor_albedo_normal_incidence(0.05), 0.005);
  // Sanity of the reference: at α = 0.3 almost no facet is steeper than 45°; at 0.8 a third of the light is
  // lost (GGX: 0.877 and 0.427).
  EXPECT_NEAR(beckmann_albedo_normal_incidence(0.3), 0.99971, 1e-4);
  EXPECT_NEAR(beckmann_albedo_normal_incidence(0.8), 0.6419, 1e-3);
}

void check_dielectric_energy(MicrofacetDistribution d, uint64_t stream) {
  for (double alpha : {0.1, 0.5})
    for (double sign : {1.0, -1.0})
      for (double ct : kCosines) {
        const MaterialState<double> m = make_material(alpha, 1.5, Vec3d(1.0, 0.8, 0.6), d);
        const Bsdf<double> bsdf(MaterialType::kRoughDielectric, m);
        const Vec3d wo = direction_from(sign * ct, 0.4);
        const std::string where =
            name_of(d) + " alpha " + std::to_string(alpha) + " cos_o " + std::to_string(sign * ct);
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
        EXPECT_LE(quad.y, 1.0 + 1e-5) << where;  // up to the quadrature's tolerance
        // A nearly smooth interface loses little away from grazing angles (Smith G2 / G1 < 1, and reflections
        // off steep microfacets that leave through the wrong side).
        if (alpha <= 0.1 && ct >= 0.5) {
          EXPECT_GT(w.mean_energy.x, 0.95) << where;
        }
      }
}

TEST(BsdfEnergy, RoughDielectricConservesEnergy) { check_dielectric_energy(kGgx, 50); }
TEST(BsdfEnergy, BeckmannDielectricConservesEnergy) { check_dielectric_energy(kBeckmann, 150); }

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

MaterialState<Dual> dual_material(const MaterialState<double>& m, const Dual& roughness) {
  MaterialState<Dual> md;
  md.albedo = Vec3<Dual>(m.albedo);
  md.specular = Vec3<Dual>(m.specular);
  md.roughness = roughness;
  md.ior = Dual(m.ior);
  md.distribution = m.distribution;
  return md;
}

/// d/dα of eval and pdf by the Jet against central differences, on random direction pairs.
void check_roughness_derivative(MicrofacetDistribution d) {
  int checked = 0, checked_pdf = 0;
  double worst = 0;
  for (MaterialType type : {MaterialType::kRoughConductor, MaterialType::kRoughDielectric})
    for (double alpha : {0.05, 0.3, 0.8})
      for (int i = 0; i < 200; ++i) {
        SampleRng rng(kSeed, 60, i);
        Vec3d wo = uniform_direction(rng, 0), wi = uniform_direction(rng, 2);
        if (type == MaterialType::kRoughConductor) wo.z = std::abs(wo.z), wi.z = std::abs(wi.z);
        const MaterialState<double> m0 = make_material(alpha, 1.5, Vec3d(1.0, 0.8, 0.6), d);
        const MaterialState<Dual> md = dual_material(m0, seed_variable<Dual>(alpha, 0));
        const Bsdf<Dual> bd(type, md);
        const Vec3<Dual> jet = bd.eval(Vec3<Dual>(wo), Vec3<Dual>(wi));
        const Dual jet_pdf = bd.pdf(Vec3<Dual>(wo), Vec3<Dual>(wi));
        // Small enough for Beckmann's far tail, where D ∝ exp(−tan² θm / α²) has d ln D / dα ~ 1e4.
        const double h = 1e-6 * alpha;
        const MaterialState<double> mp = make_material(alpha + h, 1.5, Vec3d(1.0, 0.8, 0.6), d),
                                    mm = make_material(alpha - h, 1.5, Vec3d(1.0, 0.8, 0.6), d);
        const Bsdf<double> bp(type, mp), bm(type, mm);
        const std::string where = name_of(d) + " type " + std::to_string(int(type)) + " alpha " +
                                  std::to_string(alpha) + " wo.z " + std::to_string(wo.z) + " wi.z " +
                                  std::to_string(wi.z);
        const Vec3d fp = bp.eval(wo, wi), fm = bm.eval(wo, wi);
        for (int c = 0; c < 3; ++c) {
          const double fd = (fp[c] - fm[c]) / (2 * h), ad = derivative(jet[c], 0);
          if (value(jet[c]) == 0) continue;
          EXPECT_NEAR(ad, fd, 1e-5 * std::abs(fd) + 1e-9 * value(jet[c]) / alpha) << "eval: " << where;
          if (c == 0 && std::abs(ad) > 1e-3 * value(jet[c])) {
            ++checked;
            worst = std::max(worst, std::abs(ad - fd) / std::abs(fd));
          }
        }
        if (value(jet_pdf) == 0) continue;
        const double fd = (bp.pdf(wo, wi) - bm.pdf(wo, wi)) / (2 * h), ad = derivative(jet_pdf, 0);
        EXPECT_NEAR(ad, fd, 1e-5 * std::abs(fd) + 1e-9 * value(jet_pdf) / alpha) << "pdf: " << where;
        if (std::abs(ad) > 1e-3 * value(jet_pdf)) {
          ++checked_pdf;
          worst = std::max(worst, std::abs(ad - fd) / std::abs(fd));
        }
      }
  std::printf("[ measured ] %s: d/dalpha of eval and pdf, %d + %d checked, worst relative error %.2g\n",
              name_of(d).c_str(), checked, checked_pdf, worst);
  EXPECT_GT(checked, 500);
  EXPECT_GT(checked_pdf, 500);
}

TEST(BsdfDerivative, RoughnessJetMatchesCentralDifference) { check_roughness_derivative(kGgx); }
TEST(BsdfDerivative, BeckmannRoughnessJetMatchesCentralDifference) { check_roughness_derivative(kBeckmann); }

/// The sampled direction as a function of α and of wo (the naive tracer differentiates through it): the
/// Jet's tangent of sample().wi and of its weight against central differences at the same random numbers.
void check_sample_derivative(MicrofacetDistribution d) {
  int checked = 0;
  double worst = 0;
  for (MaterialType type : {MaterialType::kRoughConductor, MaterialType::kRoughDielectric})
    for (double alpha : {0.1, 0.5})
      for (int i = 0; i < 200; ++i) {
        SampleRng rng(kSeed, 61, i);
        const double z =
            type == MaterialType::kRoughConductor ? 0.1 + 0.85 * rng.get(0) : 1.9 * rng.get(0) - 0.95;
        const double phi = 2 * kPi * rng.get(1), u_lobe = rng.get(2), u1 = rng.get(3), u2 = rng.get(4);
        const MaterialState<double> m0 = make_material(alpha, 1.5, Vec3d(1.0, 0.8, 0.6), d);
        for (int wrt = 0; wrt < 2; ++wrt) {  // 0: α, 1: the polar angle of wo
          const double theta = std::acos(z), h = 1e-6;
          const Dual t = seed_variable<Dual>(0.0, 0);
          const MaterialState<Dual> md = dual_material(m0, wrt == 0 ? Dual(alpha) + t : Dual(alpha));
          const Dual th = wrt == 1 ? Dual(theta) + t : Dual(theta);
          const Vec3<Dual> wo_d(sin(th) * Dual(std::cos(phi)), sin(th) * Dual(std::sin(phi)), cos(th));
          const BsdfSample<Dual> sd = Bsdf<Dual>(type, md).sample(wo_d, u_lobe, u1, u2);
          auto at = [&](double e) {
            const MaterialState<double> m =
                make_material(alpha + (wrt == 0 ? e : 0), 1.5, Vec3d(1.0, 0.8, 0.6), d);
            const double the = theta + (wrt == 1 ? e : 0);
            const Vec3d wo(std::sin(the) * std::cos(phi), std::sin(the) * std::sin(phi), std::cos(the));
            return Bsdf<double>(type, m).sample(wo, u_lobe, u1, u2);
          };
          const BsdfSample<double> sp = at(h), sm = at(-h);
          // Only samples well inside their lobe's support on both sides (the same branch taken).
          if (!sd.valid || !sp.valid || !sm.valid || (sp.wi.z > 0) != (sm.wi.z > 0)) continue;
          for (int c = 0; c < 3; ++c) {
            const double fd = (sp.wi[c] - sm.wi[c]) / (2 * h), ad = derivative(sd.wi[c], 0);
            EXPECT_NEAR(ad, fd, 1e-4 * std::abs(fd) + 1e-6)
                << name_of(d) << " type " << int(type) << " alpha " << alpha << " wrt " << wrt << " wi[" << c
                << "]";
            worst = std::max(worst, std::abs(ad - fd));
          }
          // The dielectric's weight divides by its lobe probability, a detached decision at θ₀ (paper App. A)
          // that central differences would re-take at θ₀ ± h; the conductor's weight is all in T.
          if (type == MaterialType::kRoughConductor) {
            const double wfd = (sp.weight.x - sm.weight.x) / (2 * h), wad = derivative(sd.weight.x, 0);
            EXPECT_NEAR(wad, wfd, 1e-4 * std::abs(wfd) + 1e-6 * std::abs(value(sd.weight.x)))
                << name_of(d) << " weight, alpha " << alpha << " wrt " << wrt;
          }
          ++checked;
        }
      }
  std::printf("[ measured ] %s: d wi / d(alpha, theta_o) of sample(), %d checked, worst abs error %.2g\n",
              name_of(d).c_str(), checked, worst);
  EXPECT_GT(checked, 1000);
}

TEST(BsdfDerivative, SampledDirectionFollowsRoughnessAndWo) { check_sample_derivative(kGgx); }
TEST(BsdfDerivative, BeckmannSampledDirectionFollowsRoughnessAndWo) { check_sample_derivative(kBeckmann); }

}  // namespace
}  // namespace vg
