#pragma once
// OBJ / PLY / OFF meshes read through OpenMesh (polygons are triangulated on load).
#include <string>

#include "scene/shapes.h"

namespace vg {

/// Reads a mesh file; vertex normals are kept when the file has them. Throws std::runtime_error naming the
/// file.
ShapeData read_mesh_file(const std::string& path);

/// Checks that every position is finite and within the coordinate bound (coordinate_bound.h), every normal
/// finite and every triangle of non-zero area; throws
/// std::runtime_error("<what>: vertex 12 is not finite") and the like.
void validate_shape(const ShapeData& shape, const std::string& what);

}  // namespace vg
