#pragma once
// Writing CSV fields that may hold commas or quotes (RFC 4180: quoted, inner quotes doubled).
#include <string>

namespace vg {

inline std::string csv_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace vg
