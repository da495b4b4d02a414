// Mesh files that OpenMesh would loop on, run out of memory on, or misreport: each is one error naming the
// fault, at once, with nothing on stderr.
#include "scene/mesh_file.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>

#include "core/atomic_file.h"
#include "test_util.h"

namespace vg {

namespace {

// The message read_mesh_file throws for `text` written to a file `name`, and how long it took; stderr must
// stay empty.
struct Outcome {
  std::string message;
  double seconds = 0;
};
Outcome read_text(const std::string& name, const std::string& text) {
  const auto dir = test::fresh_dir("mesh-file");
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  Outcome out;
  testing::internal::CaptureStderr();
  const auto start = std::chrono::steady_clock::now();
  try {
    read_mesh_file(path);
    out.message = "(read)";
  } catch (const std::exception& e) {
    out.message = e.what();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << name;
  std::filesystem::remove_all(dir);
  return out;
}

bool says(const Outcome& o, const std::string& what) { return o.message.find(what) != std::string::npos; }

}  // namespace

// A truncated download: OpenMesh's PLY reader looped for ever on it, printing "Unsupported entry type".
TEST(MeshFile, PlyHeaderThatNeverEndsIsAnErrorAtOnce) {
  const Outcome o = read_text("cut.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
  EXPECT_TRUE(says(o, "no end_header")) << o.message;
  EXPECT_LT(o.seconds, 1.0);
  // Binary junk after a plausible start.
  std::string junk = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n";
  for (int i = 0; i < 2500; ++i) junk += char((i * 7919) % 251);
  const Outcome j = read_text("junk.ply", junk);
  EXPECT_TRUE(says(j, "PLY header")) << j.message;
  EXPECT_LT(j.seconds, 1.0);
}

TEST(MeshFile, PlyDeclaringMoreVerticesThanItHoldsNamesTheCount) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  const Outcome o = read_text("huge.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_TRUE(says(o, "declares 1000000000 vertex entries")) << o.message;  // was std::bad_alloc
  const Outcome b = read_text("huge_binary.ply",
                              "ply\nformat binary_little_endian 1.0\nelement vertex 5000\n"
                              "property float x\nproperty float y\nproperty float z\n"
                              "end_header\n" +
                                  std::string(120, '\0'));
  EXPECT_TRUE(says(b, "declares 5000 vertex entries, more than the 120 bytes")) << b.message;
}

TEST(MeshFile, PlyHeaderLinesPlyDoesNotHaveAreNamed) {
  EXPECT_TRUE(
      says(read_text("t.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float16 x\nend_header\n"),
           "unknown property type 'float16'"));
  EXPECT_TRUE(says(read_text("f.ply", "ply\nformat ebcdic 1.0\nend_header\n"), "unknown format 'ebcdic'"));
  // Found by fuzzing: junk for the version made OpenMesh's reader log "Unsupported keyword" without end.
  const Outcome v = read_text("v.ply", "ply\nformat binary_little_endian " + std::string(80, '\xb9') +
                                           "1.0\nelement vertex 3\nend_header\n");
  EXPECT_TRUE(says(v, "line 2: expected 'format binary_little_endian 1.0'")) << v.message;
  EXPECT_LT(v.seconds, 1.0);
  EXPECT_TRUE(says(read_text("k.ply", "ply\nformat ascii 1.0\nvertices 3\nend_header\n"),
                   "line 3 is not a PLY header line"));
  // Found by fuzzing: on these OpenMesh's PLY reader looped for ever.
  EXPECT_TRUE(says(read_text("o.ply",
                             "ply\nformat ascii 1.0\nelement vertex 3\nobj_info \\loat property floa\x01\n"
                             "end_header\n0 0 0\n"),
                   "line 4 has a byte that is not text (1)"));
  EXPECT_TRUE(
      says(read_text("p.ply", "ply\nformat ascii 1.0\nelement vertex 3\nobj_info property x\nend_header\n"),
           "line 4: obj_info holds the header keyword 'property'"));
  EXPECT_TRUE(says(read_text("c.ply", "ply\nformat ascii 1.0\nelement vertex .0\nend_header\n"),
                   "line 3: expected 'element NAME COUNT', COUNT in digits"));
  EXPECT_TRUE(
      says(read_text("x.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x y\nend_header\n"),
           "line 4: a property line ends after its name"));
}

// OpenMesh read 1e300 as a float and reported "Face contains invalid vertex index".
TEST(MeshFile, ObjCoordinateBeyondTheBoundIsNamed) {
  const Outcome o = read_text("far.obj", "v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_TRUE(says(o, "line 2: vertex coordinate 1e+300 is beyond ±1e11")) << o.message;
  EXPECT_TRUE(
      says(read_text("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "line 2 has a non-finite"));
}

// Found by fuzz/mesh_reader_fuzz.cpp: an ASCII PLY whose face list count reads -1, on which OpenMesh's
// reader ran for minutes appending vertex handles.
TEST(MeshFile, PlyBodyThatDisagreesWithItsHeaderIsAnErrorAtOnce) {
  const std::string path = std::string(VISGRAD_SOURCE_DIR) + "/tests/data/meshes/ply_list_count_negative.ply";
  const Outcome o = read_text("count.ply", read_text_file(path));
  EXPECT_TRUE(says(o, "line 24: a list count must be an integer in [0, 65536], not -1")) << o.message;
  EXPECT_LT(o.seconds, 1.0);
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  EXPECT_TRUE(says(read_text("short.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n"),
                   "PLY body ends in face entry 0 of its 1"));
  EXPECT_TRUE(says(read_text("word.ply", header + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"),
                   "line 11: 'zero' is not a number"));
}

// Found by fuzz/mesh_reader_fuzz.cpp: "f /1 2 3" made OpenMesh's OBJ reader fail an assertion, which aborted
// the process (exit 134); "f !!!" was skipped without a word.
TEST(MeshFile, ObjFaceCornersWithoutAVertexIndexAreNamed) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_TRUE(
      says(read_text("slash.obj", tri + "f /1 2 3\n"), "line 4: face corner '/1' has no vertex index"));
  EXPECT_TRUE(says(read_text("bang.obj", tri + "f !!!\n"), "line 4: face corner '!!!'"));
  EXPECT_TRUE(says(read_text("two.obj", tri + "f 1 2\n"), "line 4: a face needs at least three corners"));
  EXPECT_EQ(
      read_text("forms.obj", tri + "v 1 1 0\nvt 0 0\nvn 0 0 1\nf 1/1 2/1 3/1\nf 2//1 4//1 -2//1\n").message,
      "(read)");
}

// Files that are fine still read: an ASCII PLY and a binary one with their header's CRLF line ends.
TEST(MeshFile, WellFormedPlyStillReads) {
  const Outcome a = read_text("ok.ply",
                              "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 3\r\n"
                              "property float x\r\nproperty float y\r\nproperty float z\r\n"
                              "element face 1\r\nproperty list uchar int vertex_indices\r\n"
                              "end_header\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n");
  EXPECT_EQ(a.message, "(read)");
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  binary.append(reinterpret_cast<const char*>(v), sizeof v);
  const unsigned char n = 3;
  const int f[3] = {0, 1, 2};
  binary.append(reinterpret_cast<const char*>(&n), 1);
  binary.append(reinterpret_cast<const char*>(f), sizeof f);
  EXPECT_EQ(read_text("ok_binary.ply", binary).message, "(read)");
}

// Found by fuzz/mesh_reader_fuzz.cpp: an OFF file whose vertex count was cut to 14 of its 29 vertices, so
// that vertex lines read as faces and a face line ends in binary junk. OpenMesh's reader ran for minutes
// appending vertex handles; the check names the first line that is not a face.
TEST(MeshFile, OffWhoseLinesAreNotWhatItsCountsSayIsAnErrorAtOnce) {
  const std::string path =
      std::string(VISGRAD_SOURCE_DIR) + "/tests/data/meshes/off_face_count_beyond_vertices.off";
  const Outcome o = read_text("cut.off", read_text_file(path));
  EXPECT_TRUE(says(o, "line 17: a face is 'n i1 … in'")) << o.message;
  EXPECT_LT(o.seconds, 1.0);
  EXPECT_TRUE(says(read_text("few.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                   "vertex index 7 is not one of the 3 vertices"));
  EXPECT_TRUE(says(read_text("huge.off", "OFF\n1000000000 1 0\n0 0 0\n"), "declares 1000000000 vertices"));
  // Found by fuzzing: OpenMesh took the counts from the line after "OFF\r28 9 38 0" (the first vertex: −1).
  EXPECT_TRUE(
      says(read_text("cr.off", "OFF\r28 9 38 0\n-1 -1 0\n"), "the OFF keyword stands alone on its line"));
  // Found by fuzzing (UBSan): a count beyond any integer type was converted to one.
  EXPECT_TRUE(says(read_text("vast.off", "OFF\n29 44444444444444444444438 0\n0 0 0\n"),
                   "declares 29 vertices and 4.44444e+22"));
  // Found by fuzzing: OpenMesh read "OFF\x7f0 -0 0." its own way and reserved 49 GB.
  EXPECT_TRUE(says(read_text("glued.off", std::string("OFF\x7f"
                                                      "0 -0 0.\n") +
                                              std::string(64, '\0')),
                   "is not an OFF keyword"));
  EXPECT_EQ(read_text("ok.off", "OFF\n3 1 0\n\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").message, "(read)");
  // OpenMesh reads no comment after the keyword (it spent 3.6 s on this one and found no faces).
  EXPECT_TRUE(says(read_text("comment.off", "OFF\n# a comment\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                   "line 2: expected the vertex and face counts"));
}

}  // namespace vg
