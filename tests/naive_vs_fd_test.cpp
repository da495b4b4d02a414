// The pair that proves the framework measures what it claims (issue: foundation): on shadow.json naive agrees
// with fd for parameters that move no discontinuity, and clearly disagrees for the occluder's translation,
// whose gradient is all boundary term (the occluder is above the frame: only its shadow is seen).
#include <gtest/gtest.h>

#include "estimators/reference_cache.h"
#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

// 32×32 fd references, rendered here (no cache): 16384 spp at eps 0.03 for the shadow, whose fd noise grows
// like 1/h; the continuous parameters are linear in θ, so any eps is exact and 4096 spp suffice.

TEST(NaiveVsFd, AgreeForContinuousParameters) {
  Scene scene = test::small_scene("shadow.json", 32);
  for (const char* name : {"floor_white.albedo", "light.radiance"}) {
    SCOPED_TRACE(name);
    const Parameter p = find_parameter(scene, name);
    Image ref = test::fd_reference_image(scene, p, 4096, 0.01);
    Estimate naive = test::estimate(scene, "naive", &p, 256, 1);
    const double err = mae_rel(naive.gradient, ref);
    std::printf("[ measured ] shadow.json %s: naive MAE_rel %.4f (256 spp vs fd 4096 spp)\n", name, err);
    EXPECT_LT(err, 0.05);
  }
}

TEST(NaiveVsFd, NaiveMissesTheBoundaryTermOfTheShadow) {
  Scene scene = test::small_scene("shadow.json", 32);
  const Parameter p = find_parameter(scene, "occluder.translate.x");
  Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  Estimate naive = test::estimate(scene, "naive", &p, 256, 1);
  Estimate fd = test::estimate(scene, "fd", &p, 1024, 1, 0, 0.03);
  const double naive_err = mae_rel(naive.gradient, ref), fd_err = mae_rel(fd.gradient, ref);
  std::printf("[ measured ] shadow.json occluder.translate.x: naive MAE_rel %.4f, fd(1024 spp) %.4f\n",
              naive_err, fd_err);
  EXPECT_GT(naive_err, 0.3);  // the missing boundary term
  EXPECT_LT(fd_err, 0.1);     // an independent fd run agrees with the reference: the reference is not noise
}

}  // namespace vg
