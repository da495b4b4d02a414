// Unit tests of the pieces of the reparameterization (issue: reparam): rotation, hemisphere correction,
// occluder selection, detached discrete choices, the zero mean of the control variate, and the toy
// reparameterized integral of Eq. 10–13 on the sphere.
#include <gtest/gtest.h>

#include <random>

#include "estimators/reparam/discrete_choice.h"
#include "estimators/reparam/hemisphere_correction.h"
#include "estimators/reparam/occluder.h"
#include "estimators/reparam/rotation.h"
#include "render/warps.h"

namespace vg {

namespace {

Vec3<Dual> dual_vec(const Vec3d& v, const Vec3d& dv) {
  Vec3<Dual> r;
  for (int i = 0; i < 3; ++i) r[i] = Dual(v[i]), r[i].v[0] = dv[i];
  return r;
}

// A point moving with velocity v, seen from x: ωP(θ) and its derivative by central differences.
Vec3d direction(const Vec3d& x, const Vec3d& p) { return normalize(p - x); }

}  // namespace

TEST(ReparamRotation, IsTheIdentityAtTheta0AndTracksThePoint) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3d x(u(rng), u(rng), u(rng)), p(u(rng) + 3, u(rng), u(rng)), v(u(rng), u(rng), u(rng));
    const Vec3<Dual> xd = dual_vec(x, Vec3d(0.0)), pd = dual_vec(p, v);
    const Rotation<Dual> R = rotation_following(xd, pd);
    // Identity in value for any direction.
    const Vec3d w = normalize(Vec3d(u(rng), u(rng), u(rng)));
    const Vec3<Dual> rw = R.apply(Vec3<Dual>(w));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(rw[i].a, w[i], 1e-14);
    // Its derivative maps ωP0 to ∂ωP/∂θ (Eq. 19), checked against central differences of the moving point.
    const double h = 1e-6;
    const Vec3d dwp = (direction(x, p + v * h) - direction(x, p - v * h)) / (2 * h);
    const Vec3<Dual> rwp = R.apply(Vec3<Dual>(direction(x, p)));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(rwp[i].v[0], dwp[i], 1e-7);
    // A rotation preserves length to first order: d|Rw|/dθ = 0.
    EXPECT_NEAR(length(rw).v[0], 0.0, 1e-12);
    // Its first-order form (rotation_from_detached) is Eq. 29's rows in value and derivative.
    const Vec3<Dual> wp = normalize(pd - xd);
    const Rotation<Dual> full = rotation_between(detach(wp), wp);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(R.row[r][c].a, full.row[r][c].a, 1e-15);
        EXPECT_NEAR(R.row[r][c].v[0], full.row[r][c].v[0], 1e-13 * (1 + std::abs(full.row[r][c].v[0])));
      }
  }
}

TEST(ReparamRotation, AntiparallelIsGuarded) {
  const Vec3<Dual> a(Dual(0.0), Dual(0.0), Dual(1.0));
  Vec3<Dual> b(Dual(0.0), Dual(0.0), Dual(-1.0));
  b.x.v[0] = 1.0;
  const Rotation<Dual> R = rotation_between(a, b);
  const Vec3<Dual> r = R.apply(Vec3<Dual>(Vec3d(0.3, 0.4, 0.5)));
  EXPECT_TRUE(all_finite(r));
  EXPECT_DOUBLE_EQ(r.x.a, 0.3);  // identity: no reparameterization rather than a division by ~0
  EXPECT_DOUBLE_EQ(r.x.v[0], 0.0);
  // Exactly maps a to b away from the guard.
  const Vec3d c = normalize(Vec3d(0.2, -0.7, 0.4)), d = normalize(Vec3d(-0.5, 0.1, 0.9));
  const Rotation<double> Rd = rotation_between(c, d);
  const Vec3d rc = Rd.apply(c);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rc[i], d[i], 1e-14);
}

