#pragma once
// Numbers in and out of text: a whole token read as a number, and numbers for messages and generated docs
// (integers as integers: 1048576, not 1.04858e+06; others as the shortest %g).
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

namespace vg {

/// The whole token as a number (strtod's syntax, nothing left over), or false.
inline bool parse_number(const std::string& token, double& x) {
  char* end = nullptr;
  x = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0';
}

inline std::string number_text(double x) {
  std::ostringstream s;
  if (x == std::floor(x) && std::abs(x) < 1e15)
    s << (long long)x;
  else
    s << x;
  return s.str();
}

}  // namespace vg
