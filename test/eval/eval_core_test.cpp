// Association, alignment, metrics and the bad-input policy of eval/: every degenerate case is a
// clear error, never a crash or a NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "apps/eval_cli/evo_cli.hpp"
#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "eval/report.hpp"
#include "eval/seed_metrics.hpp"

namespace fieldslam::eval {
namespace {

io::TrajectoryTable Line(std::size_t n, double t0 = 0.0, double dt = 0.1, bool planar = false) {
  io::TrajectoryTable t;
  t.source = "line";
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    Pose34 p;
    p.leftCols<3>() = Eigen::AngleAxisd(0.01 * s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.col(3) << s, planar ? 0.0 : std::sin(s), 0.1 * s * s * (planar ? 0.0 : 1.0);
    t.poses.push_back(p);
    t.stamps_s.push_back(t0 + dt * s);
    t.stamps_ns.push_back(static_cast<std::int64_t>(std::llround((t0 + dt * s) * 1e9)));
  }
  return t;
}

core::ErrorKind KindOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const core::Error& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no core::Error";
  return core::ErrorKind::kIo;
}

TEST(Association, NearestWithinMaxDiffNotOneToOne) {
  // Reference at 0, 1, 2, 3; estimate at 0.004, 0.006, 2.02: 0.004 and 0.006 both take ref 0.
  const std::vector<double> ref = {0, 1, 2, 3};
  const std::vector<double> est = {0.004, 0.006, 2.02};
  const Association a = AssociateByTime(ref, est, {});
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.ref_ids, (std::vector<std::size_t>{0, 0}));
  EXPECT_EQ(a.est_ids, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(a.unique_ref, 1u);
  AssociationOptions wide;
  wide.max_diff_s = 0.05;
  EXPECT_EQ(AssociateByTime(ref, est, wide).size(), 3u);
  AssociationOptions shifted;  // offset added to the estimate: 2.02 - 0.02 = 2.0
  shifted.offset_s = -0.02;
  EXPECT_EQ(AssociateByTime(ref, est, shifted).est_ids.back(), 2u);
}

TEST(Association, UnsortedStampsGiveTheSameAnswerAsSorted) {
  const std::vector<double> ref = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  const std::vector<double> est = {0.301, 0.099, 0.5};
  std::vector<std::size_t> i1, i2;
  MatchingTimeIndices(est, ref, 0.01, 0.0, i1, i2);
  EXPECT_EQ(i2, (std::vector<std::size_t>{3, 1, 5}));
  std::vector<double> shuffled = {0.5, 0.0, 0.3, 0.1, 0.4, 0.2};
  MatchingTimeIndices(est, shuffled, 0.01, 0.0, i1, i2);
  EXPECT_EQ(i2, (std::vector<std::size_t>{2, 3, 0}));
}

TEST(Association, NoOverlapAndLengthMismatchAreInputErrors) {
  EXPECT_EQ(KindOf([] { AssociateByTime({0, 1, 2}, {10, 11}, {}); }), core::ErrorKind::kInput);
  EXPECT_EQ(KindOf([] { AssociateByIndex(3, 4); }), core::ErrorKind::kInput);
  AssociationOptions bad;
  bad.max_diff_s = -1;
  EXPECT_EQ(KindOf([&] { AssociateByTime({0}, {0}, bad); }), core::ErrorKind::kInvalidArgument);
}

TEST(Alignment, RecoversAKnownSim3AndNeverMutatesInput) {
  const auto ref = Line(50);
  auto est = ref;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4, -5, 6);
  const double s = 0.5;
  for (auto& p : est.poses) {  // est = inverse similarity of ref
    p.col(3) = R.transpose() * (p.col(3) - t) / s;
    p.leftCols<3>() = R.transpose() * p.leftCols<3>();
  }
  const auto est_copy = est.poses;
  AlignmentOptions o;
  o.mode = AlignmentMode::kSim3;
  const Alignment a = EstimateAlignment(ref.poses, est.poses, o);
  EXPECT_NEAR(a.scale, s, 1e-12);
  EXPECT_TRUE(a.rotation.isApprox(R, 1e-12));
  EXPECT_TRUE(a.translation.isApprox(t, 1e-10));
  const auto aligned = ApplyAlignment(a, est.poses);
  EXPECT_TRUE(aligned[7].isApprox(ref.poses[7], 1e-10));
  EXPECT_EQ(est.poses, est_copy);
  EvalOptions eo;
  eo.alignment = o;
  const EvalResult r = Evaluate(ref, est, eo);
  EXPECT_LT(r.stats.max, 1e-9);
  EXPECT_EQ(r.alignment.mode, AlignmentMode::kSim3);
}

