// The straight edge of a pixel's footprint from its probes (footprint_edge.h), on synthetic images: a
// function from a pixel offset to the object seen there.
#include "estimators/reparam/footprint_edge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

namespace vg {

namespace {

constexpr int kSide = 4;
constexpr double kReach = 1.0;

using Picture = std::function<int(double, double)>;

// Each object a flat layer at its own depth, unless it is in `touching` (then all at depth 1: surfaces
// meeting at their edge).
std::vector<int> touching;
double depth_of(int id) {
  for (const int t : touching)
    if (t == id) return 1.0;
  return 1.0 + id;
}

// What a camera ray through (x, y) sees in the picture (nothing at distance 0).
FootprintHit seen(const Picture& picture, double x, double y) {
  const int id = picture(x, y);
  return FootprintHit{id, depth_of(id)};
}

// The probes of a 4 × 4 grid over [−1, 1]² for the picture.
std::vector<FootprintHit> probes_of(const Picture& picture) {
  std::vector<FootprintHit> probes(kSide * kSide);
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i)
      probes[j * kSide + i] =
          seen(picture, footprint_probe_offset(i, kSide, kReach), footprint_probe_offset(j, kSide, kReach));
  return probes;
}

// The edge normal the probes give for the picture.
std::optional<Vec2d> normal_of(const Picture& picture, int* rays = nullptr) {
  const std::vector<FootprintHit> probes = probes_of(picture);
  int traced = 0;
  auto hit_at = [&](double x, double y) {
    ++traced;
    return seen(picture, x, y);
  };
  const std::optional<FootprintEdge> e = footprint_edge(probes.data(), kSide, kReach, hit_at);
  if (rays) *rays = traced;
  if (!e) return std::nullopt;
  return e->normal;
}

// The silhouette point the probes bracket for the picture.
std::optional<Vec2d> silhouette_of(const Picture& picture) {
  const std::vector<FootprintHit> probes = probes_of(picture);
  return footprint_silhouette(probes.data(), kSide, kReach,
                              [&](double x, double y) { return seen(picture, x, y); });
}

// The angle between two unoriented directions, radians.
double angle(const Vec2d& a, const Vec2d& b) {
  return std::acos(std::min(1.0, std::abs(a.x * b.x + a.y * b.y)));
}

}  // namespace

TEST(FootprintEdge, StraightEdgesGiveTheirNormal) {
  // Object 3 below a line through (0.2, −0.1) at each angle, nothing above it.
  for (const double degrees : {0.0, 7.0, 30.0, 45.0, 60.0, 90.0, 123.0}) {
    const double a = degrees * M_PI / 180;
    const Vec2d normal{-std::sin(a), std::cos(a)};
    const Picture picture = [&](double x, double y) {
      return (x - 0.2) * normal.x + (y + 0.1) * normal.y < 0 ? 3 : -1;
    };
    int rays = 0;
    const std::optional<Vec2d> n = normal_of(picture, &rays);
    ASSERT_TRUE(n) << degrees << "°";
    EXPECT_LT(angle(*n, normal), 0.02) << degrees << "°";
    EXPECT_LE(rays,
              24 * 6 + 81);  // six bisection rays per crossing, at most 24 neighbour pairs; the 9 × 9 check
  }
}

TEST(FootprintEdge, AnEdgeBetweenTwoObjectsCounts) {
  const std::optional<Vec2d> n = normal_of([](double x, double) { return x < 0.4 ? 1 : 2; });
  ASSERT_TRUE(n);
  EXPECT_LT(angle(*n, Vec2d{1, 0}), 1e-9);
}

TEST(FootprintEdge, TwoSurfacesMeetingAtTheEdgeGiveNone) {
  touching = {1, 2};
  EXPECT_FALSE(normal_of([](double x, double) { return x < 0.4 ? 1 : 2; }));
  touching.clear();
  EXPECT_TRUE(normal_of([](double x, double) { return x < 0.4 ? 1 : 2; }));
}

