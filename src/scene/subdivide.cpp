#include "scene/subdivide.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <algorithm>
#include <stdexcept>
#include <string>

#include "scene/openmesh_messages.h"

namespace vg {

namespace {
struct DoubleTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using LoopMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;
}  // namespace

ShapeData loop_subdivide(const ShapeData& s, int levels) {
  if (levels <= 0) return s;
  LoopMesh mesh;
  mesh.reserve(s.positions.size(), s.positions.size() + s.triangles.size(), s.triangles.size());
  std::vector<LoopMesh::VertexHandle> vh;
  vh.reserve(s.positions.size());
  for (const Vec3d& p : s.positions) vh.push_back(mesh.add_vertex({p.x, p.y, p.z}));
  {
    OpenMeshMessages quiet;  // a refused face gets the error below, not OpenMesh's own line on stderr
    for (size_t t = 0; t < s.triangles.size(); ++t) {
      const auto& tri = s.triangles[t];
      if (!mesh.add_face(vh[tri[0]], vh[tri[1]], vh[tri[2]]).is_valid())
        throw std::runtime_error("cannot subdivide: triangle " + std::to_string(t) +
                                 " makes the mesh non-manifold or inconsistently oriented");
    }
  }
  // LoopT tabulates its weights per valence up to 50 and indexes the table without a check; poles (the
  // teapot's lid top has valence 4n) exceed that. Subdivision adds only valences 6 and 4 (at borders).
  size_t max_valence = 6;
  for (auto v : mesh.vertices()) max_valence = std::max(max_valence, size_t(mesh.valence(v)));
  OpenMesh::Subdivider::Uniform::LoopT<LoopMesh, double> loop;
  loop.init_weights(max_valence + 1);
  loop.attach(mesh);
  loop(size_t(levels));
  loop.detach();

  ShapeData out;
  out.positions.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.positions.push_back({p[0], p[1], p[2]});
  }
  out.triangles.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::array<uint32_t, 3> tri{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) tri[k++] = uint32_t(v.idx());
    out.triangles.push_back(tri);
  }
  set_smooth_normals(out);
  return out;
}

}  // namespace vg
