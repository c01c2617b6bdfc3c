// PCM: a drifting two-lap trajectory with true loops among wrong ones; the lone loop; the
// incremental form against the batch; deterministic ties; the greedy fallback; bad input.
#include "frontends/loop/pcm.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "core/units.hpp"
#include "sim/random.hpp"

namespace fieldslam::frontends::loop {
namespace {

using core::Matrix6d;
using core::SE3;
using core::Vector6d;

// T_a_b perturbed in the [dt (in a), dphi] convention: t + dt, R Exp(dphi).
SE3 Perturbed(const SE3& T, const Vector6d& d) {
  return SE3(T.rotation * core::ExpSO3(d.tail<3>()), T.translation + d.head<3>());
}

Vector6d Sample(sim::Rng& rng, const Vector6d& sigma) {
  Vector6d d;
  for (int k = 0; k < 6; ++k) d[k] = sigma[k] * rng.Normal();
  return d;
}

// [dt, dphi] covariance <-> covariance of the right perturbation T Exp(rho, phi) (dt = R rho).
Matrix6d J(const SE3& T) {
  Matrix6d j = Matrix6d::Identity();
  j.topLeftCorner<3, 3>() = T.rotation.toRotationMatrix().transpose();
  return j;
}
Matrix6d ToRight(const SE3& T, const Matrix6d& c) { return J(T) * c * J(T).transpose(); }
Matrix6d FromRight(const SE3& T, const Matrix6d& c) {
  const Matrix6d ji = J(T).inverse();
  return ji * c * ji.transpose();
}

// Two laps of a 20 m circle, 100 keyframes a lap, with an odometry chain that drifts.
struct Trajectory {
  std::vector<SE3> truth;  // T_world_k
  std::vector<SE3> step;   // measured T_k_k+1
  Matrix6d step_covariance = Matrix6d::Zero();

  // The odometry between a and b with its covariance, composed from the steps.
  RelativePoseEstimate Between(std::int64_t a, std::int64_t b) const {
    const auto lo = static_cast<std::size_t>(std::min(a, b));
    const auto hi = static_cast<std::size_t>(std::max(a, b));
    SE3 T;
    Matrix6d right = Matrix6d::Zero();  // right-perturbation covariance of T_lo_k
    for (std::size_t k = lo; k < hi; ++k) {
      const Matrix6d Ad = step[k].Inverse().Adjoint();
      right = Ad * right * Ad.transpose() + ToRight(step[k], step_covariance);
      T = T * step[k];
    }
    RelativePoseEstimate r;
    if (a <= b) {
      r.T_a_b = T;
      r.covariance = FromRight(T, right);
    } else {  // T_b_a^-1: right perturbation -Ad(T) x
      const Matrix6d Ad = T.Adjoint();
      r.T_a_b = T.Inverse();
      r.covariance = FromRight(r.T_a_b, Ad * right * Ad.transpose());
    }
    return r;
  }
};

Trajectory MakeTrajectory() {
  Trajectory t;
  constexpr int kPerLap = 100;
  for (int k = 0; k < 2 * kPerLap; ++k) {
    const double a = 2.0 * M_PI * k / kPerLap;
    const Eigen::Vector3d p(20.0 * std::cos(a), 20.0 * std::sin(a), 0.3 * std::sin(3.0 * a));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()));
    t.truth.emplace_back(q, p);
  }
  // The covariance is twice the noise's sigma (a frontend's covariances are conservative), so
  // no true pair of this fixture is near the gate by chance.
  Vector6d sigma;
  sigma << 0.05, 0.05, 0.02, 0.002, 0.002, 0.01;
  t.step_covariance = (2.0 * sigma).cwiseAbs2().asDiagonal();
  sim::Rng rng(sim::StreamSeed(11, 1));
  for (std::size_t k = 0; k + 1 < t.truth.size(); ++k) {
    t.step.push_back(Perturbed(t.truth[k].Inverse() * t.truth[k + 1], Sample(rng, sigma)));
  }
  return t;
}

struct Fixture {
  Trajectory trajectory = MakeTrajectory();
  std::vector<LoopCandidate> candidates;
  std::set<std::size_t> true_indices;
  RelativePoseOf relative = [this](std::int64_t a, std::int64_t b) {
    return std::optional<RelativePoseEstimate>(trajectory.Between(a, b));
  };