TEST(Alignment, DegenerateInputIsANumericalError) {
  AlignmentOptions o;
  o.mode = AlignmentMode::kSE3;
  const auto two = Line(2);
  EXPECT_EQ(KindOf([&] { EstimateAlignment(two.poses, two.poses, o); }),
            core::ErrorKind::kNumerical);
  o.mode = AlignmentMode::kSim3;
  auto same = Line(5);
  for (auto& p : same.poses) p.col(3).setConstant(1.0);
  EXPECT_EQ(KindOf([&] { EstimateAlignment(same.poses, same.poses, o); }),
            core::ErrorKind::kNumerical);
  o.n_to_align = 2;  // first-N with too few poses
  const auto ok = Line(20);
  EXPECT_EQ(KindOf([&] { EstimateAlignment(ok.poses, ok.poses, o); }), core::ErrorKind::kNumerical);
}

// A straight path (a canal, a row): the positions fix the line, the orientations the rotation
// about it. Umeyama and evo refuse it; the alignment recovers a known similarity and says how.
TEST(Alignment, AStraightPathTakesTheRotationAboutItFromTheOrientations) {
  const auto ref = Line(30, 0.0, 0.1, true);  // all on the x axis, heading turning slowly
  auto est = ref;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4, -5, 6);
  for (const double s : {1.0, 0.5}) {
    for (std::size_t i = 0; i < est.poses.size(); ++i) {
      est.poses[i].col(3) = R.transpose() * (ref.poses[i].col(3) - t) / s;
      est.poses[i].leftCols<3>() = R.transpose() * ref.poses[i].leftCols<3>();
    }
    AlignmentOptions o;
    o.mode = s == 1.0 ? AlignmentMode::kSE3 : AlignmentMode::kSim3;
    const Alignment a = EstimateAlignment(ref.poses, est.poses, o);
    EXPECT_FALSE(a.note.empty());
    EXPECT_NEAR(a.scale, s, 1e-9);
    EXPECT_TRUE(a.rotation.isApprox(R, 1e-9)) << a.rotation;
    EXPECT_TRUE(a.translation.isApprox(t, 1e-8)) << a.translation.transpose();
    EvalOptions eo;
    eo.alignment = o;
    const EvalResult r = Evaluate(ref, est, eo);
    EXPECT_LT(r.stats.max, 1e-8);
    ASSERT_FALSE(r.warnings.empty());
  }
  // A path that is not straight keeps Umeyama (and no note).
  const auto curved = Line(30);
  AlignmentOptions o;
  o.mode = AlignmentMode::kSE3;
  EXPECT_TRUE(EstimateAlignment(curved.poses, curved.poses, o).note.empty());
}

TEST(Alignment, OriginMapsFirstPoseOntoReference) {
  const auto ref = Line(10);
  auto est = Line(10);
  for (auto& p : est.poses) p.col(3) += Eigen::Vector3d(3, 2, 1);
  AlignmentOptions o;
  o.mode = AlignmentMode::kOrigin;
  const auto aligned = ApplyAlignment(EstimateAlignment(ref.poses, est.poses, o), est.poses);
  EXPECT_TRUE(aligned[0].isApprox(ref.poses[0], 1e-12));
  EXPECT_TRUE(aligned[9].isApprox(ref.poses[9], 1e-12));
}

