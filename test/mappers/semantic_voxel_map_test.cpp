// mappers/semantic: the semantic voxel map's fusion (semantic_voxel_map.hpp). Bayesian with
// label_accuracy 0.8: a voxel seen 4x as fuel and 1x as ground ends fuel with probability above
// 0.9, in either order; max_confidence keeps the most confident observation; the class
// probabilities stay within [floor, 1 - floor], so a voxel seen many times as one class still
// turns with a few observations of another; a confusion matrix of the wrong size is kConfig.
#include "mappers/semantic/semantic_voxel_map.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "test/support/files.hpp"

namespace fieldslam::mappers::semantic {
namespace {

constexpr int kClasses = 12;  // the simulator's table
constexpr int kNone = 0;
constexpr int kGround = 1;
constexpr int kFuel = 8;

SemanticVoxelMap Bayesian(double floor) {
  return SemanticVoxelMap(0.1, Fusion::kBayesian, ConfusionModel::Uniform(kClasses, 0.8, kNone),
                          floor, kNone);
}

SemanticVoxel At(const SemanticVoxelMap& map, const Eigen::Vector3f& p) {
  SemanticVoxel v;
  EXPECT_TRUE(map.Query(p, &v)) << p.transpose();
  return v;
}

TEST(SemanticVoxelMap, BayesianFourFuelOneGroundEndsFuelAbove90Percent) {
  const Eigen::Vector3f p(1.23f, -4.56f, 0.78f);
  for (const bool ground_first : {false, true}) {
    SemanticVoxelMap map = Bayesian(1e-3);
    if (ground_first) map.Insert(p, kGround, 0.8f);
    for (int k = 0; k < 4; ++k) map.Insert(p, kFuel, 0.8f);
    if (!ground_first) map.Insert(p, kGround, 0.8f);
    ASSERT_EQ(map.size(), 1u);
    const SemanticVoxel v = At(map, p);
    EXPECT_EQ(v.label, kFuel) << "ground first " << ground_first;
    EXPECT_GT(v.probability, 0.9f);
    EXPECT_LE(v.probability, 1.0f - 1e-3f + 1e-6f);
    EXPECT_EQ(v.observations, 5u);
  }
}

TEST(SemanticVoxelMap, BayesianOneObservationEachIsTheCommonClassNeverNone) {
  SemanticVoxelMap map = Bayesian(1e-3);
  const Eigen::Vector3f p(0.05f, 0.05f, 0.05f);
  map.Insert(p, kGround, 0.8f);
  SemanticVoxel v = At(map, p);
  EXPECT_EQ(v.label, kGround);
  // One observation from the uniform prior: 0.8 / (0.8 + 10 * 0.02 + 1 / 11) = 0.733.
  EXPECT_NEAR(v.probability, 0.8 / (0.8 + 10 * 0.02 + 1.0 / 11.0), 1e-4);
  // Contradicting observations make "none" the most probable class inside the distribution,
  // but a voxel exists because something was seen: its answer is a labeled class.
  for (int c = 1; c < kClasses; ++c) map.Insert(p, c, 0.8f);
  v = At(map, p);
  EXPECT_NE(v.label, kNone);
}

TEST(SemanticVoxelMap, MaxConfidenceKeepsTheMostConfidentObservation) {
  SemanticVoxelMap map(0.1, Fusion::kMaxConfidence, ConfusionModel::Uniform(kClasses, 0.8, kNone),
                       1e-3, kNone);
  const Eigen::Vector3f p(2.0f, 3.0f, 0.5f);
  map.Insert(p, kFuel, 0.6f);
  map.Insert(p, kGround, 0.9f);
  map.Insert(p, kFuel, 0.7f);
  map.Insert(p, kFuel, 0.7f);
  SemanticVoxel v = At(map, p);
  EXPECT_EQ(v.label, kGround);
  EXPECT_FLOAT_EQ(v.probability, 0.9f);
  EXPECT_EQ(v.observations, 4u);
  map.Insert(p, kFuel, 0.95f);
  v = At(map, p);
  EXPECT_EQ(v.label, kFuel);
  EXPECT_FLOAT_EQ(v.probability, 0.95f);
}

TEST(SemanticVoxelMap, ProbabilitiesStayWithinTheFloorSoEvidenceCanStillTurnAVoxel) {
  for (const double floor : {1e-3, 1e-2, 0.05}) {
    SemanticVoxelMap map = Bayesian(floor);
    const Eigen::Vector3f p(-0.01f, -7.0f, 3.3f);
    for (int k = 0; k < 200; ++k) {
      map.Insert(p, kFuel, 0.8f);
      const SemanticVoxel v = At(map, p);
      ASSERT_EQ(v.label, kFuel);
      ASSERT_GE(v.probability, floor - 1e-6) << "floor " << floor << " after " << k + 1;
      ASSERT_LE(v.probability, 1.0 - floor + 1e-6) << "floor " << floor << " after " << k + 1;
    }
    // 200 fuel observations: without the floor the ground probability would be 0.025^200 (0 in
    // float) and no evidence could move it. With it, three ground observations turn the voxel.
    int turned_after = 0;
    for (int k = 1; k <= 3 && turned_after == 0; ++k) {
      map.Insert(p, kGround, 0.8f);
      const SemanticVoxel v = At(map, p);
      ASSERT_GE(v.probability, floor - 1e-6);
      ASSERT_LE(v.probability, 1.0 - floor + 1e-6);
      if (v.label == kGround) turned_after = k;
    }
    EXPECT_GT(turned_after, 0) << "floor " << floor;
  }
}

TEST(SemanticVoxelMap, VoxelsAreAxisAlignedCellsOnBothSidesOfZero) {
  SemanticVoxelMap map = Bayesian(1e-3);
  map.Insert(Eigen::Vector3f(-0.01f, 0.01f, 0.19f), kFuel, 0.8f);
  map.Insert(Eigen::Vector3f(-0.09f, 0.09f, 0.11f), kGround, 0.8f);  // the same voxel
  map.Insert(Eigen::Vector3f(0.01f, 0.01f, 0.19f), kFuel, 0.8f);     // the next one in x
  const std::vector<SemanticVoxel> voxels = map.Voxels();
  ASSERT_EQ(voxels.size(), 2u);
  EXPECT_TRUE(voxels[0].center.isApprox(Eigen::Vector3d(-0.05, 0.05, 0.15), 1e-9));
  EXPECT_EQ(voxels[0].observations, 2u);
  EXPECT_TRUE(voxels[1].center.isApprox(Eigen::Vector3d(0.05, 0.05, 0.15), 1e-9));
  map.Clear();
  EXPECT_EQ(map.size(), 0u);
  EXPECT_FALSE(map.Query(Eigen::Vector3f(0.01f, 0.01f, 0.19f), nullptr));
}

TEST(SemanticVoxelMap, AConfusionMatrixOfTheWrongSizeIsAConfigError) {
  const core::Error e =
      test::Catch([] { ConfusionModel::FromMatrix(kClasses, std::vector<double>(11 * 11, 1.0)); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kConfig);
  EXPECT_NE(e.message().find("121 values"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("144"), std::string::npos) << e.what();
  std::vector<double> negative(4, 0.5);
  negative[1] = -0.5;
  EXPECT_EQ(test::Catch([&] { ConfusionModel::FromMatrix(2, negative); }).kind(),
            core::ErrorKind::kConfig);
  // A valid matrix: rows normalized, the column of an observation is P(observed | true).
  const ConfusionModel m = ConfusionModel::FromMatrix(2, {3.0, 1.0, 1.0, 1.0});
  EXPECT_FLOAT_EQ(m.Column(0)[0], 0.75f);
  EXPECT_FLOAT_EQ(m.Column(0)[1], 0.5f);
  EXPECT_FLOAT_EQ(m.Column(1)[0], 0.25f);
}

}  // namespace
}  // namespace fieldslam::mappers::semantic
