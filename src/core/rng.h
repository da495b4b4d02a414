#pragma once
// Counter-based random numbers: every number is a pure function of (seed, pixel, sample, stream, dimension),
// so images are bitwise identical for any thread count and fd uses the same numbers at θ₀ ± h.
#include <cstdint>

namespace vg {

/// splitmix64 finaliser: a bijective 64-bit mixer with good avalanche.
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

/// Uniform double in [0, 1) as a pure function of (seed, index, dimension): procedural content (tree shapes,
/// displacement) that must not depend on generation order, thread count or the standard library.
inline double hash_uniform(uint64_t seed, uint64_t index, uint32_t dim) {
  return (mix64(mix64(mix64(seed ^ 0x2545f4914f6cdd1dULL) ^ index) ^ (dim + 0x9e3779b97f4a7c15ULL)) >> 11) *
         0x1.0p-53;
}

/// Random streams: the path tracer draws everything from kPathStream. Later estimators draw the numbers that
/// path pairs must not share (paper §5.3) from their own streams.
enum class Stream : uint32_t { kPath = 0, kPair = 1, kEdge = 2, kSecondaryEdge = 3 };

/// The random numbers of one sample of one pixel. Dimensions are addressed explicitly so that a given
/// decision (e.g. "BSDF direction at bounce 2") always reads the same numbers, whatever happened before.
class SampleRng {
 public:
  SampleRng(uint64_t seed, uint64_t pixel, uint64_t sample, Stream stream = Stream::kPath)
      : key_(mix64(mix64(mix64(seed ^ 0x9e3779b97f4a7c15ULL) ^ pixel) ^ sample) ^
             (static_cast<uint64_t>(stream) << 56)) {}

  /// Uniform double in [0, 1) for dimension d (53 random bits).
  double get(uint32_t d) const { return (mix64(key_ ^ mix64(d + 0x632be59bd9b4e019ULL)) >> 11) * 0x1.0p-53; }

 private:
  uint64_t key_;
};

/// Fixed dimension layout of one path: the camera uses the first dimensions, then every bounce owns a block
/// of kDimsPerBounce. Unused dimensions are simply skipped.
namespace dims {
constexpr uint32_t kFilterX = 0, kFilterY = 1;
constexpr uint32_t kFirstBounce = 8;
constexpr uint32_t kDimsPerBounce = 16;
// Offsets inside a bounce block.
constexpr uint32_t kEmitterChoice = 0, kEmitterPoint = 1 /* and 2 */, kEmitterTriangle = 3;
constexpr uint32_t kBsdfLobe = 4, kBsdfDirection = 5 /* and 6 */;
inline uint32_t bounce(int depth, uint32_t offset) { return kFirstBounce + depth * kDimsPerBounce + offset; }
}  // namespace dims

}  // namespace vg
