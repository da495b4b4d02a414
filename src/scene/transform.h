#pragma once
// An object's placement (its "transform": scale, then Euler rotation, then translation) and what it does to a
// shape's positions and normals.
#include "scene/scene.h"
#include "scene/shapes.h"

namespace vg {

struct Transform {
  Vec3d translate{0.0}, rotate{0.0}, scale{1.0};
};

/// Rotation by Euler angles in degrees, applied about x, then y, then z.
Vec3d rotate_euler(const Vec3d& v, const Vec3d& deg);
/// A normal under the scale (the inverse transpose: n / scale), of unit length.
Vec3d scaled_normal(const Vec3d& n, const Vec3d& scale);
/// The shape placed in world space: positions, normals, the winding restored under a mirroring scale, and
/// the centre of its bounding box (the pivot of rotate and scale parameters).
Mesh to_world(const ShapeData& s, const Transform& t);

}  // namespace vg
