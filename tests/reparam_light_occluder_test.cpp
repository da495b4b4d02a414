// Which occluder a light sample's rotation follows (emitter_integral.h): the mean of the hits the other
// samples found, or with --grazing-light-occluder the hit most nearly tangent to its shadow ray.
#include <gtest/gtest.h>

#include <cmath>

#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

namespace {

// RMS per pixel value: the RMS error against a zero gradient.
double rms(const Image& image) { return rmse(image, Image(image.width(), image.height())); }

EstimatorOptions grazing(bool on) {
  EstimatorOptions o;
  o.reparam.grazing_light_occluder = on;
  return o;
}

}  // namespace

// fig8_starfish: control (0, 5) of the scene's 8² displacement map lies below the silhouette's row, so no
// pixel depends on it (fd is 0 in every pixel; naive and edge give exactly 0). Yet reparam gives it a
// gradient on the pixels of the object's outline, from the emitter integral (results/README § Equal travel),
// and Adam, which divides by the gradient's size, turns that into full steps. The likely cause: light samples
// hit occluder points that the control moves while the shadow's outline does not, and their mean follows
// them; the most grazing hit lies nearer the silhouette.
// Measured here (64×64, 32 spp, 2 runs): RMS per pixel 0.00264 with the mean, 0.00108 grazing (hybrid
// 0.00279, 0.00095). It removes less than the emitter convolution does (0.00063 for reparam, 1.5e-9 for
// hybrid; results/README), whose samples and search ring lie close together about one point.
TEST(ReparamLightOccluder, GrazingHitGivesAControlNoPixelSeesLessGradientThanTheMean) {
  const Scene scene = test::small_scene("fig8_starfish.json", 64);
  const Parameter hidden = find_parameter(scene, "star.displace.0.5");
  auto mean_rms = [&](const char* estimator, bool on) {
    double sum = 0;
    for (uint64_t seed = 0; seed < 2; ++seed)
      sum += rms(test::estimate(scene, estimator, &hidden, 32, seed, grazing(on)).gradient());
    return sum / 2;
  };
  const double mean = mean_rms("reparam", false), graze = mean_rms("reparam", true);
  const double hybrid_mean = mean_rms("hybrid", false), hybrid_graze = mean_rms("hybrid", true);
  const double naive = mean_rms("naive", false);
  std::printf(
      "[ measured ] hidden control's RMS gradient: reparam %.5f (grazing %.5f), hybrid %.5f (grazing "
      "%.5f), naive %.5f\n",
      mean, graze, hybrid_mean, hybrid_graze, naive);
  EXPECT_EQ(naive, 0.0);  // no pixel's interior depends on it: the control is hidden
  EXPECT_GT(mean, 1e-4);  // the mean's spurious gradient is there to remove
  EXPECT_LT(graze, 0.5 * mean);
  EXPECT_LT(hybrid_graze, 0.5 * hybrid_mean);
}

// The grazing choice still follows a silhouette that moves: the starfish's control on the outline's row
// (measured: projection on fd 0.738 with the mean, 0.704 grazing, naive −0.026), and the small light's
// penumbra (reparam_light_search_test.cpp; 0.917 grazing, 0.921 with the mean), where the search rays' hits
// are the ones followed.
TEST(ReparamLightOccluder, GrazingHitKeepsTheGradientOfControlsThatMoveAnOutline) {
  {
    const Scene scene = test::small_scene("fig8_starfish.json", 64);
    const Parameter p = find_parameter(scene, "star.displace.0.4");
    const Image ref = test::fd_reference_image(scene, p, 1024, 1e-3);
    auto proj = [&](const char* estimator, bool on) {
      double sum = 0;
      for (uint64_t seed = 0; seed < 2; ++seed)
        sum += projection(test::estimate(scene, estimator, &p, 32, seed, grazing(on)).gradient(), ref);
      return sum / 2;
    };
    const double mean = proj("reparam", false), graze = proj("reparam", true), naive = proj("naive", false);
    std::printf("[ measured ] outline control proj: reparam %.3f (grazing %.3f), naive %.3f\n", mean, graze,
                naive);
    EXPECT_GT(graze, mean - 0.1);
    EXPECT_LT(naive, 0.5 * graze);
  }
  {
    const Scene scene = test::small_scene("stab_small_uniform_light.json", 32);
    const Parameter p = find_parameter(scene, "object.translate.x");
    const Image ref = test::fd_reference_image(scene, p, 16384, 1e-3);
    double sum = 0;
    for (uint64_t seed = 0; seed < 2; ++seed)
      sum += projection(test::estimate(scene, "reparam", &p, 64, seed, grazing(true)).gradient(), ref);
    std::printf("[ measured ] small sphere light proj, grazing: %.3f\n", sum / 2);
    EXPECT_GT(sum / 2, 0.85);
    EXPECT_LT(sum / 2, 1.15);
  }
}

}  // namespace vg
