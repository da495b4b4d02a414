#pragma once
// The tile loop: an image is cut into square tiles rendered in parallel with TBB. Each pixel is computed
// by exactly one task and sums its samples in a fixed order, so results do not depend on the thread count.
#include <functional>
#include <stdexcept>
#include <string>

namespace vg {

struct TileOptions {
  int threads = 0;        ///< 0: all cores
  bool progress = false;  ///< a progress line on stderr
  std::string label;      ///< what the progress line says is being rendered
  int tile_size = 8;
};

/// One tile: pixels x0 ≤ x < x1, y0 ≤ y < y1.
struct Tile {
  int x0, y0, x1, y1;
};

/// Thrown by the tile loop, instead of rendering further tiles, once request_cancel() was called (the Python
/// module's Ctrl-C). Tiles already running finish; whatever the render would have produced is dropped.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};
/// Asks every tile loop, in any thread, to stop (true) or lets them run again (false).
void request_cancel(bool cancel);
bool cancel_requested();

/// Calls tile_fn once for every tile of a width×height image. Work that every pixel would otherwise share
/// (counters) belongs here: per-pixel atomics on one cache line cost about 15 % of a short two-thread render.
void for_each_tile_parallel(int width, int height, const TileOptions& options,
                            const std::function<void(const Tile&)>& tile_fn);

/// Calls pixel_fn(x, y) for every pixel of a width×height image.
void for_each_pixel_parallel(int width, int height, const TileOptions& options,
                             const std::function<void(int x, int y)>& pixel_fn);

/// Runs fn with at most `threads` threads (0: all cores) for everything TBB runs inside it, Embree's BVH
/// builds included: `--threads 1` then means one thread for the whole render, not only for its tiles.
void with_thread_limit(int threads, const std::function<void()>& fn);

/// Peak resident set size of this process, in MiB.
double peak_rss_mb();

}  // namespace vg