TEST(FootprintEdge, NoSingleStraightEdgeGivesNone) {
  // One object everywhere, or nothing: no edge.
  EXPECT_FALSE(normal_of([](double, double) { return 2; }));
  EXPECT_FALSE(normal_of([](double, double) { return -1; }));
  // A corner of a rectangle at the footprint's centre.
  EXPECT_FALSE(normal_of([](double x, double y) { return x < 0.1 && y < 0.1 ? 1 : -1; }));
  // A thin bar: two parallel edges.
  EXPECT_FALSE(normal_of([](double x, double) { return std::abs(x) < 0.5 ? 1 : -1; }));
  // Three objects.
  EXPECT_FALSE(normal_of([](double x, double) { return x < -0.3 ? 1 : x < 0.3 ? 2 : -1; }));
  // A third object that only the bisection between two probes finds.
  EXPECT_FALSE(normal_of([](double x, double y) {
    if (std::abs(x - 0.1) < 0.05 && std::abs(y - 1.0 / 3) < 0.05) return 7;  // on a row of probes
    return x < 0.1 ? 1 : -1;
  }));
  // A circle's silhouette, radius 1.5 px around (−1, 0): visibly curved over the footprint.
  EXPECT_FALSE(normal_of([](double x, double y) { return (x + 1) * (x + 1) + y * y < 2.25 ? 1 : -1; }));
}

TEST(FootprintEdge, ALargeCircleIsStraightEnough) {
  // Radius 200 px: 0.0025 px from straight over the footprint, well within the tolerance.
  const std::optional<Vec2d> n =
      normal_of([](double x, double y) { return (x + 199.9) * (x + 199.9) + y * y < 40000 ? 1 : -1; });
  ASSERT_TRUE(n);
  EXPECT_LT(angle(*n, Vec2d{1, 0}), 0.01);
}

// The pixel integral's rotation follows the occluder's point at the silhouette (pixel_integral.h): the point
// must lie on the nearer object's side, within the bisection's 2^−6 of a probe spacing of the outline, on the
// part of the outline nearest the footprint's centre; and there is none without a depth step.
TEST(FootprintEdge, SilhouettePointIsOnTheOccludersSideOfTheOutlineNearestTheCentre) {
  const double spacing = 2 * kReach / (kSide - 1), bracket = spacing / 64;
  // A disc of object 0 (the nearest) over object 2, over nothing, and a far object 3 beside a near plane 0.
  const Vec2d c{1.3, 0.2};
  const double r = 1.0;
  auto in_disc = [&](double x, double y) { return std::hypot(x - c.x, y - c.y) < r; };
  for (const int behind : {2, -1}) {
    SCOPED_TRACE(behind);
    const std::optional<Vec2d> p =
        silhouette_of([&](double x, double y) { return in_disc(x, y) ? 0 : behind; });
    ASSERT_TRUE(p);
    const double from_centre = std::hypot(p->x - c.x, p->y - c.y);
    EXPECT_LT(from_centre, r);
    EXPECT_GT(from_centre, r - bracket - 1e-12);
    // The outline's nearest point to (0, 0) is |c| − r = 0.32 from it; the bracket comes from the probe pair
    // nearest the centre, which lies within a probe spacing of it.
    EXPECT_LT(std::hypot(p->x, p->y), std::hypot(c.x, c.y) - r + spacing);
  }
  const std::optional<Vec2d> p = silhouette_of([](double x, double) { return x > 0.2 ? 0 : 3; });
  ASSERT_TRUE(p);
  EXPECT_GT(p->x, 0.2);
  EXPECT_LT(p->x, 0.2 + bracket + 1e-12);

  EXPECT_FALSE(silhouette_of([](double, double) { return 1; }));  // one object: no outline
  // Three objects (the disc over a half-plane of 2 and nothing): two outlines that may move differently.
  EXPECT_FALSE(silhouette_of([&](double x, double y) { return in_disc(x, y) ? 0 : y > 0 ? 2 : -1; }));
  touching = {0, 3};  // two surfaces meeting at the line: no depth step, no silhouette
  EXPECT_FALSE(silhouette_of([](double x, double) { return x > 0.2 ? 0 : 3; }));
  touching.clear();
}

}  // namespace vg
