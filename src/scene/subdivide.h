#pragma once
// Loop subdivision of generator shapes (OpenMesh's uniform Loop subdivider): every level splits each
// triangle into four and moves the vertices towards the limit surface, a smooth (C² almost everywhere)
// approximation of the control mesh. Used to give a shape a chosen edge count (paper Fig. 10).
#include <cstddef>

#include "scene/shapes.h"

namespace vg {

/// The scene loader refuses subdivisions beyond this many triangles (memory, Embree build time).
constexpr size_t kMaxSubdividedTriangles = 40'000'000;

/// `levels` Loop subdivisions (triangles × 4^levels), then smooth normals; uvs are dropped. Borders follow
/// the boundary rule (cubic B-spline of the border polygon), so seams of split vertices that share the same
/// border polygon (cylinder caps) stay closed. Throws std::runtime_error when s is not an oriented manifold.
ShapeData loop_subdivide(const ShapeData& s, int levels);

}  // namespace vg
