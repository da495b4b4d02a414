#pragma once
// Outputs are written under a temporary name and renamed, so a failed run leaves nothing half-written.
#include <filesystem>
#include <functional>
#include <string>

namespace vg {

/// Calls write(tmp_path) then renames tmp_path to path. On any exception removes tmp_path and rethrows.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);
/// Writes a text file atomically.
void write_text_file(const std::string& path, const std::string& text);
/// Reads a whole file; throws std::runtime_error("cannot read FILE") when it cannot.
std::string read_text_file(const std::string& path);

}  // namespace vg
