// ModuleTiming (backends/estimator.hpp): count, total, longest and the median of the calls.
#include <algorithm>
#include <cmath>

#include "backends/estimator.hpp"

namespace fieldslam::backends {

namespace {
constexpr double kHistogramFirstMs = 1e-4;  // bin 0 holds every call up to 0.1 us
constexpr double kHistogramRatio = 1.02;
constexpr std::size_t kHistogramBins = 1400;  // up to 1e-4 * 1.02^1400 ms = 11 days
}  // namespace

void ModuleTiming::Add(double ms) {
  count += 1;
  total_ms += ms;
  max_ms = std::max(max_ms, ms);
  if (histogram.empty()) histogram.assign(kHistogramBins, 0);
  const double bin = ms > kHistogramFirstMs
                         ? std::floor(std::log(ms / kHistogramFirstMs) / std::log(kHistogramRatio))
                         : 0.0;
  histogram[static_cast<std::size_t>(
      std::clamp(bin, 0.0, static_cast<double>(kHistogramBins - 1)))] += 1;
}

double ModuleTiming::MedianMs() const {
  std::size_t total = 0;
  for (std::uint32_t n : histogram) total += n;
  if (total == 0) return 0.0;
  std::size_t seen = 0;
  for (std::size_t i = 0; i < histogram.size(); ++i) {
    seen += histogram[i];
    if (2 * seen >= total)
      return std::min(max_ms,
                      kHistogramFirstMs * std::pow(kHistogramRatio, static_cast<double>(i) + 0.5));
  }
  return max_ms;
}

}  // namespace fieldslam::backends
