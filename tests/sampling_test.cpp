// Goodness-of-fit tests of every sampling routine against its pdf (pbrt / Mitsuba style chi-square tests):
// directions are binned in (cos θ, φ), the expected count of each bin is the pdf integrated over the bin by
// adaptive Gauss–Legendre cubature, bins with expected count < 5 are pooled, and the statistic is compared
// with the chi-square quantile at significance 1e-4 (Wilson–Hilferty). Samples a BSDF rejects count in an
// extra "invalid" cell whose expected count is the mass missing from the pdf, so a wrong pdf normalisation
// fails the test; the pdf's integral is also compared with the fraction of valid samples directly. Fixed
// seeds: the tests are deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "core/rng.h"
#include "render/bsdf.h"
#include "render/pixel_filter.h"
#include "render/warps.h"

namespace vg {
namespace {

constexpr uint64_t kSeed = 0x5eed5a3b1e5ULL;

// ---------------------------------------------------------------------------------------------------------
// Quadrature and statistics helpers.

// 4-point Gauss–Legendre rule on [-1, 1] (exact to degree 7, no end points: safe at the horizon, where
// several pdfs jump to zero).
constexpr double kGlX[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
constexpr double kGlW[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};

/// ∫∫ f(x, y) over [x0, x1] × [y0, y1] with `sub` × `sub` sub-intervals of 4 × 4 Gauss–Legendre nodes.
double integrate_2d(const std::function<double(double, double)>& f, double x0, double x1, double y0,
                    double y1, int sub) {
  const double hx = (x1 - x0) / sub, hy = (y1 - y0) / sub;
  double sum = 0;
  for (int i = 0; i < sub; ++i)
    for (int a = 0; a < 4; ++a) {
      const double x = x0 + hx * (i + 0.5 + 0.5 * kGlX[a]);
      for (int j = 0; j < sub; ++j)
        for (int b = 0; b < 4; ++b) {
          const double y = y0 + hy * (j + 0.5 + 0.5 * kGlX[b]);
          sum += kGlW[a] * kGlW[b] * f(x, y);
        }
    }
  return sum * hx * hy * 0.25;
}

/// One 4 × 4 Gauss–Legendre cell.
double gl_cell(const std::function<double(double, double)>& f, double x0, double x1, double y0, double y1) {
  const double hx = 0.5 * (x1 - x0), hy = 0.5 * (y1 - y0), cx = x0 + hx, cy = y0 + hy;
  double sum = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) sum += kGlW[a] * kGlW[b] * f(cx + hx * kGlX[a], cy + hy * kGlX[b]);
  return sum * hx * hy;
}

double adaptive_cell(const std::function<double(double, double)>& f, double x0, double x1, double y0,
                     double y1, double whole, double tol, int depth) {
  const double mx = 0.5 * (x0 + x1), my = 0.5 * (y0 + y1);
  const double q[4] = {gl_cell(f, x0, mx, y0, my), gl_cell(f, mx, x1, y0, my), gl_cell(f, x0, mx, my, y1),
                       gl_cell(f, mx, x1, my, y1)};
  const double sum = q[0] + q[1] + q[2] + q[3];
  if (depth == 0 || std::abs(sum - whole) <= tol) return sum;
  return adaptive_cell(f, x0, mx, y0, my, q[0], tol / 2, depth - 1) +
         adaptive_cell(f, mx, x1, y0, my, q[1], tol / 2, depth - 1) +
         adaptive_cell(f, x0, mx, my, y1, q[2], tol / 2, depth - 1) +
         adaptive_cell(f, mx, x1, my, y1, q[3], tol / 2, depth - 1);
}

/// Adaptive cubature (quadtree of Gauss–Legendre cells, starting from 4 × 4 cells) to absolute tolerance
/// ~tol: the BSDF lobes at grazing angles are far narrower in φ than any fixed grid would resolve.
double integrate_adaptive(const std::function<double(double, double)>& f, double x0, double x1, double y0,
                          double y1, double tol) {
  const int init = 4;
  const double hx = (x1 - x0) / init, hy = (y1 - y0) / init;
  double sum = 0;
  for (int i = 0; i < init; ++i)
    for (int j = 0; j < init; ++j) {
      const double a = x0 + i * hx, b = y0 + j * hy;
      sum +=
          adaptive_cell(f, a, a + hx, b, b + hy, gl_cell(f, a, a + hx, b, b + hy), tol / (init * init), 12);
    }
  return sum;
}

Vec3d direction_from(double z, double phi) {
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

/// Bin edges in cos θ from -1 to 1, `n_half` per hemisphere, always including 0 (the horizon, where BSDF
/// pdfs are discontinuous). power > 1 packs the bins towards the poles, for peaked lobes. `extra` adds edges
/// where a pdf is known to jump, so that no bin is cut by a discontinuity.
std::vector<double> cos_edges(int n_half, double power, std::vector<double> extra = {}) {
  std::vector<double> e;
  for (int k = 0; k <= n_half; ++k) e.push_back(-(1 - std::pow(double(k) / n_half, power)));
  for (int k = n_half - 1; k >= 0; --k) e.push_back(1 - std::pow(double(k) / n_half, power));
  e.front() = -1, e[n_half] = 0, e.back() = 1;
  for (double x : extra)
    if (x > -1 && x < 1) e.push_back(x);
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
          e.end());
  return e;
}

/// Upper quantile of the chi-square distribution with k degrees of freedom at significance alpha
/// (Wilson–Hilferty), with the normal quantile by bisection on erfc.
double chi2_quantile(int k, double alpha) {
  double lo = 0, hi = 40;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(mid / std::sqrt(2.0)) > alpha)
      lo = mid;
    else
      hi = mid;
  }
  const double z = 0.5 * (lo + hi), a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

struct Chi2Result {
  double statistic = 0, threshold = 0;
  int dof = 0;
  std::string error;  ///< non-empty: observations where the expected count is zero
  bool pass() const { return error.empty() && dof > 0 && statistic <= threshold; }
};

/// Pearson's statistic with pbrt's pooling of cells whose expected count is below 5.
Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected,
                     double alpha = 1e-4) {
  Chi2Result r;
  std::vector<size_t> order(observed.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return expected[a] < expected[b]; });
  double pooled_obs = 0, pooled_exp = 0;
  int pooled_cells = 0;
  for (size_t i : order) {
    if (expected[i] <= 0) {
      if (observed[i] > 0 && r.error.empty())
        r.error =
            "cell " + std::to_string(i) + " has " + std::to_string(observed[i]) + " samples, expected 0";
      continue;
    }
    if (expected[i] < 5 || (pooled_cells > 0 && pooled_exp < 5)) {
      pooled_obs += observed[i], pooled_exp += expected[i], ++pooled_cells;
    } else {
      r.statistic += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
      ++r.dof;
    }
  }
  if (pooled_cells > 0) {
    r.statistic += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
    ++r.dof;
  }
  r.dof -= 1;
  r.threshold = r.dof > 0 ? chi2_quantile(r.dof, alpha) : 0;
  return r;
}

