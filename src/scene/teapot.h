#pragma once
// The Utah teapot (Newell) from its 32 bicubic Bézier patches: rim, body, handle, spout, lid and bottom.
// The data file (data/utah-teapot-patches.txt) is compiled into the library, so no file is read at run time.
// Object space as in the data: z up, the bottom at z = 0, the spout towards +x.
#include <array>
#include <string_view>
#include <vector>

#include "scene/shapes.h"

namespace vg {

/// Control points of a bicubic Bézier patch, row-major: point (r, c) is at 4 r + c.
using BezierPatch = std::array<Vec3d, 16>;

/// The text of data/utah-teapot-patches.txt, verbatim (generated source, see CMakeLists.txt).
std::string_view teapot_patch_text();

/// Parses the patch format: '#' comment lines, "patches N", then per patch a line "patch" and 16 lines
/// "x y z". Throws std::runtime_error naming the line on anything else.
std::vector<BezierPatch> parse_bezier_patches(std::string_view text);

/// P(u, v) = Σ_r Σ_c B_r(u) B_c(v) P_rc with the cubic Bernstein polynomials B; u walks the rows.
Vec3d eval_bezier_patch(const BezierPatch& p, double u, double v);

/// Every patch evaluated on an (n+1)² grid (n quads per side, two triangles each); vertices welded across
/// patch borders and where a border collapses to a point, the triangles that collapse with it dropped; each
/// connected shell oriented outwards; smooth (area-weighted) normals; no uvs.
ShapeData tessellate_bezier_patches(const std::vector<BezierPatch>& patches, int n);

/// The teapot at `resolution` quads per patch side (2..256): 64 n² − 8 n triangles, since the 8 patches of
/// the lid top and the bottom each lose the n triangles along the border that collapses to their pole.
/// At n = 1 the handle's and spout's cross-sections have two vertices, so each tube flattens into a doubled
/// sheet whose edges four patches share: not a manifold, refused (std::runtime_error).
ShapeData make_teapot(int resolution);

}  // namespace vg
