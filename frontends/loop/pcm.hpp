#pragma once
/// Pairwise Consistency Maximization (Mangelson, Dominic, Eustice & Vasudevan, ICRA 2018), as
/// Kimera-RPGO applies it to loop closures: a place-recognition match is wrong often enough
/// that one bad loop can fold the map, and a single loop cannot be checked against anything,
/// but two loops can be checked against each other and the odometry between them.
///
/// Two loops i, j (z_i = T_{from_i, to_i}, z_j) are consistent when the cycle
///
///   C_ij = z_i^-1 * T_{from_i, from_j} * z_j * T_{to_j, to_i}
///
/// (T_{a,b} the odometry / estimate motion between keyframes a and b) is the identity within its
/// uncertainty: d^2 = Log(C_ij)^T S^-1 Log(C_ij) <= max_mahalanobis_sq, Log = core::LogSE3
/// (rho, phi) and S the first-order covariance of the cycle, the sum of the four terms'
/// covariances moved to the cycle's end by adjoints (right perturbations: A Exp(x) B =
/// A B Exp(Ad(B^-1) x) and (z Exp(x))^-1 = z^-1 Exp(-Ad(z) x)). The two odometry terms are
/// taken as independent, which holds for an odometry chain when the earlier keyframes of both
/// loops come before their later ones (they are different stretches of the path); for a
/// smoothed estimate it is an approximation. Under the hypothesis that both loops and the
/// odometry are right, d^2 is chi-square with 6 dof: the default threshold 16.81 is its 0.99
/// quantile (0.95: 12.59), so one true pair in a hundred is called inconsistent; a wrong loop
/// puts metres or tens of degrees into the cycle and lands far beyond either.
///
/// The accepted loops are the largest set of pairwise consistent ones: the maximum clique of
/// the graph with an edge per consistent pair (Bron-Kerbosch with Tomita pivoting, branches
/// that cannot reach the best size cut; beyond max_exact_candidates a greedy clique, marked
/// inexact). A set smaller than min_clique_size is not accepted: with the default 2 a loop
/// waits until a second one agrees with it. Among cliques of the same size the one with the
/// smaller sum of pair distances wins, then the one whose (from_id, to_id) list sorts first, so
/// the answer depends on the candidates and not on the order they came in.
///
/// Covariance convention (core/graph_constraints.hpp, factors/parameter_layout.hpp): the 6x6
/// covariance of a relative pose T_a_b is of [dt (m, in frame a), dphi (rad)] with
/// t <- t + dt, R <- R Exp(dphi).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "core/config.hpp"
#include "core/se3.hpp"

namespace fieldslam::frontends::loop {

/// Options of PairwiseConsistency (YAML section chosen by the embedding frontend).
struct PcmOptions {
  double max_mahalanobis_sq = 16.81;  ///< Pair consistency gate on d^2 (chi-square 6 dof, 0.99).
  int min_clique_size = 2;            ///< Fewer mutually consistent loops are not accepted.
  int max_exact_candidates = 200;     ///< Beyond, the clique is found greedily.