  Fixture() {
    sim::Rng rng(sim::StreamSeed(11, 2));
    Vector6d sigma;
    sigma << 0.05, 0.05, 0.05, 0.005, 0.005, 0.005;
    const Matrix6d cov = (2.0 * sigma).cwiseAbs2().asDiagonal();
    // 8 true loops: a second-lap keyframe to the first-lap keyframe at (about) the same place;
    // 20 wrong ones: to a first-lap keyframe 25-75 keyframes (30-95 m along the path) away,
    // with a relative pose a place recognizer would plausibly claim (a few metres, any yaw).
    std::vector<LoopCandidate> truth, wrong;
    for (int j = 0; j < 8; ++j) {
      LoopCandidate c;
      c.to_id = 103 + 12 * j;
      c.from_id = c.to_id - 100 + (j % 3) - 1;
      const SE3 z = trajectory.truth[static_cast<std::size_t>(c.from_id)].Inverse() *
                    trajectory.truth[static_cast<std::size_t>(c.to_id)];
      c.T_from_to = Perturbed(z, Sample(rng, sigma));
      c.covariance = cov;
      truth.push_back(c);
    }
    for (int j = 0; j < 20; ++j) {
      LoopCandidate c;
      c.to_id = 100 + static_cast<std::int64_t>(rng.Uniform(0.0, 99.0));
      const int away = 25 + static_cast<int>(rng.Uniform(0.0, 50.0));
      c.from_id = (c.to_id - 100 + away) % 100;
      const Eigen::Quaterniond q(
          Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()));
      c.T_from_to = SE3(q, Eigen::Vector3d(rng.Uniform(-3, 3), rng.Uniform(-3, 3), 0.1));
      c.covariance = cov;
      wrong.push_back(c);
    }
    // Interleaved as a recognizer would deliver them: by the later keyframe.
    for (const auto& c : truth) candidates.push_back(c);
    for (const auto& c : wrong) candidates.push_back(c);
    std::vector<std::size_t> order(candidates.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [this](std::size_t a, std::size_t b) {
      return candidates[a].to_id < candidates[b].to_id;
    });
    std::vector<LoopCandidate> sorted;
    for (std::size_t i : order) {
      if (i < truth.size()) true_indices.insert(sorted.size());
      sorted.push_back(candidates[i]);
    }
    candidates = sorted;
  }
};

std::set<std::pair<std::int64_t, std::int64_t>> Keys(const std::vector<LoopCandidate>& c,
                                                     const std::vector<std::size_t>& idx) {
  std::set<std::pair<std::int64_t, std::int64_t>> out;
  for (std::size_t i : idx) out.emplace(c[i].from_id, c[i].to_id);
  return out;
}

TEST(Pcm, AcceptsExactlyTheTrueLoopsAmongWrongOnes) {
  const Fixture f;
  ASSERT_EQ(f.candidates.size(), 28u);
  // The drift this odometry has by the second lap: where it puts keyframe 100 against 0.
  const SE3 odo = f.trajectory.Between(0, 100).T_a_b;
  const SE3 err = (f.trajectory.truth[0].Inverse() * f.trajectory.truth[100]).Inverse() * odo;
  const PcmOptions o;
  PairwiseConsistency pcm(o, f.relative);
  const PcmUpdate u = pcm.AddAll(f.candidates);
  double worst_true = 0.0, best_wrong = 1e300;
  int wrong_consistent = 0;  // pairs with a wrong loop that pass the gate all the same
  for (std::size_t i = 0; i < f.candidates.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const double d2 = pcm.PairDistanceSq(i, j);
      EXPECT_EQ(d2, pcm.PairDistanceSq(j, i));
      if (f.true_indices.count(i) && f.true_indices.count(j)) {
        worst_true = std::max(worst_true, d2);
      } else {
        best_wrong = std::min(best_wrong, d2);
        wrong_consistent += pcm.Consistent(i, j) ? 1 : 0;
      }
    }
  }
  std::printf(
      "drift after a lap %.2f m, %.1f deg; pair d^2: true pairs at most %.2f, pairs with "
      "a wrong loop at least %.1f (%d of them within the gate)\n",
      err.translation.norm(), core::RadToDeg(core::AngleOf(err.rotation)), worst_true, best_wrong,
      wrong_consistent);
  EXPECT_GT(err.translation.norm(), 2.5);
  EXPECT_LE(worst_true, o.max_mahalanobis_sq);
  EXPECT_TRUE(u.exact);
  EXPECT_EQ(u.clique_size, 8u);
  EXPECT_EQ(std::set<std::size_t>(u.accepted.begin(), u.accepted.end()), f.true_indices);
  EXPECT_EQ(u.added, u.accepted);
  EXPECT_TRUE(u.removed.empty());
  // The 8 * 7 / 2 true pairs, and a few with a wrong loop: far apart on the path the odometry
  // is too uncertain to tell, and the clique is what rejects them.
  EXPECT_EQ(u.consistent_pairs, 28u + static_cast<std::size_t>(wrong_consistent));
  EXPECT_LT(wrong_consistent, 10);
}

