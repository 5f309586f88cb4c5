#pragma once
// Long parallel loops that report progress and can be cancelled (the Interrupter protocol): the
// work runs on TBB in waves, and between waves the calling thread, the only one that talks to
// the interrupter, reports the percentage done and asks whether to stop.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>

#include "core/common/error.h"
#include "core/common/interrupter.h"

namespace unscatter {

/// Calls work(i) for every i in [0, count), `wave` items at a time in parallel (one item per
/// task: items should be coarse). After each wave reports 100 * done / count to `interrupter`
/// and throws CancelledError(cancelled) when it asks to stop; the caller owns start() and end().
/// With `arena`, the waves run inside it (a thread limit), else in the current arena. Which
/// thread runs an item is the scheduler's choice, so work(i) must not depend on it.
template <class Work>
void parallel_for_in_waves(std::uint64_t count, std::uint64_t wave, Interrupter& interrupter,
                           const std::string& cancelled, Work&& work,
                           tbb::task_arena* arena = nullptr) {
  wave = std::max<std::uint64_t>(wave, 1);
  for (std::uint64_t first = 0; first < count; first += wave) {
    const std::uint64_t last = std::min(count, first + wave);
    auto run_wave = [&] {
      tbb::parallel_for(
          tbb::blocked_range<std::uint64_t>(first, last, 1),
          [&](const tbb::blocked_range<std::uint64_t>& range) {
            for (std::uint64_t item = range.begin(); item != range.end(); ++item) work(item);
          },
          tbb::simple_partitioner());
    };
    if (arena)
      arena->execute(run_wave);
    else
      run_wave();
    if (interrupter.wasInterrupted(int(100 * last / count))) throw CancelledError(cancelled);
  }
}

/// One stage of work(i) for i in [0, count) on `threads` threads (0: the current arena's),
/// between interrupter.start(stage) and end() (end() also when cancelled), in waves of four
/// items per thread (at least 8); the wave size only affects scheduling.
template <class Work>
void parallel_stage_in_waves(std::uint64_t count, int threads, Interrupter& interrupter,
                             const char* stage, const std::string& cancelled, Work&& work) {
  std::optional<tbb::task_arena> arena;
  if (threads > 0) arena.emplace(threads);
  const int concurrency = arena ? threads : tbb::this_task_arena::max_concurrency();
  interrupter.start(stage);
  try {
    parallel_for_in_waves(count, std::uint64_t(std::max(8, 4 * concurrency)), interrupter,
                          cancelled, work, arena ? &*arena : nullptr);
  } catch (const CancelledError&) {
    interrupter.end();
    throw;
  }
  interrupter.end();
}

}  // namespace unscatter