  void Visit(core::ConfigVisitor& v) {
    v.Field("max_mahalanobis_sq", max_mahalanobis_sq,
            core::Spec("",
                       "two loops are consistent when the squared Mahalanobis distance of "
                       "their cycle with the odometry is at most this (chi-square, 6 dof: "
                       "12.59 at 0.95, 16.81 at 0.99)")
                .Min(0.0));
    v.Field("min_clique_size", min_clique_size,
            core::Spec("",
                       "the largest consistent set is accepted only with at least this many "
                       "loops (1 accepts a lone loop unchecked)")
                .Range(1, 1000000));
    v.Field("max_exact_candidates", max_exact_candidates,
            core::Spec("",
                       "up to this many candidates the maximum clique is exact "
                       "(Bron-Kerbosch); beyond, a greedy clique")
                .Range(0, 1000000));
  }
};

/// One loop hypothesis: a measured relative pose between two keyframes.
struct LoopCandidate {
  std::int64_t from_id = -1;  ///< The earlier keyframe.
  std::int64_t to_id = -1;    ///< The later keyframe.
  core::SE3 T_from_to;        ///< The measured motion (body frames).
  /// Covariance of [dt (m, in from), dphi (rad)], 6x6 symmetric positive definite.
  core::Matrix6d covariance = core::Matrix6d::Identity();
};

/// A relative pose between two keyframes from the odometry or the estimate.
struct RelativePoseEstimate {
  core::SE3 T_a_b;  ///< T_world_a^-1 T_world_b.
  /// Covariance of [dt (m, in a), dphi (rad)], 6x6 symmetric positive semi-definite.
  core::Matrix6d covariance = core::Matrix6d::Zero();
};

/// The relative pose T_a_b of keyframes a and b with its covariance (nullopt: unknown, the
/// pair is then inconsistent). Must work for a after b as well as before.
using RelativePoseOf =
    std::function<std::optional<RelativePoseEstimate>(std::int64_t a, std::int64_t b)>;

/// The squared Mahalanobis distance of the cycle of loops i and j (see the file comment), given
/// T_{from_i, from_j} and T_{to_j, to_i}; +inf when the cycle's covariance is singular.
double CycleDistanceSq(const LoopCandidate& i, const LoopCandidate& j,
                       const RelativePoseEstimate& from_i_from_j,
                       const RelativePoseEstimate& to_j_to_i);

/// What the accepted set is after a change.
struct PcmUpdate {
  std::vector<std::size_t> accepted;  ///< Candidate indices (order of Add), ascending.
  std::vector<std::size_t> added;     ///< Accepted now, not before.
  std::vector<std::size_t> removed;   ///< Accepted before, not now.
  std::size_t clique_size = 0;        ///< Size of the largest consistent set (even if too small).
  std::size_t consistent_pairs = 0;   ///< Edges of the consistency graph.
  bool exact = true;                  ///< The clique is a maximum one (not the greedy fallback).
};

/// The incremental PCM: candidates come one by one, and each Add says which loops the graph
/// should hold now (a caller adds `added` and removes `removed`).
class PairwiseConsistency {
 public:
  /// `relative_pose_of` gives the odometry between keyframes (called from Add and Recheck
  /// only). Throws kConfig for invalid options.
  PairwiseConsistency(const PcmOptions& options, RelativePoseOf relative_pose_of);

  /// Checks the candidate against every earlier one and solves the clique again. Throws
  /// kInvalidArgument for a non-finite pose or a covariance that is not symmetric positive
  /// definite.
  PcmUpdate Add(const LoopCandidate& candidate);
  /// Adds several candidates and solves the clique once (all are checked before any is added).
  PcmUpdate AddAll(const std::vector<LoopCandidate>& candidates);
  /// Computes every pair again with the callback's current answers (the estimate moved) and
  /// solves the clique again.
  PcmUpdate Recheck();

  /// Candidates added so far.
  std::size_t size() const { return candidates_.size(); }
  /// The i-th candidate added.
  const LoopCandidate& candidate(std::size_t i) const { return candidates_[i]; }
  /// The accepted candidates' indices, ascending.
  const std::vector<std::size_t>& accepted() const { return accepted_; }
  /// d^2 of the pair (i, j), symmetric; +inf when the odometry is unknown; 0 for i == j.
  double PairDistanceSq(std::size_t i, std::size_t j) const;
  /// True when the pair (i != j) passes the gate.
  bool Consistent(std::size_t i, std::size_t j) const;

 private:
  double ComputePair(std::size_t i, std::size_t j) const;
  void Append(const LoopCandidate& candidate);
  PcmUpdate Solve();

  PcmOptions options_;
  RelativePoseOf relative_pose_of_;
  std::vector<LoopCandidate> candidates_;
  std::vector<std::vector<double>> distance_sq_;  // lower triangle: [i][j] for j < i
  std::vector<std::size_t> accepted_;
};

/// The batch form: every candidate at once (PairwiseConsistency::AddAll on a fresh instance).
PcmUpdate SelectConsistentLoops(const std::vector<LoopCandidate>& candidates,
                                const RelativePoseOf& relative_pose_of, const PcmOptions& options);

}  // namespace fieldslam::frontends::loop
