#pragma once
// Checks of a mesh file's own text made before OpenMesh reads it, so that what OpenMesh would skip, loop on
// or misreport becomes one clear error naming the fault: OpenMesh's readers skip values they cannot parse
// ("nan") and go on; its PLY reader loops without end, printing "Unsupported entry type" on every turn, on a
// header that never ends (a truncated download); a header declaring more vertices than the file holds ends
// in std::bad_alloc; and an OBJ coordinate beyond float's range reads as "Face contains invalid vertex
// index".
#include <string>

namespace vg {

/// Throws std::runtime_error("<path>: …") when the file's text shows a fault OpenMesh would not name: a
/// non-finite number, an OBJ vertex coordinate beyond the coordinate bound (coordinate_bound.h), or a PLY
/// header that does not end, has a line it cannot hold, or declares more elements than the file's size can
/// hold.
void check_mesh_file_text(const std::string& path);

}  // namespace vg