TEST(Metrics, StatisticsAreEvoDefinitions) {
  const Statistics s = ComputeStatistics({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(ComputeStatistics({5, 1, 3}).median, 3.0);
  EXPECT_EQ(KindOf([] { ComputeStatistics({}); }), core::ErrorKind::kNumerical);
  EXPECT_EQ(KindOf([] { ComputeStatistics({1.0, NAN}); }), core::ErrorKind::kNumerical);
}

TEST(Metrics, RotationAngleIsAccurateForTinyAndLargeAngles) {
  for (double a : {1e-9, 1e-4, 0.5, 3.0, 3.14159}) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(a, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
    EXPECT_NEAR(RotationAngle(R), a, 1e-12 + 1e-9 * a) << a;
  }
}

TEST(Metrics, RpePairsFollowEvo) {
  const auto t = Line(25);
  RpeOptions o;
  o.delta = 10;
  EXPECT_EQ(RpePairs(t.poses, o).size(), 2u);  // (0,10), (10,20)
  o.all_pairs = true;
  EXPECT_EQ(RpePairs(t.poses, o).size(), 15u);
  o.delta = 1.5;
  EXPECT_EQ(KindOf([&] { RpePairs(t.poses, o); }), core::ErrorKind::kInvalidArgument);
  o.delta = 100;
  o.all_pairs = false;
  EXPECT_EQ(KindOf([&] { RpePairs(t.poses, o); }), core::ErrorKind::kInput);
  o.unit = DeltaUnit::kDegrees;
  o.delta = 200;
  EXPECT_EQ(KindOf([&] { RpePairs(t.poses, o); }), core::ErrorKind::kInvalidArgument);
}

TEST(EvoCli, ConflictingOptionsAreRejected) {
  auto parse = [](std::vector<std::string> args, Metric m) {
    EvoCliOptions o;
    CLI::App app("t");
    AddEvoOptions(app, o, m);
    std::reverse(args.begin(), args.end());
    app.parse(args);
    return ToEvalOptions(o, m);
  };
  EXPECT_EQ(parse({"tum", "a", "b", "-a", "-s"}, Metric::kApe).alignment.mode,
            AlignmentMode::kSim3);
  EXPECT_EQ(parse({"tum", "a", "b", "-s"}, Metric::kApe).alignment.mode, AlignmentMode::kScaleOnly);
  EXPECT_TRUE(parse({"kitti", "a", "b"}, Metric::kRpe).association.by_index);
  EXPECT_EQ(KindOf([&] {
              parse({"tum", "a", "b", "-a", "--align_origin"}, Metric::kApe);
            }),
            core::ErrorKind::kInvalidArgument);
  EXPECT_EQ(KindOf([&] {
              parse({"tum", "a", "b", "--n_to_align", "5"}, Metric::kApe);
            }),
            core::ErrorKind::kInvalidArgument);
  EXPECT_EQ(KindOf([&] {
              parse({"kitti", "a", "b", "--t_offset", "1"}, Metric::kApe);
            }),
            core::ErrorKind::kInvalidArgument);
  EXPECT_EQ(KindOf([&] {
              parse({"tum", "a", "b", "-d", "0.5"}, Metric::kRpe);
            }),
            core::ErrorKind::kInvalidArgument);
  EXPECT_THROW(parse({"tum", "a", "b", "-r", "bogus"}, Metric::kApe), CLI::ParseError);
  EXPECT_THROW(parse({"tum", "a", "b", "--all_pairs"}, Metric::kApe), CLI::ParseError);
}

TEST(SeedMetrics, AxisRmseStrataScoreAndProfiles) {
  const AxisRmse r = ComputeAxisRmse({{0, 0, 0}, {0, 0, 0}}, {{3, 0, 1}, {-3, 0, 1}});
  EXPECT_DOUBLE_EQ(r.x, 3.0);
  EXPECT_DOUBLE_EQ(r.z, 1.0);
  EXPECT_DOUBLE_EQ(r.mean, 4.0 / 3.0);
  const auto strata = StratifyByAccuracy({1, 2, 3, 4}, {0.5, 5, 20, 0.1});
  ASSERT_EQ(strata.size(), 3u);
  EXPECT_EQ(strata[0].count, 3u);  // < 10 m
  EXPECT_EQ(strata[1].count, 2u);  // < 1 m
  EXPECT_DOUBLE_EQ(strata[1].stats->mean, 2.5);
  EXPECT_EQ(strata[2].count, 4u);  // all
  EXPECT_FALSE(StratifyByAccuracy({1}, {50}, {1.0})[0].stats.has_value());
  // Irrigation score: 1/N sum(100 - |GT - RT| / GT * 100).
  EXPECT_DOUBLE_EQ(SegmentationAccuracyScore({2.0, 4.0}, {1.8, 4.4}), 90.0);
  EXPECT_EQ(KindOf([] { SegmentationAccuracyScore({0.0}, {1.0}); }), core::ErrorKind::kInput);
  // DSM vs DSM: b = a + 0.1 on a tilted plane: RMSE 0.1, Pearson 1.
  ElevationRaster a;
  a.rows = a.cols = 20;
  a.x0 = 0;
  a.y0 = 20;
  a.z.resize(400);
  for (std::size_t i = 0; i < 400; ++i)
    a.z[i] =
        static_cast<float>(0.5 * static_cast<double>(i % 20) + 0.1 * static_cast<double>(i / 20));
  ElevationRaster b = a;
  for (auto& v : b.z) v += 0.1f;
  Profile p{"diag", {{1, 1}, {18, 18}}, 0.5};
  const auto c = CompareRastersAlongProfiles(a, b, {p});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].rmse_m, 0.1, 1e-5);
  EXPECT_NEAR(*c[0].pearson, 1.0, 1e-9);
  ElevationRaster flat = a;
  for (auto& v : flat.z) v = 1.0f;
  EXPECT_FALSE(CompareRastersAlongProfiles(flat, flat, {p})[0].pearson.has_value());
  Profile outside{"out", {{100, 100}, {200, 200}}, 1.0};
  EXPECT_EQ(KindOf([&] { CompareRastersAlongProfiles(a, b, {outside}); }), core::ErrorKind::kInput);
}