TEST(Pcm, ALoneLoopWaitsForASecondOne) {
  const Fixture f;
  std::vector<std::size_t> t(f.true_indices.begin(), f.true_indices.end());
  PairwiseConsistency pcm(PcmOptions{}, f.relative);
  PcmUpdate u = pcm.Add(f.candidates[t[0]]);
  EXPECT_TRUE(u.accepted.empty());
  EXPECT_EQ(u.clique_size, 1u);
  // A wrong loop does not confirm it.
  for (std::size_t i = 0; i < f.candidates.size(); ++i) {
    if (f.true_indices.count(i)) continue;
    u = pcm.Add(f.candidates[i]);
    EXPECT_TRUE(u.accepted.empty());
    break;
  }
  // A second true one does: both go in together.
  u = pcm.Add(f.candidates[t[1]]);
  EXPECT_EQ(u.accepted, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(u.added, u.accepted);
  // With min_clique_size 1 a lone loop is accepted unchecked.
  PcmOptions one;
  one.min_clique_size = 1;
  PairwiseConsistency alone(one, f.relative);
  EXPECT_EQ(alone.Add(f.candidates[t[0]]).accepted, (std::vector<std::size_t>{0}));
}

TEST(Pcm, IncrementalAddsEndWhereTheBatchDoes) {
  const Fixture f;
  const PcmUpdate batch = SelectConsistentLoops(f.candidates, f.relative, PcmOptions{});
  PairwiseConsistency pcm(PcmOptions{}, f.relative);
  std::set<std::size_t> held;  // what a caller holding loop edges would hold
  for (const LoopCandidate& c : f.candidates) {
    const PcmUpdate u = pcm.Add(c);
    for (std::size_t i : u.removed) EXPECT_EQ(held.erase(i), 1u);
    for (std::size_t i : u.added) EXPECT_TRUE(held.insert(i).second);
    EXPECT_EQ(std::vector<std::size_t>(held.begin(), held.end()), u.accepted);
  }
  EXPECT_EQ(pcm.accepted(), batch.accepted);
  // The order of arrival does not matter: reversed and shuffled, the same loops.
  const auto expected = Keys(f.candidates, batch.accepted);
  std::vector<LoopCandidate> reversed(f.candidates.rbegin(), f.candidates.rend());
  EXPECT_EQ(Keys(reversed, SelectConsistentLoops(reversed, f.relative, {}).accepted), expected);
  std::vector<LoopCandidate> shuffled = f.candidates;
  sim::Rng rng(sim::StreamSeed(11, 3));
  for (std::size_t i = shuffled.size(); i > 1; --i) {
    std::swap(shuffled[i - 1],
              shuffled[static_cast<std::size_t>(rng.Uniform(0.0, static_cast<double>(i)))]);
  }
  EXPECT_EQ(Keys(shuffled, SelectConsistentLoops(shuffled, f.relative, {}).accepted), expected);
  // Recheck with unchanged odometry changes nothing.
  const PcmUpdate again = pcm.Recheck();
  EXPECT_EQ(again.accepted, batch.accepted);
  EXPECT_TRUE(again.added.empty());
  EXPECT_TRUE(again.removed.empty());
}

TEST(Pcm, TiesGoToTheTighterSetThenToTheFirstKeys) {
  // Odometry that says every keyframe is at the same pose; loops (10->20, 11->21) agree on X,
  // (30->40, 31->41) on Y, X and Y disagree: two cliques of two, both with d^2 = 0.
  const RelativePoseOf still = [](std::int64_t, std::int64_t) {
    RelativePoseEstimate r;
    r.covariance = 1e-4 * Matrix6d::Identity();
    return std::optional<RelativePoseEstimate>(r);
  };
  const SE3 X(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  const SE3 Y(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())),
              Eigen::Vector3d(0, 2, 0));
  const Matrix6d cov = 1e-2 * Matrix6d::Identity();
  const std::vector<LoopCandidate> a = {{10, 20, X, cov}, {11, 21, X, cov}};
  const std::vector<LoopCandidate> b = {{30, 40, Y, cov}, {31, 41, Y, cov}};
  const std::set<std::pair<std::int64_t, std::int64_t>> first = {{10, 20}, {11, 21}};
  for (const auto& order : {std::vector<LoopCandidate>{a[0], a[1], b[0], b[1]},
                            std::vector<LoopCandidate>{b[0], b[1], a[0], a[1]},
                            std::vector<LoopCandidate>{b[1], a[1], b[0], a[0]}}) {
    const PcmUpdate u = SelectConsistentLoops(order, still, {});
    EXPECT_EQ(u.clique_size, 2u);
    EXPECT_EQ(Keys(order, u.accepted), first);
  }
  // Y's pair made slightly less consistent: the other pair wins whatever its keys.
  std::vector<LoopCandidate> c = {
      {10, 20, Y, cov}, {11, 21, Y, cov}, {30, 40, X, cov}, {31, 41, X, cov}};
  c[1].T_from_to.translation.x() += 0.05;
  const PcmUpdate u = SelectConsistentLoops(c, still, {});
  EXPECT_EQ(u.accepted, (std::vector<std::size_t>{2, 3}));
}

