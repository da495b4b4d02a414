#include "scene/mesh_file_checks.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "scene/coordinate_bound.h"

namespace vg {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

std::string lower(const std::string& t) {
  std::string s;
  for (char c : t) s += char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool non_finite_token(const std::string& token) {
  const std::string t = lower(token);
  const size_t start = (t[0] == '-' || t[0] == '+') ? 1 : 0;
  return t.compare(start, 3, "nan") == 0 || t.compare(start, 3, "inf") == 0;
}

// The whole token as a number, or false.
bool parse_number(const std::string& token, double& x) {
  char* end = nullptr;
  x = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0';
}

// Bytes a PLY scalar type takes in a binary file; 0 for a name PLY does not define.
int ply_type_size(const std::string& type) {
  static const std::map<std::string, int> sizes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

// Where a PLY header ends it must say so within this many bytes; a real one is a few hundred.
constexpr std::uintmax_t kMaxPlyHeader = 1 << 16;

struct PlyElement {
  std::string name;
  std::uintmax_t count = 0;
  std::uintmax_t min_bytes = 0;  // the fewest bytes one entry takes (binary), or properties (ASCII)
};

// Reads the header up to end_header; returns whether the body is ASCII, with the header's line count in
// `lines`.
bool check_ply_header(const std::string& path, std::ifstream& in, int& lines) {
  const std::uintmax_t size = std::filesystem::file_size(path);
  std::string line;
  bool ascii = false, has_format = false;
  std::vector<PlyElement> elements;
  for (int n = 1;; ++n) {
    if (!std::getline(in, line)) fail(path, "PLY header has no end_header line (a truncated file?)");
    if (std::uintmax_t(in.tellg()) > kMaxPlyHeader)
      fail(path,
           "PLY header has no end_header line within its first " + std::to_string(kMaxPlyHeader) + " bytes");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    const std::string at = "PLY header line " + std::to_string(n);
    if (n == 1) {
      if (key != "ply") fail(path, at + " is not 'ply'");
      continue;
    }
    if (key == "end_header") {
      lines = n;
      break;
    }
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string format;
      words >> format;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        fail(path, at + ": unknown format '" + format + "'");
      ascii = format == "ascii", has_format = true;
    } else if (key == "element") {
      PlyElement e;
      std::string count;
      words >> e.name >> count;
      double c;
      if (e.name.empty() || !parse_number(count, c) || !(c >= 0) || c != double(std::uintmax_t(c)))
        fail(path, at + ": 'element' needs a name and a count");
      e.count = std::uintmax_t(c);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) fail(path, at + ": a property before any element");
      std::string type, name;
      words >> type;
      int bytes;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        if (!ply_type_size(count_type) || !ply_type_size(item_type))
          fail(path, at + ": unknown list types '" + count_type + " " + item_type + "'");
        bytes = ply_type_size(count_type);  // a list may be empty
      } else {
        bytes = ply_type_size(type);
        if (!bytes) fail(path, at + ": unknown property type '" + type + "'");
      }
      words >> name;
      if (name.empty()) fail(path, at + ": a property without a name");
      elements.back().min_bytes += ascii ? 1 : std::uintmax_t(bytes);
    } else {
      fail(path, at + " is not a PLY header line ('" + key.substr(0, 40) + "')");
    }
  }
  if (!has_format) fail(path, "PLY header has no format line");
  // Each entry of an element takes at least min_bytes (binary) or one character and a separator per
  // property (ASCII): a count the rest of the file cannot hold is a fault of the file, not a reason to
  // allocate it.
  const std::uintmax_t body = size - std::min<std::uintmax_t>(size, std::uintmax_t(in.tellg()));
  for (const PlyElement& e : elements) {
    const std::uintmax_t per_entry = ascii ? 2 * std::max<std::uintmax_t>(1, e.min_bytes) : e.min_bytes;
    if (per_entry > 0 && e.count > body / per_entry)
      fail(path, "PLY header declares " + std::to_string(e.count) + " " + e.name +
                     " entries, more than the " + std::to_string(body) + " bytes after its header can hold");
  }
  return ascii;
}

// The text of an OBJ or OFF file or of an ASCII PLY body: the first non-finite number, and (OBJ) the first
// vertex coordinate beyond the coordinate bound.
void check_numbers(const std::string& path, std::ifstream& in, int first_line, bool obj) {
  std::string line;
  for (int n = first_line; std::getline(in, line); ++n) {
    std::istringstream tokens(line);
    std::string t;
    bool vertex = false;
    for (int i = 0; tokens >> t; ++i) {
      if (t[0] == '#') break;
      if (i == 0 && obj) vertex = t == "v";
      if (non_finite_token(t)) fail(path, "line " + std::to_string(n) + " has a non-finite number");
      double x;
      if (vertex && i > 0 && parse_number(t, x) && !traceable(x))
        fail(path, "line " + std::to_string(n) + ": vertex coordinate " + untraceable_message(x));
    }
  }
}

}  // namespace

void check_mesh_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open mesh file");
  std::string first;
  std::getline(in, first);
  if (!first.empty() && first.back() == '\r') first.pop_back();
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (first == "ply" || ext == ".ply") {
    in.seekg(0);
    int header_lines = 0;
    if (check_ply_header(path, in, header_lines)) check_numbers(path, in, header_lines + 1, false);
    return;  // a binary body is not text
  }
  in.seekg(0);
  check_numbers(path, in, 1, ext == ".obj");
}

}  // namespace vg
