#include "core/parallel_tiles.h"

#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>

namespace vg {

namespace {
std::atomic<bool> g_cancel{false};
}  // namespace

void request_cancel(bool cancel) { g_cancel.store(cancel); }
bool cancel_requested() { return g_cancel.load(std::memory_order_relaxed); }

void for_each_tile_parallel(int width, int height, const TileOptions& options,
                            const std::function<void(const Tile&)>& tile_fn) {
  const int ts = options.tile_size;
  const int tiles_x = (width + ts - 1) / ts, tiles_y = (height + ts - 1) / ts;
  const int tile_count = tiles_x * tiles_y;
  std::atomic<int> done{0};
  std::mutex print_mutex;
  auto last_print = std::chrono::steady_clock::now();
  auto render_tile = [&](int tile) {
    if (cancel_requested()) throw Cancelled();  // TBB cancels the loop and rethrows it to the caller
    const int x0 = (tile % tiles_x) * ts, y0 = (tile / tiles_x) * ts;
    tile_fn(Tile{x0, y0, std::min(x0 + ts, width), std::min(y0 + ts, height)});
    int finished = ++done;
    if (options.progress) {
      std::lock_guard<std::mutex> lock(print_mutex);
      auto now = std::chrono::steady_clock::now();
      if (finished == tile_count || now - last_print > std::chrono::milliseconds(250)) {
        last_print = now;
        std::fprintf(stderr, "\r%s: %3d%% (%d/%d tiles)%s", options.label.c_str(),
                     100 * finished / tile_count, finished, tile_count, finished == tile_count ? "\n" : "");
        std::fflush(stderr);
      }
    }
  };
  with_thread_limit(options.threads, [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tile_count, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) render_tile(t);
    });
  });
}

void for_each_pixel_parallel(int width, int height, const TileOptions& options,
                             const std::function<void(int, int)>& pixel_fn) {
  for_each_tile_parallel(width, height, options, [&](const Tile& t) {
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) pixel_fn(x, y);
  });
}

void with_thread_limit(int threads, const std::function<void()>& fn) {
  // Already inside an arena of that size (the tile loop within an estimator's run): a nested arena would
  // only add its start-up and the hand-over of the work to its threads.
  const int wanted = threads > 0 ? threads : tbb::info::default_concurrency();
  if (tbb::this_task_arena::max_concurrency() == wanted) return fn();
  tbb::task_arena arena(threads > 0 ? threads : int(tbb::task_arena::automatic));
  arena.execute(fn);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace vg
