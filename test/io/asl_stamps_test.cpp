// The IMU reader's clock-fault policy (io/asl_stamps.hpp) and the stamp statistics of
// `fieldslam dataset info`: a clock that jumps back and runs on is re-based with one warning
// naming file:line and the stamp; one bad row is skipped; a long run of backward rows warns a
// bounded number of times; gaps, backward steps and rate changes are counted with the largest.
#include "io/asl_stamps.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "io/euroc_source.hpp"
#include "test/support/data.hpp"

namespace fieldslam::io {
namespace {

constexpr core::Timestamp kT0 = 1'700'000'000'000'000'000;
constexpr core::Timestamp kPeriod = 5'000'000;  // 200 Hz

/// 200 Hz stamps from kT0; from row `jump_at` on they are `jump_ns` earlier.
std::vector<core::Timestamp> Stamps(std::size_t n, std::size_t jump_at = 0,
                                    core::Timestamp jump_ns = 0) {
  std::vector<core::Timestamp> out;
  for (std::size_t k = 0; k < n; ++k)
    out.push_back(kT0 + static_cast<core::Timestamp>(k) * kPeriod -
                  (jump_at > 0 && k >= jump_at ? jump_ns : 0));
  return out;
}

/// Feeds `raw` through a guard as the IMU reader does (the next row when asked for).
std::vector<core::Timestamp> Guarded(const std::vector<core::Timestamp>& raw, StampGuard& guard) {
  std::vector<core::Timestamp> out;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    std::optional<core::Timestamp> next;
    if (guard.NeedsNext(raw[k]) && k + 1 < raw.size()) next = raw[k + 1];
    if (const auto s = guard.Check(raw[k], static_cast<std::int64_t>(k + 2), next))
      out.push_back(*s);
  }
  return out;
}

int Warnings(const core::MemoryLogger& log) {
  int n = 0;
  for (const auto& r : log.records()) n += r.level >= core::LogLevel::kWarning ? 1 : 0;
  return n;
}

TEST(StampGuard, AClockJumpingBackAndRunningOnIsRebasedWithOneWarning) {
  auto log = std::make_shared<core::MemoryLogger>();
  StampGuard guard("imu0/data.csv", log);
  const auto raw = Stamps(1000, 400, core::FromSeconds(2.0));
  const auto out = Guarded(raw, guard);
  ASSERT_EQ(out.size(), raw.size());  // nothing lost
  for (std::size_t k = 1; k < out.size(); ++k) ASSERT_EQ(out[k] - out[k - 1], kPeriod) << k;
  EXPECT_EQ(guard.jumps(), 1);
  EXPECT_EQ(guard.skipped(), 0u);
  EXPECT_EQ(Warnings(*log), 1);
  // file:line (data row 401 is line 402) and the raw stamp of the row where the clock jumped.
  EXPECT_TRUE(log->Contains("imu0/data.csv:402: the clock jumps back", core::LogLevel::kWarning));
  EXPECT_TRUE(log->Contains(std::to_string(raw[400]) + " ns", core::LogLevel::kWarning));
}

TEST(StampGuard, OneBadRowIsSkippedAndLongBackwardRunsWarnABoundedNumberOfTimes) {
  auto log = std::make_shared<core::MemoryLogger>();
  StampGuard guard("imu0/data.csv", log);
  auto raw = Stamps(100);
  raw[50] = kT0;  // one row with a stamp far back, the next ones on the old clock
  EXPECT_EQ(Guarded(raw, guard).size(), 99u);
  EXPECT_EQ(guard.jumps(), 0);
  EXPECT_EQ(Warnings(*log), 1);

  // Rows that go back and do not run on (all at one stamp): skipped until the stamps pass.
  auto log2 = std::make_shared<core::MemoryLogger>();
  StampGuard guard2("imu0/data.csv", log2);
  auto raw2 = Stamps(300);
  for (std::size_t k = 100; k < 200; ++k) raw2[k] = kT0;
  EXPECT_EQ(Guarded(raw2, guard2).size(), 200u);
  EXPECT_EQ(guard2.skipped(), 100u);
  EXPECT_EQ(Warnings(*log2), 4);  // three rows, then one line for the run of 100
  EXPECT_TRUE(log2->Contains("100 rows from line 102 skipped", core::LogLevel::kWarning));
}

// Stamps anywhere in int64 (a fuzzer's 5.9e18 ns after ordinary ones): no overflow in the
// period, the jump test or the re-basing; the far stamps are kept or skipped, never wrapped.
TEST(StampGuard, StampsAtTheEndsOfInt64AreHandledWithoutOverflow) {
  auto log = std::make_shared<core::MemoryLogger>();
  StampGuard guard("imu0/data.csv", log);
  const core::Timestamp max = std::numeric_limits<core::Timestamp>::max();
  const std::vector<core::Timestamp> raw = {
      std::numeric_limits<core::Timestamp>::min(), kT0, max - 10, kT0 + 10, kT0 + 20, max};
  const auto out = Guarded(raw, guard);
  for (std::size_t k = 1; k < out.size(); ++k) EXPECT_GT(out[k], out[k - 1]) << k;
  EXPECT_EQ(out.back(), max);
  const StampStats stats = AnalyzeStamps(raw);
  EXPECT_EQ(stats.count, raw.size());
  EXPECT_GE(stats.backward.count, 1u);
}

TEST(StampStats, CountsGapsBackwardStepsAndRateChangesWithTheLargest) {
  std::vector<core::Timestamp> s = Stamps(2000);
  // A 1 s gap after row 300 and a 0.2 s one after row 900 (rows removed).
  s.erase(s.begin() + 301, s.begin() + 501);
  s.erase(s.begin() + 700, s.begin() + 740);
  // The rate halves (100 Hz) for the last 400 rows.
  for (std::size_t k = s.size() - 400; k < s.size(); ++k)
    s[k] = s[s.size() - 401] + static_cast<core::Timestamp>(k - (s.size() - 401)) * 2 * kPeriod;
  const StampStats st = AnalyzeStamps(s);
  EXPECT_NEAR(st.period_s, 0.005, 1e-12);
  EXPECT_EQ(st.gaps.count, 2u);
  EXPECT_NEAR(st.gaps.largest_s, 1.005, 1e-9);
  EXPECT_EQ(st.gaps.at_ns, kT0 + 300 * kPeriod);
  EXPECT_EQ(st.backward.count, 0u);
  EXPECT_EQ(st.rate_changes.count, 1u);
  EXPECT_NEAR(st.first_rate_hz, 200.0, 1e-6);
  EXPECT_NEAR(1.0 / st.rate_changes.largest_s, 100.0, 1e-6);

  const StampStats jumped = AnalyzeStamps(Stamps(1000, 400, core::FromSeconds(2.0)));
  EXPECT_EQ(jumped.backward.count, 1u);
  EXPECT_NEAR(jumped.backward.largest_s, 1.995, 1e-9);
  EXPECT_EQ(jumped.backward.index, 400u);
  EXPECT_EQ(jumped.gaps.count, 0u);
}

TEST(EurocImuStream, ReadsAJumpedClockAsOneContinuousStream) {
  const std::string dir = test::MakeTempDir("asl_stamps_jump");
  const std::string csv = dir + "/data.csv";
  {
    std::ofstream out(csv);
    out << "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n";
    for (core::Timestamp t : Stamps(600, 300, core::FromSeconds(2.0)))
      out << t << ",0,0,0,0,0,9.81\n";
  }
  auto log = std::make_shared<core::MemoryLogger>();
  auto stream = OpenEurocImuStream(csv, log);
  std::vector<core::Timestamp> got;
  while (stream->PeekStamp()) got.push_back(core::StampOf(*stream->Take()));
  ASSERT_EQ(got.size(), 600u);
  EXPECT_EQ(got.back(), kT0 + 599 * kPeriod);
  EXPECT_EQ(Warnings(*log), 1);
  EXPECT_TRUE(log->Contains(csv + ":302: the clock jumps back", core::LogLevel::kWarning));
  EXPECT_EQ(ReadCsvStamps(csv).size(), 600u);
}

}  // namespace
}  // namespace fieldslam::io