TEST(Pcm, GreedyFallbackFindsTheTrueLoopsToo) {
  const Fixture f;
  PcmOptions o;
  o.max_exact_candidates = 10;
  const PcmUpdate u = SelectConsistentLoops(f.candidates, f.relative, o);
  EXPECT_FALSE(u.exact);
  EXPECT_EQ(std::set<std::size_t>(u.accepted.begin(), u.accepted.end()), f.true_indices);
}

TEST(Pcm, CycleDistanceIsTheMahalanobisDistanceOfTheDisagreement) {
  // The same loop measured twice, 0.3 m apart along x of `from`, each with sigma 0.1: the cycle
  // is that offset with twice the variance, d^2 = 0.3^2 / (2 * 0.01) = 4.5.
  const SE3 z(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1).normalized())),
              Eigen::Vector3d(1.0, -2.0, 0.5));
  LoopCandidate i{0, 5, z, 0.01 * Matrix6d::Identity()};
  LoopCandidate j = i;
  j.T_from_to.translation.x() += 0.3;
  const RelativePoseEstimate same;  // identity, no uncertainty
  EXPECT_NEAR(CycleDistanceSq(i, i, same, same), 0.0, 1e-20);
  EXPECT_NEAR(CycleDistanceSq(i, j, same, same), 4.5, 0.02);
  EXPECT_NEAR(CycleDistanceSq(j, i, same, same), 4.5, 0.02);
}

TEST(Pcm, RejectsBadCandidatesAndTreatsUnknownOdometryAsInconsistent) {
  const RelativePoseOf unknown = [](std::int64_t, std::int64_t) {
    return std::optional<RelativePoseEstimate>();
  };
  PairwiseConsistency pcm(PcmOptions{}, unknown);
  LoopCandidate c{0, 10, SE3(), Matrix6d::Identity()};
  c.covariance(2, 2) = 0.0;  // not positive definite
  EXPECT_THROW(pcm.Add(c), core::Error);
  c.covariance = Matrix6d::Identity();
  c.T_from_to.translation.x() = std::nan("");
  EXPECT_THROW(pcm.Add(c), core::Error);
  EXPECT_EQ(pcm.size(), 0u);
  c.T_from_to = SE3();
  pcm.Add(c);
  const PcmUpdate u = pcm.Add(LoopCandidate{1, 11, SE3(), Matrix6d::Identity()});
  EXPECT_TRUE(std::isinf(pcm.PairDistanceSq(0, 1)));
  EXPECT_FALSE(pcm.Consistent(0, 1));
  EXPECT_TRUE(u.accepted.empty());
  EXPECT_EQ(u.consistent_pairs, 0u);
  PcmOptions bad;
  bad.min_clique_size = 0;
  EXPECT_THROW(PairwiseConsistency(bad, unknown), core::Error);
  EXPECT_THROW(PairwiseConsistency(PcmOptions{}, RelativePoseOf{}), core::Error);
}

}  // namespace
}  // namespace fieldslam::frontends::loop
