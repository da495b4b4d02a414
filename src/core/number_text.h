#pragma once
// Numbers in messages and generated docs: integers as integers (1048576, not 1.04858e+06), others as the
// shortest %g.
#include <cmath>
#include <sstream>
#include <string>

namespace vg {

inline std::string number_text(double x) {
  std::ostringstream s;
  if (x == std::floor(x) && std::abs(x) < 1e15)
    s << (long long)x;
  else
    s << x;
  return s.str();
}

}  // namespace vg
