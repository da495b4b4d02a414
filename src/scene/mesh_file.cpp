#include "scene/mesh_file.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "scene/coordinate_bound.h"
#include "scene/mesh_file_checks.h"
#include "scene/openmesh_messages.h"

namespace vg {

namespace {
struct DoubleTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;
}  // namespace

ShapeData read_mesh_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": mesh file not found");
  // A folder (an empty "mesh" name) or a device such as /dev/zero, which would be read without end.
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": not a regular file");
  check_mesh_file_text(path);
  TriMesh mesh;
  mesh.request_vertex_normals();
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexNormal;
  // Anything the importer complains about (invalid indices, non-manifold "complex edges") would silently
  // drop faces: collect its messages and refuse the mesh instead.
  OpenMeshMessages complaints;
  const bool ok = OpenMesh::IO::read_mesh(mesh, path, opt);
  if (!ok) throw std::runtime_error(path + ": cannot read mesh (OBJ, PLY or OFF expected)");
  const std::string message = complaints.first();
  if (!message.empty()) {
    throw std::runtime_error(path + ": cannot use mesh (" + message + ")");
  }
  if (mesh.n_faces() == 0) throw std::runtime_error(path + ": mesh has no faces");
  ShapeData s;
  for (auto v : mesh.vertices()) {
    auto p = mesh.point(v);
    s.positions.push_back({p[0], p[1], p[2]});
    if (opt.check(OpenMesh::IO::Options::VertexNormal)) {
      auto n = mesh.normal(v);
      s.normals.push_back({n[0], n[1], n[2]});
    }
  }
  for (auto f : mesh.faces()) {
    std::array<uint32_t, 3> tri{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (k < 3) tri[k] = uint32_t(v.idx());
      ++k;
    }
    if (k != 3) throw std::runtime_error(path + ": face " + std::to_string(f.idx()) + " is not a triangle");
    s.triangles.push_back(tri);
  }
  return s;
}

void validate_shape(const ShapeData& s, const std::string& what) {
  for (size_t i = 0; i < s.positions.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(s.positions[i][c]))
        throw std::runtime_error(what + ": vertex " + std::to_string(i) + " is not finite");
      else if (!traceable(s.positions[i][c]))  // also keeps the areas below finite
        throw std::runtime_error(what + ": vertex " + std::to_string(i) + ": " +
                                 untraceable_message(s.positions[i][c]));
  for (size_t i = 0; i < s.normals.size(); ++i) {
    double l = length(s.normals[i]);
    if (!std::isfinite(l) || l < 1e-12)
      throw std::runtime_error(what + ": vertex normal " + std::to_string(i) +
                               " is not a finite non-zero vector");
  }
  // Zero-area triangles have no normal and break re-intersection: refuse them (relative to the mesh size).
  Vec3d lo(1e300), hi(-1e300);
  for (const auto& p : s.positions)
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
  const double extent = length(hi - lo);
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    for (uint32_t i : tri)
      if (i >= s.positions.size())
        throw std::runtime_error(what + ": triangle " + std::to_string(t) + " refers to a missing vertex");
    Vec3d n = cross(s.positions[tri[1]] - s.positions[tri[0]], s.positions[tri[2]] - s.positions[tri[0]]);
    if (!(length(n) > 1e-14 * extent * extent))
      throw std::runtime_error(what + ": triangle " + std::to_string(t) + " has zero area (degenerate)");
  }
}

}  // namespace vg
