#pragma once
// FNV-1a, 64 bit: stable across runs and machines, for cache keys (the scene's content hash, the fd
// reference cache).
#include <cstdint>
#include <string>

namespace vg {

inline uint64_t fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  return h;
}

}  // namespace vg
