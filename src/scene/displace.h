#pragma once
// Random displacement along the normals: geometric roughness at the scale of the triangles (paper Fig. 10),
// which multiplies the silhouette edges seen from any point.
#include <cstdint>

#include "scene/shapes.h"

namespace vg {

/// Moves every vertex along its unit normal by amplitude · u, u uniform in [−1, 1) from a hash of (seed,
/// vertex), then recomputes smooth normals. Normals come from the shape, or area-weighted ones when it has
/// none. Vertices at the same position (split seams) move as one, by the first one's number along their
/// summed normal, so no crack opens. Throws std::invalid_argument unless 0 <= amplitude < 1 (object units).
ShapeData displace_along_normals(ShapeData s, double amplitude, uint64_t seed);

}  // namespace vg
