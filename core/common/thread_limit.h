#pragma once
// The --threads cap, one way for every command and the driver.
#include <memory>

#include <tbb/global_control.h>

namespace unscatter {

/// Caps TBB at `threads` workers for as long as the result lives; null (no cap) for 0 or less.
inline std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               size_t(threads));
}

}  // namespace unscatter
