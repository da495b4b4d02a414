// The estimators' warnings say what will go wrong in the scene at hand: reparam and hybrid on a uniform area
// light that casts shadows (the smooth-emitter assumption, paper §6), reparam on one whose outline is seen
// directly (its pixel integral's faults there), and nothing where neither applies.
#include <gtest/gtest.h>

#include "estimators/estimator.h"
#include "scene/scene_loader.h"
#include "test_util.h"

namespace vg {

namespace {

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

const char* kShadows = "assumes emitters that fade to zero";
const char* kSeenDirectly = "in view: where its outline is seen directly";

}  // namespace

TEST(Warnings, UniformEmitterSeenDirectlyOverBlackWarnsAboutItsOutlineNotShadows) {
  const Scene scene = load_scene(test::scene_path("stab_emitter_seen_directly.json"));
  const std::string reparam = joined(find_estimator("reparam").warnings(scene));
  const std::string hybrid = joined(find_estimator("hybrid").warnings(scene));
  std::printf("[ reparam ] %s[ hybrid ] %s\n", reparam.c_str(), hybrid.c_str());
  EXPECT_TRUE(has(reparam, kSeenDirectly)) << reparam;
  EXPECT_FALSE(has(reparam, kShadows)) << reparam;  // nothing there to shadow
  EXPECT_EQ(hybrid, "");                            // primary edge sampling handles the outline
}

TEST(Warnings, UniformLightOutOfViewWarnsAboutShadowsOnly) {
  const Scene scene = load_scene(test::scene_path("stab_moving_uniform_light.json"));
  for (const char* estimator : {"reparam", "hybrid"}) {
    const std::string w = joined(find_estimator(estimator).warnings(scene));
    EXPECT_TRUE(has(w, kShadows)) << estimator << ": " << w;
    EXPECT_FALSE(has(w, kSeenDirectly)) << estimator << ": " << w;
  }
}

TEST(Warnings, SmoothLightsAndOtherEstimatorsWarnNothing) {
  const Scene smooth = load_scene(test::scene_path("shadow.json"));
  const Scene uniform = load_scene(test::scene_path("stab_uniform_light.json"));
  for (const char* estimator : {"reparam", "hybrid", "edge", "naive", "fd"})
    EXPECT_EQ(joined(find_estimator(estimator).warnings(smooth)), "") << estimator;
  for (const char* estimator : {"edge", "naive", "fd"})
    EXPECT_EQ(joined(find_estimator(estimator).warnings(uniform)), "") << estimator;
}

// --emitter-convolution applies only where every emitter is a rectangle: with a sky it changes nothing, and
// reparam and hybrid say so (fig8_apple's scene); with rectangles only (fig8_starfish's) it changes the
// gradient and nobody warns; without the option, or for another estimator, there is nothing to say.
TEST(Warnings, EmitterConvolutionWithALightThatIsNotARectangleWarnsThatItChangesNothing) {
  const std::string dir = std::string(VISGRAD_SOURCE_DIR) + "/experiments/scenes/";
  Scene sky = load_scene(dir + "fig8_apple.json");
  Scene rectangles = load_scene(dir + "fig8_starfish.json");
  EstimatorOptions on;
  on.reparam.emitter_convolution = true;
  for (const char* estimator : {"reparam", "hybrid"}) {
    const std::string w = joined(find_estimator(estimator).option_warnings(sky, on));
    EXPECT_TRUE(has(w, "--emitter-convolution: emitter 'sky' is not a rectangle")) << w;
    EXPECT_EQ(joined(find_estimator(estimator).option_warnings(sky, EstimatorOptions{})), "") << estimator;
    EXPECT_EQ(joined(find_estimator(estimator).option_warnings(rectangles, on)), "") << estimator;
  }
  for (const char* estimator : {"edge", "naive"})
    EXPECT_EQ(joined(find_estimator(estimator).option_warnings(sky, on)), "") << estimator;
  // What the warning says: the same gradient with and without the option where it warns, another one where
  // it does not.
  auto gradient = [](Scene& scene, const std::string& param, bool convolve) {
    scene.camera.width = scene.camera.height = 12;
    EstimateRequest req;
    req.scene = &scene;
    req.params = {find_parameter(scene, param)};
    req.spp = 4;
    req.options.reparam.emitter_convolution = convolve;
    return run_estimator(find_estimator("reparam"), req).gradient().values();
  };
  EXPECT_EQ(gradient(sky, "apple.translate.x", true), gradient(sky, "apple.translate.x", false));
  EXPECT_NE(gradient(rectangles, "star.translate.x", true), gradient(rectangles, "star.translate.x", false));
}

}  // namespace vg
