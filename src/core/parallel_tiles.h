#pragma once
// The tile loop: an image is cut into square tiles rendered in parallel with TBB. Each pixel is computed
// by exactly one task and sums its samples in a fixed order, so results do not depend on the thread count.
#include <functional>
#include <string>

namespace vg {

struct TileOptions {
  int threads = 0;        ///< 0: all cores
  bool progress = false;  ///< a progress line on stderr
  std::string label;      ///< what the progress line says is being rendered
  int tile_size = 16;
};

/// Calls pixel_fn(x, y) for every pixel of a width×height image.
void for_each_pixel_parallel(int width, int height, const TileOptions& options,
                             const std::function<void(int x, int y)>& pixel_fn);

/// Peak resident set size of this process, in MiB.
double peak_rss_mb();

}  // namespace vg