TEST(ReparamHemisphereCorrection, MatchesMonteCarloAndLimits) {
  for (double kappa : {20.0, 1000.0}) {
    HemisphereCorrection C(kappa);
    EXPECT_NEAR(C(0.0), 0.5, 1e-6);  // grazing: half the kernel is below
    EXPECT_NEAR(C(1.0), 1.0, 1e-6);
    EXPECT_NEAR(C(-1.0), 0.0, 1e-6);
    // Monte Carlo: the fraction of vMF samples around μ with positive z.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    for (double cos_mu : {-0.05, 0.01, 0.03, 0.2}) {
      const Vec3d mu(std::sqrt(1 - cos_mu * cos_mu), 0, cos_mu);
      const Frame<double> f(mu);
      const int n = 200000;
      int above = 0;
      for (int i = 0; i < n; ++i) above += f.to_world(sample_vmf(kappa, u(rng), u(rng))).z > 0;
      const double mc = double(above) / n, sigma = std::sqrt(mc * (1 - mc) / n);
      EXPECT_NEAR(C(cos_mu), mc, 4 * sigma + 2e-4) << "kappa " << kappa << " cos " << cos_mu;
    }
  }
}

TEST(ReparamOccluder, SelectsAsFigure13) {
  using H = AuxHit<double>;
  using Hits = std::vector<H>;
  using Dirs = std::vector<Vec3d>;
  const Vec3d x(0, 0, 0);
  // No hit: no reparameterization.
  EXPECT_EQ(choose_occluder<double>(x, Hits{H{}, H{}}).which, OccluderCase::kNone);
  // One object only (others miss): its point, even if ray 0 missed.
  auto single = choose_occluder<double>(x, Hits{H{}, H{true, 2, {0, 0, 3}, {0, 0, -1}}});
  EXPECT_EQ(single.which, OccluderCase::kSingleObject);
  EXPECT_DOUBLE_EQ(single.p.z, 3);
  // (a) a near plane facing x masks a far point behind it: the near point is the occluder.
  const H near_hit{true, 0, {0, 0, 1}, {0, 0, -1}}, far_hit{true, 1, {0.5, 0, 4}, {0, 0, -1}};
  auto a = choose_occluder<double>(x, Hits{far_hit, near_hit});
  EXPECT_EQ(a.which, OccluderCase::kSecondMasksFirst);
  EXPECT_DOUBLE_EQ(a.p.z, 1);
  auto b = choose_occluder<double>(x, Hits{near_hit, far_hit});
  EXPECT_EQ(b.which, OccluderCase::kFirstMasksSecond);
  EXPECT_DOUBLE_EQ(b.p.z, 1);
  // Every ray on one plane of one object (a receiver seen whole, for the pixel integral): nothing to follow.
  // A miss among them (its border), another plane of it (a crease), another object or a single ray does not.
  const H plane_a{true, 3, {1, 0, 2}, {0, 0, -1}}, plane_b{true, 3, {-1, 0.5, 2}, {0, 0, -1}},
      plane_c{true, 3, {0, -1, 2}, {0, 0, 1}};
  EXPECT_TRUE(on_one_plane<double>(Hits{plane_a, plane_b, plane_c}));
  EXPECT_FALSE(on_one_plane<double>(Hits{plane_a, plane_b, H{}}));
  const H crease{true, 3, {0, 0, 2.5}, normalize(Vec3d(1, 0, -1))}, step{true, 3, {0, 0, 2.5}, {0, 0, -1}},
      other{true, 4, {0, 1, 2}, {0, 0, -1}};
  EXPECT_FALSE(on_one_plane<double>(Hits{plane_a, crease}));
  EXPECT_FALSE(on_one_plane<double>(Hits{plane_a, step}));
  EXPECT_FALSE(on_one_plane<double>(Hits{plane_a, other}));
  EXPECT_FALSE(on_one_plane<double>(Hits{plane_a}));
  // Coplanar neighbours (two objects tiling one plane): nothing masks, the normals are parallel: first point.
  const H step_low{true, 0, {1, 0, 2}, {0, 0, -1}}, step_high{true, 1, {-1, 0, 2.0}, {0, 0, -1}};
  EXPECT_EQ(choose_occluder<double>(x, Hits{step_low, step_high}).which, OccluderCase::kParallel);
  // (c, d) interpenetrating objects: two tilted planes meeting in a crease; P lies on both planes and in the
  // plane through x, p0, p1.
  const Vec3d n0 = normalize(Vec3d(1, 0, -1)), n1 = normalize(Vec3d(-1, 0, -1));
  const H left{true, 0, {-0.5, 0.1, 2.5}, n0}, right{true, 1, {0.5, -0.1, 2.5}, n1};
  auto c = choose_occluder<double>(x, Hits{left, right});
  ASSERT_EQ(c.which, OccluderCase::kPlaneIntersection);
  EXPECT_NEAR(dot(n0, c.p - left.p), 0, 1e-12);
  EXPECT_NEAR(dot(n1, c.p - right.p), 0, 1e-12);
  EXPECT_NEAR(dot(cross(left.p - x, right.p - x), c.p - x), 0, 1e-12);
  EXPECT_NEAR(c.p.x, 0, 1e-12);  // a valley: the planes x − z = −3 and x + z = 3 meet at x = 0, z = 3
  EXPECT_NEAR(c.p.z, 3, 1e-12);
  // A ridge towards x: each plane hides the other point; the nearer surface is the occluder.
  const H ridge_left{true, 0, {-0.5, 0.1, 2.5}, normalize(Vec3d(-1, 0, -1))},
      ridge_right{true, 1, {0.5, -0.1, 2.6}, normalize(Vec3d(1, 0, -1))};
  auto ridge = choose_occluder<double>(x, Hits{ridge_right, ridge_left});
  EXPECT_EQ(ridge.which, OccluderCase::kSecondMasksFirst);
  EXPECT_DOUBLE_EQ(ridge.p.z, 2.5);
  // Emitter integrals: the mean of the occluded hits.
  auto m = mean_of_occluders<double>(Hits{H{}, H{true, 0, {1, 0, 0}, {}}, H{true, 0, {3, 2, 0}, {}}});
  ASSERT_TRUE(m.has_value());
  EXPECT_DOUBLE_EQ(m->x, 2);
  EXPECT_DOUBLE_EQ(m->y, 1);
  EXPECT_FALSE(mean_of_occluders<double>(Hits{H{}, H{}}).has_value());
  // Leave-one-out: the skipped hit does not count.
  const Hits three{H{true, 0, {1, 0, 0}, {}}, H{true, 0, {3, 2, 0}, {}}, H{true, 0, {8, 0, 0}, {}}};
  EXPECT_DOUBLE_EQ(mean_of_occluders<double>(three, 2)->x, 2);
  EXPECT_DOUBLE_EQ(mean_of_occluders<double>(three, 0)->x, 5.5);
  EXPECT_FALSE(mean_of_occluders<double>(Hits{H{}, H{true, 0, {1, 0, 0}, {}}}, 1).has_value());
  // The grazing variant: of the hits, the one whose normal is most nearly perpendicular to its own ray.
  const std::vector<Vec3d> up3(3, Vec3d(0, 0, 1));
  auto g = most_grazing_occluder<double>(Hits{H{true, 0, {1, 0, 0}, normalize(Vec3d(0, 0.2, -1))},
                                              H{true, 0, {3, 2, 0}, normalize(Vec3d(1, 0, -0.1))}, H{}},
                                         up3);
  ASSERT_TRUE(g.has_value());
  EXPECT_DOUBLE_EQ(g->x, 3);
  const Hits grazing{H{true, 0, {1, 0, 0}, normalize(Vec3d(0, 0.2, -1))},
                     H{true, 0, {3, 2, 0}, normalize(Vec3d(1, 0, -0.1))}, H{}};
  EXPECT_DOUBLE_EQ(most_grazing_occluder<double>(grazing, up3, 1)->x, 1);  // the best one left out
  EXPECT_FALSE(
      most_grazing_occluder<double>(Hits{H{}, H{}}, Dirs{Vec3d(0, 0, 1), Vec3d(0, 0, 1)}).has_value());
}

