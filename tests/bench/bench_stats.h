#pragma once

// Order statistics for the bench tables: quote medians and percentiles measured in one
// run, never means alone (the machines are shared and noisy).

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace mrtmp::bench {

struct Stats {
  double min = 0, p25 = 0, median = 0, p75 = 0, p95 = 0, max = 0;
  std::size_t n = 0;
};

inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

inline Stats Summarise(const std::vector<double>& v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  s.min = Quantile(v, 0);
  s.p25 = Quantile(v, 0.25);
  s.median = Quantile(v, 0.5);
  s.p75 = Quantile(v, 0.75);
  s.p95 = Quantile(v, 0.95);
  s.max = Quantile(v, 1);
  return s;
}

inline nlohmann::json ToJson(const Stats& s) {
  return {{"n", s.n}, {"min", s.min}, {"p25", s.p25}, {"median", s.median},
          {"p75", s.p75}, {"p95", s.p95}, {"max", s.max}};
}

/// "  12.3  45.6 ..." in microseconds.
inline std::string Row(const Stats& s) {
  return fmt::format("{:>9.0f} {:>9.0f} {:>9.0f} {:>9.0f} {:>9.0f} {:>10.0f}", s.min, s.p25, s.median, s.p75, s.p95,
                     s.max);
}

}  // namespace mrtmp::bench
