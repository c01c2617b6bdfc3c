// The default labels of `fieldslam eval report`: stems, parent folders where stems collide,
// numbers where whole paths do; --label in the order of the estimates.
#include "apps/eval_cli/estimate_labels.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace fieldslam::eval {
namespace {

using Labels = std::vector<std::string>;

TEST(EstimateLabels, StemsWhenTheyDiffer) {
  EXPECT_EQ(EstimateLabels({"runs/a/orb.tum", "runs/b/vins.txt"}, {}), (Labels{"orb", "vins"}));
}

TEST(EstimateLabels, ParentFoldersWhereStemsCollide) {
  EXPECT_EQ(EstimateLabels({"runs/a/est.tum", "runs/b/est.tum", "other.tum"}, {}),
            (Labels{"a/est", "b/est", "other"}));
  // Same folder name at the first level: one more level, only for the colliding ones.
  EXPECT_EQ(EstimateLabels({"x/run/est.tum", "y/run/est.tum", "z/est.tum"}, {}),
            (Labels{"x/run/est", "y/run/est", "z/est"}));
  // A bare file name cannot grow; the other one does.
  EXPECT_EQ(EstimateLabels({"est.tum", "a/est.tum"}, {}), (Labels{"est", "a/est"}));
  // "./a/../b/est.tum" is b/est.tum.
  EXPECT_EQ(EstimateLabels({"./a/../b/est.tum", "c/est.tum"}, {}), (Labels{"b/est", "c/est"}));
}

TEST(EstimateLabels, TheSamePathTwiceIsNumbered) {
  EXPECT_EQ(EstimateLabels({"/data/a/est.tum", "/data/a/est.tum"}, {}), (Labels{"est", "est (2)"}));
  EXPECT_EQ(EstimateLabels({"x/a/est.tum", "x/a/est.tum", "y/a/est.tum"}, {}),
            (Labels{"x/a/est", "x/a/est (2)", "y/a/est"}));
}

TEST(EstimateLabels, GivenLabelsInOrderTheRestDefault) {
  EXPECT_EQ(EstimateLabels({"a/est.tum", "b/est.tum"}, {"ORB"}), (Labels{"ORB", "est"}));
  // A default equal to a given label grows too.
  EXPECT_EQ(EstimateLabels({"a/x.tum", "b/est.tum"}, {"est"}), (Labels{"est", "b/est"}));
}

TEST(EstimateLabels, BadLabelsAreUsageErrors) {
  for (const Labels& given : {Labels{"a", "b"}, Labels{""}}) {
    try {
      EstimateLabels({"a/est.tum"}, given);
      ADD_FAILURE() << "accepted";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.kind(), core::ErrorKind::kInvalidArgument);
    }
  }
  EXPECT_THROW(EstimateLabels({"a.tum", "b.tum"}, {"x", "x"}), core::Error);
}

}  // namespace
}  // namespace fieldslam::eval
