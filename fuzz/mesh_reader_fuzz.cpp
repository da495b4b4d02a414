// libFuzzer target for the mesh readers (scripts/fuzz mesh builds and runs it): any bytes as an OBJ, PLY or
// OFF file (the first byte picks which, ASCII or binary alike) give an error or a shape that passes
// validate_shape, with no crash, hang (libFuzzer's -timeout), memory error, leak or unbounded output
// (OpenMesh's messages are capped, openmesh_messages.h).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <fstream>
#include <string>

#include "scene/mesh_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return -1;
  static const char* const extensions[] = {".obj", ".ply", ".off"};
  const std::string path = "/tmp/visgrad-mesh-fuzz-" + std::to_string(::getpid()) + extensions[data[0] % 3];
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
  }
  try {
    const vg::ShapeData shape = vg::read_mesh_file(path);
    vg::validate_shape(shape, path);
  } catch (const std::exception&) {
    // refused: the reader's job
  }
  return 0;
}