/// A direction sampler: sample i of n (nullopt: the sample was rejected).
using DirectionSampler = std::function<std::optional<Vec3d>(uint64_t i)>;
using DirectionPdf = std::function<double(const Vec3d&)>;

struct DirectionFit {
  Chi2Result chi2;
  double pdf_integral = 0;    ///< ∫ pdf over the sphere (quadrature)
  double valid_fraction = 0;  ///< fraction of samples the sampler did not reject
  uint64_t samples = 0;
};

/// Histograms n samples on the (cos θ, φ) grid and tests them against the pdf integrated over each bin. The
/// expected counts are n × ∫_bin pdf; the rejected samples form one more cell with expected n (1 - ∫ pdf).
DirectionFit fit_directions(const DirectionSampler& sampler, const DirectionPdf& pdf, uint64_t n,
                            const std::vector<double>& edges, int n_phi) {
  const int n_cos = int(edges.size()) - 1, cells = n_cos * n_phi;
  std::vector<double> observed(cells + 1, 0.0), expected(cells + 1, 0.0);
  uint64_t valid = 0;
  for (uint64_t i = 0; i < n; ++i) {
    std::optional<Vec3d> w = sampler(i);
    if (!w) {
      observed[cells] += 1;
      continue;
    }
    ++valid;
    const double z = std::clamp(w->z, -1.0, 1.0);
    double phi = std::atan2(w->y, w->x);
    if (phi < 0) phi += 2 * kPi;
    const int ic =
        std::clamp(int(std::upper_bound(edges.begin(), edges.end(), z) - edges.begin()) - 1, 0, n_cos - 1);
    const int ip = std::clamp(int(phi / (2 * kPi) * n_phi), 0, n_phi - 1);
    observed[ic * n_phi + ip] += 1;
  }
  DirectionFit fit;
  fit.samples = n;
  fit.valid_fraction = double(valid) / double(n);
  auto f = [&](double z, double phi) { return pdf(direction_from(z, phi)); };
  for (int ic = 0; ic < n_cos; ++ic)
    for (int ip = 0; ip < n_phi; ++ip) {
      const double mass = integrate_adaptive(f, edges[ic], edges[ic + 1], 2 * kPi * ip / n_phi,
                                             2 * kPi * (ip + 1) / n_phi, 1e-8);
      fit.pdf_integral += mass;
      expected[ic * n_phi + ip] = mass * double(n);
    }
  expected[cells] = std::max(0.0, 1 - fit.pdf_integral) * double(n);
  fit.chi2 = chi2_test(observed, expected);
  return fit;
}