// App. A on a 1-D mixture: I(θ) = p(θ) A + (1 − p(θ)) B with A = ∫ fA, B = ∫ fB sampled separately. Deciding
// at θ₀ and reweighting gives the right value and derivative; deciding with p(θ) would give no derivative at
// all.
TEST(ReparamDiscreteChoice, ReweightingGivesTheMixtureDerivative) {
  const double A = 2.0, B = 0.5;
  Dual p(0.3, 0);  // dp/dθ = 1
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 400000;
  Dual sum(0.0);
  for (int i = 0; i < n; ++i) {
    DetachedChoice<Dual> c = choose_detached(u(rng), p);
    // Branch estimators: each branch's value divided by its θ₀ probability, times the App. A weight.
    sum += c.first ? Dual(A) * c.weight * Dual(value(p)) / Dual(value(p))
                   : Dual(B) * c.weight * Dual(1 - value(p)) / Dual(1 - value(p));
  }
  const Dual mean = sum / Dual(double(n));
  EXPECT_NEAR(mean.a, 0.3 * A + 0.7 * B, 0.01);
  EXPECT_NEAR(mean.v[0], A - B, 0.03);  // dI/dθ = p'(A − B)
}

// E[∂W/∂θ] = 0 (Eq. 24): a vMF-kernel weight k(Rμ)/k(μ) under a rotation that follows a moving point has a
// zero-mean derivative, which is what makes it a control variate; its individual values are far from zero.
TEST(ReparamControlVariate, WeightDerivativeHasZeroMean) {
  const double kappa = 100;
  const Vec3d centre = normalize(Vec3d(0.1, 0.2, 1.0));
  const Frame<double> frame(centre);
  const Vec3<Dual> x = dual_vec(Vec3d(0.0), Vec3d(0.0));
  const Vec3<Dual> p = dual_vec(centre * 2.0 + Vec3d(0.05, 0, 0), Vec3d(1, -0.5, 0.2));
  const Rotation<Dual> R = rotation_following(x, p);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3d mu = frame.to_world(sample_vmf(kappa, u(rng), u(rng)));
    const Dual w = pdf_vmf(kappa, dot(R.apply(Vec3<Dual>(mu)), Vec3<Dual>(centre))) /
                   Dual(pdf_vmf(kappa, dot(mu, centre)));
    EXPECT_NEAR(w.a, 1.0, 1e-12);
    sum += w.v[0], sum2 += w.v[0] * w.v[0];
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_GT(sd, 1.0);                                // the individual terms are large…
  EXPECT_LT(std::abs(mean), 4 * sd / std::sqrt(n));  // …and their mean is zero
}

