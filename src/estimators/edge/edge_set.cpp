#include "estimators/edge/edge_set.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "scene/openmesh_messages.h"

namespace vg {

namespace {
using TopologyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
constexpr double kCoplanarCos = 1 - 1e-9;
constexpr double kSameNormalCos = 1 - 1e-6;

// How many distinct positions (weld representatives) there are.
size_t vertex_of_count(const std::vector<uint32_t>& rep) {
  size_t n = 0;
  for (uint32_t i = 0; i < rep.size(); ++i) n += rep[i] == i;
  return n;
}

// The shading normal triangle t gives the welded vertex `at` (rep maps vertices to their representative).
const Vec3d& normal_in(const Mesh& mesh, const std::vector<uint32_t>& rep, size_t t, uint32_t at) {
  const auto& tri = mesh.triangles[t];
  for (uint32_t v : tri)
    if (rep[v] == at) return mesh.normals[v];
  return mesh.normals[tri[0]];  // unreachable: the edge's faces contain both its vertices
}
}  // namespace

EdgeSet extract_edges(const Scene& scene, int m) {
  const Mesh& mesh = scene.meshes[m];
  EdgeSet out;
  // Weld vertices with identical positions; `rep` maps each vertex to its representative.
  const std::vector<uint32_t> rep = weld_coincident_vertices(mesh.positions);
  TopologyMesh topo;
  topo.reserve(vertex_of_count(rep), 3 * mesh.triangles.size() / 2 + 16, mesh.triangles.size());
  std::vector<TopologyMesh::VertexHandle> handle_of(mesh.positions.size());
  std::vector<uint32_t> vertex_of;  // OpenMesh vertex index -> representative mesh vertex
  for (uint32_t i = 0; i < rep.size(); ++i)
    if (rep[i] == i) {
      handle_of[i] = topo.add_vertex(TopologyMesh::Point(0, 0, 0));
      vertex_of.push_back(i);
    }
  std::vector<Vec3d> face_normal;
  face_normal.reserve(mesh.triangles.size());
  OpenMeshMessages quiet;  // a refused face gets the error below, not OpenMesh's own line on stderr
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const std::array<TopologyMesh::VertexHandle, 3> vh = {handle_of[rep[tri[0]]], handle_of[rep[tri[1]]],
                                                          handle_of[rep[tri[2]]]};
    if (vh[0] == vh[1] || vh[1] == vh[2] || vh[0] == vh[2])
      throw std::runtime_error("object '" + mesh.name + "': triangle " + std::to_string(t) +
                               " collapses when coincident vertices are welded");
    if (!topo.add_face(vh[0], vh[1], vh[2]).is_valid())
      throw std::runtime_error(
          "object '" + mesh.name + "': non-manifold edge or inconsistent orientation at triangle " +
          std::to_string(t) + " (edge sampling needs a manifold, consistently oriented mesh)");
    const Vec3d &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]], &c = mesh.positions[tri[2]];
    face_normal.push_back(normalize(cross(b - a, c - a)));
  }
  out.edges.reserve(topo.n_edges());
  for (auto e : topo.edges()) {
    auto h0 = topo.halfedge_handle(e, 0), h1 = topo.halfedge_handle(e, 1);
    auto f0 = topo.face_handle(h0), f1 = topo.face_handle(h1);
    MeshEdge me;
    me.mesh = m;
    me.v0 = vertex_of[topo.from_vertex_handle(h0).idx()];
    me.v1 = vertex_of[topo.to_vertex_handle(h0).idx()];
    if (!f0.is_valid() || !f1.is_valid()) {
      me.boundary = true;
      me.n0 = face_normal[(f0.is_valid() ? f0 : f1).idx()];
    } else {
      me.n0 = face_normal[f0.idx()];
      me.n1 = face_normal[f1.idx()];
      const bool coplanar = dot(me.n0, me.n1) > kCoplanarCos;
      if (mesh.normals.empty())
        me.crease = !coplanar;  // flat shading jumps wherever the face normal does
      else
        for (uint32_t at : {me.v0, me.v1})
          me.crease = me.crease || dot(normal_in(mesh, rep, f0.idx(), at),
                                       normal_in(mesh, rep, f1.idx(), at)) < kSameNormalCos;
      // Coplanar faces with one shading normal: the edge can never be seen as a discontinuity.
      if (coplanar && !me.crease) {
        ++out.dropped_coplanar;
        continue;
      }
    }
    out.edges.push_back(me);
  }
  return out;
}

EdgeSet extract_edges(const Scene& scene) {
  EdgeSet all;
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    EdgeSet e = extract_edges(scene, int(m));
    if (all.edges.empty())
      all.edges = std::move(e.edges);
    else
      all.edges.insert(all.edges.end(), e.edges.begin(), e.edges.end());
    all.dropped_coplanar += e.dropped_coplanar;
  }
  return all;
}

bool is_silhouette(const MeshEdge& e, const Vec3d& v0, const Vec3d& p) {
  if (e.boundary) return true;
  return (dot(e.n0, p - v0) > 0) != (dot(e.n1, p - v0) > 0);
}

bool is_discontinuity(const MeshEdge& e, const Vec3d& v0, const Vec3d& p) {
  if (is_silhouette(e, v0, p)) return true;
  return e.crease && dot(e.n0, p - v0) > 0;  // both faces towards p: a shading edge
}

double discontinuity_arc(const MeshEdge& e, const Mesh& mesh, const Vec3d& x, const Vec3d* above) {
  const Vec3d& v0 = mesh.positions[e.v0];
  if (!is_discontinuity(e, v0, x)) return 0;
  const Vec3d d0 = v0 - x, d1 = mesh.positions[e.v1] - x;
  const double l0 = length(d0), l1 = length(d1);
  if (!(l0 > 1e-9 && l1 > 1e-9)) return 0;
  if (above && std::max(dot(*above, d0) / l0, dot(*above, d1) / l1) <= 1e-9) return 0;
  const double arc = std::acos(std::clamp(dot(d0 / l0, d1 / l1), -1.0, 1.0));
  if (!(arc > 1e-12) || !(length(cross(d0, d1)) > 1e-12 * l0 * l1)) return 0;  // x on the edge's line
  return arc;
}

}  // namespace vg