void expect_fit(const DirectionFit& fit, const std::string& what) {
  EXPECT_TRUE(fit.chi2.error.empty()) << what << ": " << fit.chi2.error;
  EXPECT_GT(fit.chi2.dof, 10) << what << ": too few cells to test anything";
  EXPECT_LE(fit.chi2.statistic, fit.chi2.threshold)
      << what << ": chi2 = " << fit.chi2.statistic << " with " << fit.chi2.dof << " dof (threshold "
      << fit.chi2.threshold << ", pdf integral " << fit.pdf_integral << ", valid fraction "
      << fit.valid_fraction << ")";
}

// ---------------------------------------------------------------------------------------------------------
// Warps.

TEST(SamplingWarps, CosineHemisphereMatchesPdf) {
  auto sampler = [](uint64_t i) -> std::optional<Vec3d> {
    SampleRng rng(kSeed, 1, i);
    return sample_cosine_hemisphere<double>(rng.get(0), rng.get(1));
  };
  auto pdf = [](const Vec3d& w) { return pdf_cosine_hemisphere(w); };
  DirectionFit fit = fit_directions(sampler, pdf, 1'000'000, cos_edges(10, 1), 20);
  expect_fit(fit, "cosine hemisphere");
  EXPECT_NEAR(fit.pdf_integral, 1.0, 1e-6);
  EXPECT_EQ(fit.valid_fraction, 1.0);
}

TEST(SamplingWarps, UniformSphereMatchesPdf) {
  auto sampler = [](uint64_t i) -> std::optional<Vec3d> {
    SampleRng rng(kSeed, 2, i);
    return sample_uniform_sphere(rng.get(0), rng.get(1));
  };
  auto pdf = [](const Vec3d&) { return kUniformSpherePdf; };
  DirectionFit fit = fit_directions(sampler, pdf, 1'000'000, cos_edges(10, 1), 20);
  expect_fit(fit, "uniform sphere");
  EXPECT_NEAR(fit.pdf_integral, 1.0, 1e-9);
}

TEST(SamplingWarps, VmfMatchesPdf) {
  for (double kappa : {10.0, 100.0}) {
    auto sampler = [&](uint64_t i) -> std::optional<Vec3d> {
      SampleRng rng(kSeed, 3 + uint64_t(kappa), i);
      return sample_vmf(kappa, rng.get(0), rng.get(1));
    };
    auto pdf = [&](const Vec3d& w) { return pdf_vmf(kappa, w.z); };
    // Bins packed towards +z so that the lobe (1 - cos θ ~ 1/κ) spans several rings.
    DirectionFit fit = fit_directions(sampler, pdf, 1'000'000, cos_edges(10, kappa > 50 ? 4 : 2.5), 20);
    expect_fit(fit, "vMF kappa " + std::to_string(kappa));
    EXPECT_NEAR(fit.pdf_integral, 1.0, 1e-6) << "kappa " << kappa;
  }
}

