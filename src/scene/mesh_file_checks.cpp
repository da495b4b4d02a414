#include "scene/mesh_file_checks.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/number_text.h"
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
  std::vector<bool> lists;       // per property: a list (a count, then that many values)
};

// Reads the header up to end_header; returns whether the body is ASCII, with the header's line count in
// `lines`.
bool check_ply_header(const std::string& path, std::ifstream& in, int& lines,
                      std::vector<PlyElement>& elements) {
  const std::uintmax_t size = std::filesystem::file_size(path);
  std::string line;
  bool ascii = false, has_format = false;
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
    // A header is text: OpenMesh's reader, meeting bytes it could not read, logged "Unsupported keyword"
    // without end (found by fuzzing).
    for (unsigned char c : line)
      if (c < 0x20 && c != '\t')
        fail(path, at + " has a byte that is not text (" + std::to_string(int(c)) + ")");
    if (key == "end_header") {
      lines = n;
      break;
    }
    if (key.empty() || key == "comment") continue;
    if (key == "obj_info") {
      // OpenMesh reads obj_info's words as header keywords: one of them there makes it read a property or an
      // element that is not one (fuzzing found "obj_info \loat property floa…" looping for ever).
      for (std::string w; words >> w;)
        if (w == "ply" || w == "format" || w == "element" || w == "property" || w == "end_header" ||
            w == "comment" || w == "obj_info")
          fail(path,
               at + ": obj_info holds the header keyword '" + w + "', which the reader would take as one");
      continue;
    }
    if (key == "format") {
      std::string format, version, extra;
      words >> format >> version >> extra;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        fail(path, at + ": unknown format '" + format.substr(0, 40) + "'");
      // OpenMesh's reader logged "Unsupported keyword" on a format line it could not read, without end.
      if (version != "1.0" || !extra.empty()) fail(path, at + ": expected 'format " + format + " 1.0'");
      ascii = format == "ascii", has_format = true;
    } else if (key == "element") {
      PlyElement e;
      std::string count, extra;
      words >> e.name >> count >> extra;
      // Digits only: OpenMesh's reader looped on a count of ".0" (found by fuzzing).
      if (e.name.empty() || count.empty() || count.size() > 18 || !extra.empty() ||
          count.find_first_not_of("0123456789") != std::string::npos)
        fail(path, at + ": expected 'element NAME COUNT', COUNT in digits");
      e.count = std::stoull(count);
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
      std::string extra;
      words >> name >> extra;
      if (name.empty()) fail(path, at + ": a property without a name");
      if (!extra.empty()) fail(path, at + ": a property line ends after its name");
      elements.back().min_bytes += ascii ? 1 : std::uintmax_t(bytes);
      elements.back().lists.push_back(type == "list");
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

// An ASCII PLY body against its header: each element's entries, each property one number or a list (a
// count, then that many numbers), every token a finite number. OpenMesh's reader went on after a count it
// could not use, appending vertex handles for minutes (found by fuzzing).
void check_ply_ascii_body(const std::string& path, std::ifstream& in, int first_line,
                          const std::vector<PlyElement>& elements) {
  std::string line;
  std::vector<std::string> tokens;
  size_t next_token = 0;
  int n = first_line - 1;
  // The next token and its line; false at the end of the file.
  auto next = [&](std::string& t) {
    while (next_token == tokens.size()) {
      if (!std::getline(in, line)) return false;
      ++n;
      tokens.clear(), next_token = 0;
      std::istringstream words(line);
      for (std::string w; words >> w;) tokens.push_back(w);
    }
    t = tokens[next_token++];
    return true;
  };
  auto number = [&](const std::string& what, std::uintmax_t entry, const PlyElement& e) {
    std::string t;
    if (!next(t))
      fail(path, "PLY body ends in " + e.name + " entry " + std::to_string(entry) + " of its " +
                     std::to_string(e.count) + " (" + what + " missing)");
    double x;
    if (non_finite_token(t)) fail(path, "line " + std::to_string(n) + " has a non-finite number");
    if (!parse_number(t, x))
      fail(path, "line " + std::to_string(n) + ": '" + t.substr(0, 40) + "' is not a number");
    return x;
  };
  for (const PlyElement& e : elements)
    for (std::uintmax_t entry = 0; entry < e.count; ++entry)
      for (bool list : e.lists) {
        if (!list) {
          number("a value", entry, e);
          continue;
        }
        const double count = number("a list's count", entry, e);
        if (!(count >= 0) || count != std::floor(count) || count > 1 << 16)
          fail(path, "line " + std::to_string(n) + ": a list count must be an integer in [0, 65536], not " +
                         number_text(count));
        for (int k = 0; k < int(count); ++k) number("a list's values", entry, e);
      }
}

// The text of an OBJ or OFF file or of an ASCII PLY body: the first non-finite number, and (OBJ) the first
// vertex coordinate beyond the coordinate bound.
void check_numbers(const std::string& path, std::ifstream& in, int first_line, bool obj) {
  std::string line;
  for (int n = first_line; std::getline(in, line); ++n) {
    std::istringstream tokens(line);
    std::string t;
    bool vertex = false, face = false;
    int corners = 0;
    for (int i = 0; tokens >> t; ++i) {
      if (t[0] == '#') break;
      if (i == 0 && obj) vertex = t == "v", face = t == "f";
      if (face && i > 0) {
        // v, v/vt, v//vn or v/vt/vn with v a non-zero integer (negative: counted from the end): OpenMesh's
        // reader aborted the process on "f /1 2 3" (an assertion) and skipped "f !!!" without a word.
        const std::string v = t.substr(0, t.find('/'));
        char* end = nullptr;
        const long index = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || index == 0)
          fail(path, "line " + std::to_string(n) + ": face corner '" + t.substr(0, 40) +
                         "' has no vertex index (v, v/vt, v//vn or v/vt/vn)");
        ++corners;
        continue;
      }
      if (non_finite_token(t)) fail(path, "line " + std::to_string(n) + " has a non-finite number");
      double x;
      if (vertex && i > 0 && parse_number(t, x) && !traceable(x))
        fail(path, "line " + std::to_string(n) + ": vertex coordinate " + untraceable_message(x));
    }
    if (face && corners < 3)
      fail(path, "line " + std::to_string(n) + ": a face needs at least three corners");
  }
}

// An ASCII OFF file's structure: the counts after the "OFF" keyword (on its line or the next), nV vertex
// lines of at least three numbers, nF face lines "n i1 … in" with 3 ≤ n and every index below nV. OpenMesh's
// reader went on after a token it could not parse, without end (a face line ending in junk kept it appending
// vertex handles for minutes). Binary OFF: the counts against the file's size.
void check_off(const std::string& path, std::ifstream& in, const std::string& keyword_line) {
  const std::uintmax_t size = std::filesystem::file_size(path);
  std::string line;
  int n = 1;
  std::vector<std::string> words;
  // The next line with tokens (blank lines skipped; OpenMesh's reader takes no comments after the keyword, so
  // a '#' is a token that is not a number here): false at the end of the file.
  auto next = [&](std::vector<std::string>& out) {
    out.clear();
    while (std::getline(in, line)) {
      ++n;
      std::istringstream tokens(line);
      for (std::string t; tokens >> t;) out.push_back(t);
      if (!out.empty()) return true;
    }
    return false;
  };
  std::istringstream first(keyword_line);
  std::string keyword;
  first >> keyword;
  // [ST][C][N][4][n]OFF, the keywords OpenMesh's reader knows; anything glued to them it reads its own way
  // (fuzzing found "OFF\x7f0 …", on which it reserved 49 GB).
  if (!std::regex_match(keyword, std::regex("(ST)?C?N?4?n?OFF")))
    fail(path, "line 1: '" + keyword.substr(0, 40) + "' is not an OFF keyword ([ST][C][N][4][n]OFF)");
  for (std::string t; first >> t;) words.push_back(t);
  const bool binary = !words.empty() && lower(words[0]) == "binary";
  if (binary) words.erase(words.begin());
  // OpenMesh's reader takes the counts from the next line only: on "OFF\r28 9 38 0" it read the first vertex
  // as counts and reserved memory for −1 vertices (found by fuzzing); "OFF 3 1 0" gave it no faces.
  if (!words.empty())
    fail(path, "line 1: the OFF keyword stands alone on its line (the counts go on the next), not '" +
                   keyword_line.substr(0, 40) + "'");
  if (!next(words)) fail(path, "OFF file has no vertex and face counts");
  double counts[2];
  for (int i = 0; i < 2; ++i)
    if (words.size() < 2 || !parse_number(words[i], counts[i]) || !(counts[i] >= 0) ||
        counts[i] != std::floor(counts[i]))
      fail(path, "line " + std::to_string(n) + ": expected the vertex and face counts of an OFF file");
  // Each vertex takes at least three numbers and each face four (binary: 12 and 16 bytes; text: a digit and a
  // separator each). Compared as numbers first: a count beyond any integer type is a count the file cannot
  // hold.
  const double per_vertex = binary ? 12 : 6, per_face = binary ? 16 : 8;
  if (counts[0] * per_vertex > double(size) || counts[1] * per_face > double(size))
    fail(path, "OFF file declares " + number_text(counts[0]) + " vertices and " + number_text(counts[1]) +
                   " faces, more than its " + std::to_string(size) + " bytes can hold");
  const std::uintmax_t nv = std::uintmax_t(counts[0]), nf = std::uintmax_t(counts[1]);
  if (binary) return;
  auto numbers = [&](size_t from) {
    for (size_t i = from; i < words.size(); ++i) {
      double x;
      if (non_finite_token(words[i])) fail(path, "line " + std::to_string(n) + " has a non-finite number");
      if (!parse_number(words[i], x))
        fail(path, "line " + std::to_string(n) + ": '" + words[i].substr(0, 40) + "' is not a number");
    }
  };
  for (std::uintmax_t v = 0; v < nv; ++v) {
    if (!next(words))
      fail(path, "OFF file ends after " + std::to_string(v) + " of its " + std::to_string(nv) + " vertices");
    numbers(0);
    if (words.size() < 3) fail(path, "line " + std::to_string(n) + ": a vertex needs three coordinates");
  }
  for (std::uintmax_t f = 0; f < nf; ++f) {
    if (!next(words))
      fail(path, "OFF file ends after " + std::to_string(f) + " of its " + std::to_string(nf) + " faces");
    numbers(0);
    double k;
    parse_number(words[0], k);
    if (!(k >= 3) || k != std::floor(k) || k + 1 > double(words.size()))
      fail(path, "line " + std::to_string(n) + ": a face is 'n i1 … in' with n ≥ 3 indices on its line");
    for (size_t i = 1; i <= size_t(k); ++i) {
      double index;
      parse_number(words[i], index);
      if (!(index >= 0) || index != std::floor(index) || index >= double(nv))
        fail(path, "line " + std::to_string(n) + ": vertex index " + words[i] + " is not one of the " +
                       std::to_string(nv) + " vertices");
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
    std::vector<PlyElement> elements;
    if (check_ply_header(path, in, header_lines, elements))
      check_ply_ascii_body(path, in, header_lines + 1, elements);
    return;  // a binary body is not text
  }
  if (ext == ".off" || (first.find("OFF") != std::string::npos && first.find("OFF") <= 3)) {
    check_off(path, in,
              first);  // "OFF", "COFF", "NOFF", "STOFF", "4OFF", "OFF BINARY", counts maybe after it
    return;
  }
  in.seekg(0);
  check_numbers(path, in, 1, ext == ".obj");
}

}  // namespace vg
