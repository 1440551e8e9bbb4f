#pragma once

/// \file
/// Wall-clock durations for statistics and reports.

#include <chrono>

namespace mrtmp {

/// Seconds of the steady clock since `t0`.
inline double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace mrtmp