TEST(SamplingWarps, VmfMeanCosine) {
  // E[cos θ] = coth κ - 1/κ: a moment check independent of the binning.
  for (double kappa : {1.0, 10.0, 100.0}) {
    const int n = 400'000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      SampleRng rng(kSeed, 7, i);
      const double c = sample_vmf(kappa, rng.get(0), rng.get(1)).z;
      sum += c, sum2 += c * c;
    }
    const double mean = sum / n, sigma = std::sqrt((sum2 / n - mean * mean) / n);
    const double expected = 1 / std::tanh(kappa) - 1 / kappa;
    EXPECT_NEAR(mean, expected, 4 * sigma + 1e-12) << "kappa " << kappa;
  }
}

TEST(SamplingWarps, UniformTriangleIsUniform) {
  // Barycentrics (b1, b2) on an n × n grid of the unit square: cells below the diagonal are inside the
  // triangle (expected 2/n² of the samples), the n diagonal cells are cut exactly in half (1/n²).
  const int n = 20;
  const uint64_t samples = 1'000'000;
  std::vector<double> observed(n * n + 1, 0.0), expected(n * n + 1, 0.0);
  double m1 = 0, m2 = 0, m11 = 0, m12 = 0;
  for (uint64_t s = 0; s < samples; ++s) {
    SampleRng rng(kSeed, 11, s);
    Vec2d b = sample_uniform_triangle(rng.get(0), rng.get(1));
    if (b.x < 0 || b.y < 0 || b.x + b.y > 1 + 1e-15) {
      observed[n * n] += 1;  // outside the triangle: expected 0
      continue;
    }
    const int i = std::min(n - 1, int(b.x * n)), j = std::min(n - 1, int(b.y * n));
    observed[i * n + j] += 1;
    m1 += b.x, m2 += b.y, m11 += b.x * b.x, m12 += b.x * b.y;
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      expected[i * n + j] = (i + j < n - 1 ? 2.0 : i + j == n - 1 ? 1.0 : 0.0) / (n * n) * double(samples);
  EXPECT_EQ(observed[n * n], 0) << "samples outside the triangle";
  Chi2Result r = chi2_test(observed, expected);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_LE(r.statistic, r.threshold) << "chi2 " << r.statistic << " dof " << r.dof;
  // Moments of the uniform triangle: E[b1] = 1/3, E[b1²] = 1/6, E[b1 b2] = 1/12.
  const double inv = 1.0 / double(samples);
  EXPECT_NEAR(m1 * inv, 1.0 / 3, 2e-3);
  EXPECT_NEAR(m2 * inv, 1.0 / 3, 2e-3);
  EXPECT_NEAR(m11 * inv, 1.0 / 6, 2e-3);
  EXPECT_NEAR(m12 * inv, 1.0 / 12, 2e-3);
}

// ---------------------------------------------------------------------------------------------------------
// BSDF sampling against Bsdf::pdf.

Vec3d direction_at(double cos_theta, double phi) { return direction_from(cos_theta, phi); }

struct BsdfCase {
  MaterialType type;
  double roughness, ior;
  Vec3d wo;
  std::string name;
  MicrofacetDistribution distribution = MicrofacetDistribution::kGgx;
  /// Finer bins for narrow lobes: extra cos θ edges, and the number of φ bins.
  std::vector<double> extra_edges = {};
  int n_phi = 24;
};

/// 21 bin edges in cos θ spanning ±width about z (clipped to the sphere): Beckmann's lobes at α = 0.1 are
/// narrow enough (no GGX-like tails) that the default grid leaves too few cells with 5 expected samples.
std::vector<double> edges_about(double z, double width) {
  std::vector<double> e;
  for (int k = -10; k <= 10; ++k) e.push_back(std::clamp(z + width * k / 10, -1.0, 1.0));
  return e;
}

MaterialState<double> material_for(const BsdfCase& c) {
  MaterialState<double> m;
  m.albedo = Vec3d(0.8, 0.5, 0.2);
  m.specular = Vec3d(1.0, 0.8, 0.6);
  m.roughness = c.roughness;
  m.ior = c.ior;
  m.distribution = c.distribution;
  return m;
}

/// Upper tail probability of the chi-square distribution (Wilson–Hilferty), for the measured lines.
double chi2_p_value(double statistic, int k) {
  const double a = 2.0 / (9.0 * k), z = (std::cbrt(statistic / k) - (1 - a)) / std::sqrt(a);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

void check_bsdf_sampling(const BsdfCase& c, uint64_t stream) {
  const MaterialState<double> state = material_for(c);
  const Bsdf<double> bsdf(c.type, state);
  const uint64_t n = 1'000'000;
  auto sampler = [&](uint64_t i) -> std::optional<Vec3d> {
    SampleRng rng(kSeed, stream, i);
    BsdfSample<double> s = bsdf.sample(c.wo, rng.get(0), rng.get(1), rng.get(2));
    if (!s.valid) return std::nullopt;
    // The pdf a sample reports must be the pdf of its direction.
    const double p = bsdf.pdf(c.wo, s.wi);
    if (std::abs(s.pdf - p) > 1e-9 * p)
      ADD_FAILURE() << c.name << ": sample pdf " << s.pdf << " vs pdf() " << p;
    return s.wi;
  };
  auto pdf = [&](const Vec3d& wi) { return bsdf.pdf(c.wo, wi); };
  const double power = c.roughness < 0.2 ? 3 : 1.5;
  // The dielectric's transmission pdf jumps where the generalised half vector etap wi + wo turns horizontal
  // (D(m) does not vanish as m.z -> 0+): at wi.z = -wo.z / etap. Make that a bin edge.
  std::vector<double> jumps = c.extra_edges;
  if (c.type == MaterialType::kRoughDielectric)
    jumps.push_back(c.wo.z > 0 ? -c.wo.z / c.ior : -c.wo.z * c.ior);
  DirectionFit fit = fit_directions(sampler, pdf, n, cos_edges(10, power, jumps), c.n_phi);
  expect_fit(fit, c.name);
  std::printf("[ measured ] %s: chi2 %.1f, %d dof, p %.3f, valid %.4f\n", c.name.c_str(), fit.chi2.statistic,
              fit.chi2.dof, chi2_p_value(fit.chi2.statistic, fit.chi2.dof), fit.valid_fraction);
  // The pdf must integrate to the probability that sample() returns a valid direction (the quadrature is
  // accurate to ~1e-6; the valid fraction has binomial noise sigma).
  const double sigma = std::sqrt(fit.valid_fraction * (1 - fit.valid_fraction) / double(n));
  EXPECT_NEAR(fit.pdf_integral, fit.valid_fraction, 5 * sigma + 1e-4)
      << c.name << ": pdf integral vs valid fraction";
  EXPECT_GT(fit.valid_fraction, 0.2) << c.name << ": most samples rejected, the test says little";
}

TEST(SamplingBsdf, DiffuseMatchesPdf) {
  for (double ct : {1.0, 0.5, 0.05}) {
    BsdfCase c{MaterialType::kDiffuse, 0.0, 1.5, direction_at(ct, 0.3),
               "diffuse cos_o " + std::to_string(ct)};
    check_bsdf_sampling(c, 100 + uint64_t(ct * 100));
  }
}

// Lambertian reflection does not depend on wo, also where wo lies below the shading normal's horizon (inside
// the silhouette of a coarse smooth-shaded mesh; bsdf.h): the same value, pdf and sample as above it. Light
// from below the shading horizon is still none.
TEST(SamplingBsdf, DiffuseDoesNotDependOnWo) {
  MaterialState<double> state;
  state.albedo = Vec3d(0.5), state.specular = Vec3d(1.0), state.roughness = 0.5, state.ior = 1.5;
  const Bsdf<double> bsdf(MaterialType::kDiffuse, state);
  const Vec3d below(0, 0.6, -0.8), above(0, 0.6, 0.8), wi = normalize(Vec3d(0.3, -0.2, 0.9));
  const BsdfSample<double> a = bsdf.sample(below, 0.5, 0.3, 0.7), b = bsdf.sample(above, 0.5, 0.3, 0.7);
  ASSERT_TRUE(a.valid && b.valid);
  auto same = [](const Vec3d& u, const Vec3d& v) { return u.x == v.x && u.y == v.y && u.z == v.z; };
  EXPECT_TRUE(same(a.wi, b.wi));
  EXPECT_TRUE(same(a.weight, b.weight));
  EXPECT_EQ(bsdf.pdf(below, wi), bsdf.pdf(above, wi));
  EXPECT_GT(bsdf.pdf(below, wi), 0.0);
  EXPECT_TRUE(same(bsdf.eval(below, wi), bsdf.eval(above, wi)));
  EXPECT_GT(bsdf.eval(below, wi).x, 0.0);
  EXPECT_TRUE(same(bsdf.eval(above, Vec3d(0, 0.6, -0.8)), Vec3d(0.0)));
}

TEST(SamplingBsdf, RoughConductorMatchesPdf) {
  uint64_t stream = 200;
  for (double alpha : {0.1, 0.5})
    for (double ct : {1.0, 0.7, 0.2, 0.05}) {
      BsdfCase c{MaterialType::kRoughConductor, alpha, 1.5, direction_at(ct, 1.1),
                 "roughconductor alpha " + std::to_string(alpha) + " cos_o " + std::to_string(ct)};
      check_bsdf_sampling(c, stream++);
    }
}

TEST(SamplingBsdf, BeckmannConductorMatchesPdf) {
  uint64_t stream = 400;
  for (double alpha : {0.1, 0.5})
    for (double ct : {1.0, 0.7, 0.2, 0.05}) {
      BsdfCase c{MaterialType::kRoughConductor,
                 alpha,
                 1.5,
                 direction_at(ct, 1.1),
                 "beckmann roughconductor alpha " + std::to_string(alpha) + " cos_o " + std::to_string(ct),
                 MicrofacetDistribution::kBeckmann};
      if (alpha < 0.2) c.extra_edges = edges_about(ct, 0.25), c.n_phi = 72;  // about the mirror direction
      check_bsdf_sampling(c, stream++);
    }
}

TEST(SamplingBsdf, BeckmannDielectricMatchesPdf) {
  uint64_t stream = 500;
  // Both lobes: from outside, and from inside, where -0.5 is beyond the critical angle. At α = 1, about 1% of
  // the normals would face away from wo and still refract into a direction of non-zero pdf (another normal's
  // density): sample() must reject them.
  for (double alpha : {0.1, 0.5, 1.0})
    for (double ct : {1.0, 0.6, 0.1, -0.95, -0.8, -0.5}) {
      BsdfCase c{MaterialType::kRoughDielectric,
                 alpha,
                 1.5,
                 direction_at(ct, 2.0),
                 "beckmann roughdielectric alpha " + std::to_string(alpha) + " cos_o " + std::to_string(ct),
                 MicrofacetDistribution::kBeckmann};
      if (alpha < 0.2) {
        // About the mirror direction and, short of total internal reflection, the refracted one.
        c.extra_edges = edges_about(ct, 0.25), c.n_phi = 72;
        const double eta = ct > 0 ? 1 / c.ior : c.ior, sin2_t = eta * eta * (1 - ct * ct);
        if (sin2_t < 1) {
          const std::vector<double> t =
              edges_about(ct > 0 ? -std::sqrt(1 - sin2_t) : std::sqrt(1 - sin2_t), 0.25);
          c.extra_edges.insert(c.extra_edges.end(), t.begin(), t.end());
        }
      }
      check_bsdf_sampling(c, stream++);
    }
}

TEST(SamplingMicrofacet, BeckmannNormalsFollowDTimesCosine) {
  // The normals themselves, before any BSDF: density D(m) cos θm, whatever wo (all accepted for wo = +z).
  for (double alpha : {0.05, 0.3, 1.0}) {
    const Microfacet<double> mf{MicrofacetDistribution::kBeckmann, alpha};
    auto sampler = [&](uint64_t i) -> std::optional<Vec3d> {
      SampleRng rng(kSeed, 600 + uint64_t(alpha * 100), i);
      Vec3d m;
      if (!mf.sample(Vec3d(0, 0, 1), rng.get(0), rng.get(1), m)) return std::nullopt;
      return m;
    };
    auto pdf = [&](const Vec3d& m) { return mf.pdf(Vec3d(0, 0, 1), m); };
    DirectionFit fit = fit_directions(sampler, pdf, 1'000'000, cos_edges(10, alpha < 0.2 ? 4 : 2), 20);
    expect_fit(fit, "beckmann normals alpha " + std::to_string(alpha));
    std::printf("[ measured ] beckmann normals alpha %.2f: chi2 %.1f, %d dof, p %.3f\n", alpha,
                fit.chi2.statistic, fit.chi2.dof, chi2_p_value(fit.chi2.statistic, fit.chi2.dof));
    EXPECT_NEAR(fit.pdf_integral, 1.0, 1e-6) << "alpha " << alpha;
    EXPECT_EQ(fit.valid_fraction, 1.0);
  }
}

TEST(SamplingBsdf, RoughDielectricMatchesPdf) {
  uint64_t stream = 300;
  // wo from outside (z > 0) and from inside (z < 0; -0.5 is beyond the critical angle of 1.5).
  for (double alpha : {0.1, 0.5})
    for (double ct : {1.0, 0.6, 0.1, -0.95, -0.8, -0.5}) {
      BsdfCase c{MaterialType::kRoughDielectric, alpha, 1.5, direction_at(ct, 2.0),
                 "roughdielectric alpha " + std::to_string(alpha) + " cos_o " + std::to_string(ct)};
      check_bsdf_sampling(c, stream++);
    }
}

// ---------------------------------------------------------------------------------------------------------
// Pixel filter.

TEST(SamplingPixelFilter, Pdf1dIntegratesToOne) {
  for (auto [stddev, radius] : {std::pair{0.5, 1.5}, std::pair{1.0, 2.0}, std::pair{0.3, 2.0}}) {
    PixelFilter filter(stddev, radius);
    // pdf_1d is piecewise constant on 256 bins: the midpoint rule on a finer grid is exact.
    const int m = 256 * 64;
    double sum = 0;
    for (int i = 0; i < m; ++i) sum += filter.pdf_1d(-radius + (i + 0.5) * 2 * radius / m);
    EXPECT_NEAR(sum * 2 * radius / m, 1.0, 1e-9) << "stddev " << stddev << " radius " << radius;
    EXPECT_EQ(filter.pdf_1d(radius), 0.0);
    EXPECT_EQ(filter.pdf_1d(-radius - 0.1), 0.0);
  }
}

TEST(SamplingPixelFilter, EvalNormalizedIntegratesToOne) {
  for (auto [stddev, radius] : {std::pair{0.5, 1.5}, std::pair{1.0, 2.0}}) {
    PixelFilter filter(stddev, radius);
    auto f = [&](double x, double y) { return filter.eval_normalized(x, y); };
    EXPECT_NEAR(integrate_2d(f, -radius, radius, -radius, radius, 64), 1.0, 1e-6)
        << "stddev " << stddev << " radius " << radius;
    EXPECT_EQ(filter.eval_normalized(radius, 0), 0.0);
  }
}

TEST(SamplingPixelFilter, SampleWeightHasMeanOne) {
  PixelFilter filter(0.5, 1.5);
  const int n = 1'000'000;
  double sum = 0, sum2 = 0, sum_x2 = 0;
  for (int i = 0; i < n; ++i) {
    SampleRng rng(kSeed, 500, i);
    PixelFilter::Sample s = filter.sample(rng.get(0), rng.get(1));
    sum += s.weight, sum2 += s.weight * s.weight;
    sum_x2 += s.weight * s.dx * s.dx;
  }
  const double mean = sum / n, sigma = std::sqrt((sum2 / n - mean * mean) / n);
  EXPECT_NEAR(mean, 1.0, 1e-3);
  EXPECT_LT(sigma, 1e-3);
  // E[weight · dx²] is the second moment of the normalised filter: checks where the samples land.
  auto moment = [&](int k) {
    return integrate_2d([&](double x, double) { return std::pow(x, k) * filter.eval_1d(x); }, -1.5, 1.5, 0, 1,
                        64);
  };
  const double x2 = moment(2) / moment(0);
  EXPECT_NEAR(sum_x2 / n, x2, 2e-3);
}

TEST(SamplingPixelFilter, SampleWeightStaysNearOne) {
  for (auto [stddev, radius] : {std::pair{0.5, 1.5}, std::pair{1.0, 2.0}}) {
    PixelFilter filter(stddev, radius);
    const int n = 1'000'000;
    double lo = 1e300, hi = -1e300;
    int outside = 0;
    for (int i = 0; i < n; ++i) {
      SampleRng rng(kSeed, 501, i);
      const double w = filter.sample(rng.get(0), rng.get(1)).weight;
      lo = std::min(lo, w), hi = std::max(hi, w);
      if (w < 0.9 || w > 1.1) ++outside;
    }
    EXPECT_EQ(outside, 0) << "stddev " << stddev << " radius " << radius << ": " << outside << " of " << n
                          << " weights outside [0.9, 1.1]; min " << lo << " max " << hi;
  }
}

// Box and tent are sampled exactly: every weight is 1, the density integrates to one, and the samples follow
// the profile (second moments r²/3 and r²/6, and a histogram against the normalised profile).
TEST(SamplingPixelFilter, BoxAndTentAreSampledExactly) {
  for (const FilterSpec& spec : {FilterSpec{FilterType::kBox, 0.5}, FilterSpec{FilterType::kTent, 1.0},
                                 FilterSpec{FilterType::kTent, 2.5}}) {
    SCOPED_TRACE(spec.describe());
    const PixelFilter filter(spec);
    const double r = spec.radius;
    const int m = 1 << 16;
    double mass = 0, profile = 0;
    for (int i = 0; i < m; ++i) {
      const double x = -r + (i + 0.5) * 2 * r / m;
      mass += filter.pdf_1d(x) * 2 * r / m;
      profile += filter.eval_1d(x) * 2 * r / m;
    }
    EXPECT_NEAR(mass, 1.0, 1e-9);
    EXPECT_NEAR(filter.eval_normalized(0.0, 0.0), 1 / (profile * profile), 1e-6);
    EXPECT_EQ(filter.pdf_1d(r), 0.0);
    const int n = 400'000, bins = 20;
    std::vector<double> histogram(bins, 0.0);
    double x2 = 0;
    for (int i = 0; i < n; ++i) {
      SampleRng rng(kSeed, 502, i);
      const PixelFilter::Sample s = filter.sample(rng.get(0), rng.get(1));
      ASSERT_EQ(s.weight, 1.0);
      ASSERT_LE(std::abs(s.dx), r);
      x2 += s.dx * s.dx / n;
      histogram[std::min(bins - 1, int((s.dx + r) / (2 * r) * bins))] += 1;
    }
    EXPECT_NEAR(x2, r * r / (spec.type == FilterType::kBox ? 3 : 6), 0.01 * r * r);
    // χ² of the histogram against the profile's mass per bin (19 degrees of freedom: the 0.999 quantile is
    // 43.8).
    double chi2 = 0;
    for (int b = 0; b < bins; ++b) {
      double expected = 0;
      for (int i = 0; i < 1000; ++i) expected += filter.pdf_1d(-r + (b + (i + 0.5) / 1000) * 2 * r / bins);
      expected *= 2 * r / bins / 1000 * n;
      chi2 += (histogram[b] - expected) * (histogram[b] - expected) / expected;
    }
    EXPECT_LT(chi2, 43.8);
  }
}

}  // namespace
}  // namespace vg
