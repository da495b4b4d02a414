// OpenMesh's complaints become one error, nothing reaches stderr, and collecting them costs no memory that
// outlives the scope (each scope once left a 16-byte stream target behind).
#include "scene/openmesh_messages.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <OpenMesh/Core/System/omstream.hh>
#include <fstream>

#include "scene/mesh_file.h"
#include "test_util.h"

namespace vg {

TEST(OpenMeshMessages, CollectedPerScopeAndRedirectedOncePerProcess) {
  const auto dir = test::fresh_dir("openmesh-messages");
  const std::string bad = (dir / "bad.obj").string();
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";  // index 7 does not exist
  for (int k = 0; k < 3; ++k) {
    testing::internal::CaptureStderr();
    try {
      read_mesh_file(bad);
      ADD_FAILURE() << "the invalid index was not refused";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("cannot use mesh"), std::string::npos) << e.what();
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  }
  {
    OpenMeshMessages scope;
    omerr() << "first complaint" << std::endl << "second" << std::endl;
    EXPECT_EQ(scope.first(), "first complaint");
  }
  {
    OpenMeshMessages scope;  // a new scope starts empty
    EXPECT_EQ(scope.first(), "");
  }
  EXPECT_EQ(OpenMeshMessages::redirections(), 1);

  // The heap in use does not grow with the number of scopes (glibc's count; under a sanitizer, which
  // replaces malloc, this reads 0 and LeakSanitizer checks instead).
  auto in_use = [] { return mallinfo2().uordblks; };
  const size_t before = in_use();
  for (int k = 0; k < 2000; ++k) {
    OpenMeshMessages scope;
    omerr() << "complaint " << k << std::endl;
  }
  const size_t after = in_use();
  EXPECT_LT(after, before + 2000) << "grew by " << (after - before) << " bytes over 2000 scopes";
  std::filesystem::remove_all(dir);
}

// A reader that complains on every turn of a loop (OpenMesh's PLY reader printed "Unsupported entry type" at
// 75 MB/s on a bad header) fills neither the memory nor the disk: what is collected and what reaches stderr
// are capped.
TEST(OpenMeshMessages, AFloodIsCapped) {
  const std::string line(100, 'x');
  {
    OpenMeshMessages scope;
    for (int k = 0; k < 100000; ++k) omerr() << "Unsupported entry type " << line << "\n";
    EXPECT_EQ(scope.first(), "Unsupported entry type " + line);
  }
  testing::internal::CaptureStderr();
  for (int k = 0; k < 100000; ++k) omerr() << "Unsupported entry type " << line << "\n";
  omerr().flush();
  const std::string shown = testing::internal::GetCapturedStderr();
  EXPECT_GT(shown.size(), 1000u);
  EXPECT_LT(shown.size(), 70000u) << "10 MB written";
  EXPECT_NE(shown.find("further OpenMesh messages not shown"), std::string::npos);
  // The log and output streams too (never collected).
  testing::internal::CaptureStderr();
  for (int k = 0; k < 100000; ++k) omlog() << "Unsupported keyword : format " << line << "\n";
  omlog().flush();
  const std::string logged = testing::internal::GetCapturedStderr();
  EXPECT_LT(logged.size(), 70000u) << "10 MB logged";
}

}  // namespace vg
