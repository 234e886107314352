#pragma once

// Order statistics of a sample, one rule for the whole tree: the q-quantile
// is the element of rank floor(q (n - 1) + 0.5) after sorting (the nearest
// rank; the median of an even count is the upper of the two middle values).
// 0 for an empty sample. Reorders the values it is given (nth_element), so
// the caller's buffer keeps its capacity.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace amc {

inline double quantile_in_place(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const auto rank = static_cast<std::ptrdiff_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5));
  const auto it = v.begin() + rank;
  std::nth_element(v.begin(), it, v.end());
  return *it;
}

inline double median_in_place(std::vector<double>& v) { return quantile_in_place(v, 0.5); }

// The same on a copy.
inline double quantile(std::vector<double> v, double q) { return quantile_in_place(v, q); }
inline double median(std::vector<double> v) { return quantile_in_place(v, 0.5); }

}  // namespace amc
