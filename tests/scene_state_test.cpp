// The scene state in T: which meshes a parameter moves.
#include "scene/scene_state.h"

#include <gtest/gtest.h>

#include "scene/parameters.h"
#include "test_util.h"

namespace vg {

// The reparam tracer records auxiliary hits on meshes that no parameter moves in double: the flag must name
// exactly the moved object, whichever it is.
TEST(SceneState, MovingMeshesAreTheOnesTheParameterMoves) {
  Scene scene = load_scene(test::scene_path("shadow.json"));
  for (const char* object : {"occluder", "floor", "light"}) {
    const Parameter p = find_parameter(scene, std::string(object) + ".translate.x");
    const std::vector<char> moves = moving_meshes(scene_state_at<Dual>(scene, &p, Dual(0.0, 0)));
    ASSERT_EQ(moves.size(), scene.meshes.size());
    for (size_t m = 0; m < scene.meshes.size(); ++m)
      EXPECT_EQ(bool(moves[m]), scene.meshes[m].name == object)
          << object << ": mesh " << scene.meshes[m].name;
  }
  EXPECT_EQ(moving_meshes(lift<double>(scene)), std::vector<char>(scene.meshes.size(), 0));
}

}  // namespace vg
