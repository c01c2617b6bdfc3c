// ModuleTiming: the timing.json figures of a module (count, total, max and the median from its
// logarithmic histogram).
#include <gtest/gtest.h>

#include <random>

#include "backends/estimator.hpp"

namespace fieldslam::backends {
namespace {

TEST(ModuleTiming, MedianWithinOnePercentOfTheSamples) {
  std::mt19937 rng(3);
  std::lognormal_distribution<double> ms(std::log(12.0), 0.8);
  ModuleTiming t;
  std::vector<double> samples;
  for (int i = 0; i < 5001; ++i) {
    samples.push_back(ms(rng));
    t.Add(samples.back());
  }
  std::nth_element(samples.begin(), samples.begin() + 2500, samples.end());
  EXPECT_EQ(t.count, 5001u);
  EXPECT_NEAR(t.MedianMs(), samples[2500], 0.01 * samples[2500]);
}

TEST(ModuleTiming, EmptyTinyAndHugeCalls) {
  ModuleTiming t;
  EXPECT_EQ(t.MedianMs(), 0.0);
  t.Add(0.0);  // below the first bin
  EXPECT_GE(t.MedianMs(), 0.0);
  EXPECT_LE(t.MedianMs(), t.max_ms);
  ModuleTiming huge;
  huge.Add(1e12);  // beyond the last bin: clamped, reported as the longest call at most
  EXPECT_GT(huge.MedianMs(), 0.0);
  EXPECT_LE(huge.MedianMs(), huge.max_ms);
  EXPECT_DOUBLE_EQ(huge.max_ms, 1e12);
}

}  // namespace
}  // namespace fieldslam::backends