TEST(Reports, SelfContainedAndComplete) {
  const auto ref = Line(300, 0.0, 0.1);
  auto est = ref;
  for (std::size_t i = 0; i < est.size(); ++i)
    est.poses[i](1, 3) += 0.01 * std::sin(0.1 * static_cast<double>(i));
  ReportOptions o;
  o.ape.alignment.mode = AlignmentMode::kSE3;
  EvalOptions rpe;
  rpe.metric = Metric::kRpe;
  o.rpe = rpe;
  Report report;
  report.reference = "ref";
  report.estimates.push_back(BuildEstimateReport(ref, est, "a", o));
  report.estimates.push_back(BuildEstimateReport(ref, ref, "b", o));
  const std::string html = ReportToHtml(report);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("nan"), std::string::npos);
  const std::string md = ReportToMarkdown(report);
  EXPECT_NE(md.find("## Comparison"), std::string::npos);
  const std::string json = ReportToJson(report);
  EXPECT_NE(json.find("\"rmse\""), std::string::npos);
  EXPECT_NE(json.find("\"alignment\""), std::string::npos);
  // nlohmann writes NaN as null: the only nulls allowed are the documented "absent" ones.
  const std::regex null_value("\"(\\w+)\": null");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), null_value);
       it != std::sregex_iterator(); ++it) {
    const std::string key = (*it)[1];
    EXPECT_TRUE(key == "alignment_transformation_sim3" || key == "kitti_drift" ||
                key == "threshold_m" || key == "stats")
        << key;
  }
  EXPECT_EQ(json.find("[\n          null"), std::string::npos);
  const std::string one = ResultToJson(report.estimates[0].ape);
  for (const char* key : {"\"mean\"", "\"median\"", "\"std\"", "\"min\"", "\"max\"", "\"sse\""}) {
    EXPECT_NE(one.find(key), std::string::npos) << key;
  }
}

}  // namespace
}  // namespace fieldslam::eval
