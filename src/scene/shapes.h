#pragma once
// Procedural shapes in object space. Smooth shapes carry vertex normals; flat ones (cube, rectangle) none.
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.h"

namespace vg {

struct ShapeData {
  std::vector<Vec3d> positions, normals;
  std::vector<Vec2d> uvs;
  std::vector<std::array<uint32_t, 3>> triangles;
};

/// [-1, 1]² in the z = 0 plane, facing +z, uv over [0, 1]².
ShapeData make_rectangle();
/// Unit disk in z = 0 facing +z; u = radius (0 at the centre, 1 at the rim), v = angle / 2π.
ShapeData make_disk(int segments, int rings);
/// [-1, 1]³ with 8 shared vertices and 12 outward-facing triangles (flat shading).
ShapeData make_cube();
/// Unit icosphere: the icosahedron subdivided `subdivisions` times (20·4^s triangles), smooth normals.
ShapeData make_icosphere(int subdivisions);
/// Unit geodesic sphere of any resolution: every icosahedron face split into a frequency² grid of triangles
/// (20·f² triangles, 30·f² edges), vertices projected onto the sphere, smooth normals. Lets experiments
/// pick an edge count (e.g. f = 23, 66, 183 for about 16K, 130K, 1M edges).
ShapeData make_geodesic_sphere(int frequency);
/// Unit latitude–longitude sphere: u = longitude (atan2(y, x) / 2π + ½), v = colatitude / π (0 at +z),
/// (segments + 1) × (rings + 1) vertices with the seam and the poles duplicated so that uv is continuous on
/// every triangle (what a texture needs), one triangle per quad at the poles, smooth normals.
ShapeData make_uv_sphere(int segments, int rings);
/// Radius 1, z in [-1, 1], smooth sides; flat caps when capped (their own vertices).
ShapeData make_cylinder(int segments, bool capped);
/// A (nx × ny)-vertex grid over [-1, 1]² with z = heights[j * nx + i], smooth normals, uv over [0, 1]².
ShapeData make_heightfield(int nx, int ny, const std::vector<double>& heights);

/// Sets every vertex normal to the normalised sum of its triangles' area-weighted normals (uvs untouched).
void set_smooth_normals(ShapeData& s);

}  // namespace vg