// The toy of Eq. 10–13 on the sphere: a vMF kernel times the indicator of a cap whose centre moves with θ.
// Naive differentiation sees no derivative; rotating the detached samples with the cap gives the derivative
// that central differences of an accurate quadrature give.
TEST(ReparamToy, RotatedSamplesDifferentiateAMovingIndicator) {
  const double kappa = 30, cap_cos = std::cos(0.3);
  const Vec3d kernel_axis(0, 0, 1);
  auto cap_centre = [](double theta) { return normalize(Vec3d(0.25 + theta, 0.0, 1.0)); };
  // I(θ) = ∫ vMF(ω; z) 1[ω · c(θ) > cos r] dω by quadrature in the cap's own frame.
  auto integral = [&](double theta) {
    const Vec3d c = cap_centre(theta);
    const Frame<double> f(c);
    const int nt = 400, np = 400;
    double s = 0;
    for (int i = 0; i < nt; ++i) {
      const double ct = cap_cos + (1 - cap_cos) * (i + 0.5) / nt, st = std::sqrt(1 - ct * ct);
      for (int j = 0; j < np; ++j) {
        const double phi = 2 * kPi * (j + 0.5) / np;
        const Vec3d w = f.to_world({st * std::cos(phi), st * std::sin(phi), ct});
        s += pdf_vmf(kappa, dot(w, kernel_axis));
      }
    }
    return s * (1 - cap_cos) * 2 * kPi / (nt * np);
  };
  const double h = 1e-4, reference = (integral(h) - integral(-h)) / (2 * h);
  // Monte Carlo over ω ~ vMF(z), rotated by R(θ) following the cap centre; the indicator is evaluated at θ₀
  // (it no longer moves), the kernel at Rω.
  Vec3<Dual> c;
  {
    const double hh = 1e-7;
    const Vec3d c0 = cap_centre(0), dc = (cap_centre(hh) - cap_centre(-hh)) / (2 * hh);
    c = dual_vec(c0, dc);
  }
  const Rotation<Dual> R = rotation_between(detach(c), c);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 400000;
  double reparam = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3d w = sample_vmf(kappa, u(rng), u(rng));
    if (dot(w, value(c)) <= cap_cos) continue;
    const Vec3<Dual> rw = R.apply(Vec3<Dual>(w));
    reparam += (pdf_vmf(kappa, dot(rw, Vec3<Dual>(kernel_axis))) / Dual(pdf_vmf(kappa, w.z))).v[0];
  }
  reparam /= n;
  EXPECT_LT(reference, -0.1);  // the cap moves away from the kernel's peak
  EXPECT_NEAR(reparam, reference, 0.03 * std::abs(reference));
  // Naive AD of the indicator gives 0 almost everywhere: off by the whole reference (asserted above).
}

}  // namespace vg
