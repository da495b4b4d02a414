#pragma once
// The edges of every mesh, merged with OpenMesh (Li et al. 2018; ALGORITHMS.md §4): each edge keeps its two
// face normals (or is a boundary edge); edges between coplanar faces are dropped since they can never be a
// silhouette or a shading discontinuity. Vertices at the same position are welded first, so that meshes with
// split vertices (cylinder caps, per-face normals) get their real topology. Non-manifold edges are refused.
#include <vector>

#include "scene/scene.h"

namespace vg {

struct MeshEdge {
  int mesh = -1;
  uint32_t v0 = 0, v1 = 0;  ///< vertex indices into the mesh (a representative of each welded position)
  Vec3d n0, n1;             ///< unit normals of the two faces (n1 unused for boundary edges)
  bool boundary = false;
  /// The shading jumps across the edge even where both faces are seen: a flat-shaded mesh, or vertex
  /// normals split along it (a cylinder's cap rim). Such an edge is a discontinuity whenever a face is
  /// visible, not only as a silhouette.
  bool crease = false;
};

struct EdgeSet {
  std::vector<MeshEdge> edges;
  size_t dropped_coplanar = 0;
};

/// All candidate edges of the scene's meshes (at θ₀). Throws std::runtime_error naming the object on a
/// non-manifold mesh.
EdgeSet extract_edges(const Scene& scene);
/// Candidate edges of one mesh.
EdgeSet extract_edges(const Scene& scene, int mesh);

/// Whether e is a silhouette seen from p: a boundary edge, or one face towards p and the other away.
bool is_silhouette(const MeshEdge& e, const Vec3d& v0, const Vec3d& p);
/// Whether e can be a discontinuity of what p sees: a silhouette, or a crease with a face towards p.
bool is_discontinuity(const MeshEdge& e, const Vec3d& v0, const Vec3d& p);
/// The arc (radians) that e subtends on the sphere of directions at x when it can be a discontinuity of what
/// x sees, else 0: also 0 when x lies on the edge's line, and, with `above`, when e lies entirely on or below
/// the plane through x with that normal (a reflecting surface integrates nothing there). Both the linear
/// scan and the edge hierarchy sample by it.
double discontinuity_arc(const MeshEdge& e, const Mesh& mesh, const Vec3d& x, const Vec3d* above);

}  // namespace vg
