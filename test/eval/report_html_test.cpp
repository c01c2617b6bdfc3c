// The HTML page as a browser sees it: nothing fetched from anywhere, the top view in the plane
// the trajectory moves in (x-z for KITTI's camera frame), gridded axes with tick labels.
#include <gtest/gtest.h>

#include <cmath>

#include "eval/report.hpp"

namespace fieldslam::eval {
namespace {

/// A loop of `n` poses in the x-z plane (y constant), 1 s apart, as KITTI camera poses move.
io::TrajectoryTable LoopXz(std::size_t n, double wobble) {
  io::TrajectoryTable t;
  t.source = "loop";
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n);
    Pose34 p = Pose34::Identity();
    p(0, 3) = 100.0 * std::cos(a) + wobble * std::sin(7 * a);
    p(1, 3) = 1.5 + 0.01 * std::sin(3 * a) + wobble * std::cos(5 * a);
    p(2, 3) = 60.0 * std::sin(a);
    t.poses.push_back(p);
    t.stamps_s.push_back(static_cast<double>(i));
  }
  return t;
}

TEST(ReportHtml, OfflineTopPlaneAndTicks) {
  const io::TrajectoryTable ref = LoopXz(400, 0.0);
  const io::TrajectoryTable est = LoopXz(400, 0.5);
  ReportOptions o;
  o.ape.alignment.mode = AlignmentMode::kSE3;
  EvalOptions rpe;
  rpe.metric = Metric::kRpe;
  rpe.rpe.delta = 10;
  rpe.rpe.unit = DeltaUnit::kMeters;
  o.rpe = rpe;
  Report report;
  report.reference = "loop";
  report.estimates.push_back(BuildEstimateReport(ref, est, "est", o));
  const std::string html = ReportToHtml(report);
  for (const char* banned : {"http", "src=", "href=", "url(", "@import", "<link", "<script"}) {
    EXPECT_EQ(html.find(banned), std::string::npos) << banned;
  }
  EXPECT_NE(html.find("Top view (x-z)"), std::string::npos);
  EXPECT_NE(html.find(">z (m)</text>"), std::string::npos);
  // Tick labels of the x axis of the top view (data from -100 to 100 m).
  EXPECT_NE(html.find(">-100</text>"), std::string::npos);
  EXPECT_NE(html.find(">50</text>"), std::string::npos);
  EXPECT_NE(html.find("time from start (s)"), std::string::npos);
  for (const char* bad : {"nan", ">inf", "-inf", "\"inf"}) {
    EXPECT_EQ(html.find(bad), std::string::npos) << bad;
  }
}

}  // namespace
}  // namespace fieldslam::eval
