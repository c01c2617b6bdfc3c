#include <Eigen/Cholesky>
#include <algorithm>
#include <vector>

#include "backends/sliding_window.hpp"

// The window's marginal pose covariances with landmarks (Schur-eliminated), and the pairs of
// consecutive keyframes the global pose graph's summary edges take.
namespace fieldslam::backends {

void SlidingWindow::SchurCovariances(const std::set<BlockKey>& used) {
  // With landmarks: H = J^T J over the variable blocks (tangent), the 3-D landmark blocks
  // eliminated exactly (H_ll is block diagonal), the dense rest inverted. Much cheaper than
  // ceres::Covariance on the whole problem; robust losses weigh a residual by sqrt(rho'), as
  // in the marginalization (factors/marginalization_prior.hpp).
  constexpr int kL = factors::kLandmarkSize;
  using LandmarkJacobian = Eigen::Matrix<double, Eigen::Dynamic, kL>;
  std::map<BlockKey, Eigen::Index> offset;
  Eigen::Index n_rest = 0;
  std::map<std::int64_t, std::size_t> landmark_index;
  for (const BlockKey& k : used) {
    if (IsConstant(k)) continue;
    if (k.kind == BlockKind::kLandmark) {
      const std::size_t n = landmark_index.size();
      landmark_index[k.id] = n;
    } else {
      offset[k] = n_rest;
      n_rest += IsPose(k) ? 6 : SizeOf(k);
    }
  }
  const std::size_t n_l = landmark_index.size();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n_rest, n_rest);
  std::vector<Eigen::Matrix3d> H_ll(n_l, Eigen::Matrix3d::Zero());
  // H_rl block by block, sparse: a landmark couples only the blocks that observe it.
  std::vector<std::vector<std::pair<Eigen::Index, LandmarkJacobian>>> H_rl(n_l);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (const WindowFactor& f : factors_) {
    const auto& sizes = f.cost->parameter_block_sizes();
    const int m = f.cost->num_residuals();
    std::vector<const double*> values;
    std::vector<RowMajor> ambient;
    std::vector<double*> jac;
    for (std::size_t i = 0; i < f.blocks.size(); ++i) {
      values.push_back(Values(f.blocks[i]));
      ambient.emplace_back(m, sizes[i]);
    }
    for (std::size_t i = 0; i < f.blocks.size(); ++i)
      jac.push_back(IsConstant(f.blocks[i]) ? nullptr : ambient[i].data());
    Eigen::VectorXd r(m);
    if (!f.cost->Evaluate(values.data(), r.data(), jac.data()) || !r.allFinite()) return;
    double w = 1.0;
    if (f.loss) {
      double rho[3];
      f.loss->Evaluate(r.squaredNorm(), rho);
      w = std::sqrt(std::max(rho[1], 0.0));
    }
    // Tangent Jacobians of the variable blocks: (offset or landmark, matrix).
    std::vector<std::pair<Eigen::Index, Eigen::MatrixXd>> rest;
    std::size_t lm = n_l;
    LandmarkJacobian j_l;
    for (std::size_t i = 0; i < f.blocks.size(); ++i) {
      const BlockKey& k = f.blocks[i];
      if (IsConstant(k)) continue;
      Eigen::MatrixXd T = w * ambient[i];
      if (IsPose(k)) {
        Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
        pose_manifold_.PlusJacobian(values[i], P.data());
        T = (T * P).eval();
      }
      if (k.kind == BlockKind::kLandmark) {
        lm = landmark_index.at(k.id);
        j_l = T;
      } else {
        rest.emplace_back(offset.at(k), std::move(T));
      }
    }
    for (const auto& [o1, J1] : rest)
      for (const auto& [o2, J2] : rest)
        H.block(o1, o2, J1.cols(), J2.cols()).noalias() += J1.transpose() * J2;
    if (lm < n_l) {
      H_ll[lm].noalias() += j_l.transpose() * j_l;
      auto& column = H_rl[lm];
      for (const auto& [o, J1] : rest) {
        const LandmarkJacobian v = J1.transpose() * j_l;
        const auto same = std::find_if(column.begin(), column.end(),
                                       [o = o](const auto& entry) { return entry.first == o; });
        if (same == column.end())
          column.emplace_back(o, v);
        else
          same->second += v;
      }
    }
  }
  // H -= H_rl H_ll^-1 H_lr, landmark by landmark over the blocks each one couples.
  for (std::size_t l = 0; l < n_l; ++l) {
    const Eigen::LDLT<Eigen::Matrix3d> ll(H_ll[l]);
    if (ll.info() != Eigen::Success || !ll.isPositive() || !(ll.vectorD().minCoeff() > 0.0))
      continue;
    for (const auto& [oa, va] : H_rl[l]) {
      const LandmarkJacobian inv_lr = ll.solve(va.transpose()).transpose();
      for (const auto& [ob, vb] : H_rl[l])
        H.block(oa, ob, va.rows(), vb.rows()).noalias() -= inv_lr * vb.transpose();
    }
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(0.5 * (H + H.transpose()));
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return;
  const Eigen::MatrixXd C = ldlt.solve(Eigen::MatrixXd::Identity(n_rest, n_rest));
  if (!C.allFinite()) return;
  for (std::int64_t id : keyframes_) {
    auto it = offset.find({BlockKind::kPose, id});
    if (it == offset.end()) continue;
    const core::Matrix6d block = C.block<6, 6>(it->second, it->second);
    if (block.diagonal().minCoeff() > 0.0) covariances_[id] = block;
  }
  for (const auto& [id_a, id_b] : ConsecutivePairs(used)) {
    const Eigen::Index a = offset.at({BlockKind::kPose, id_a});
    const Eigen::Index b = offset.at({BlockKind::kPose, id_b});
    Eigen::Matrix<double, 12, 12> joint;
    joint << C.block<6, 6>(a, a), C.block<6, 6>(a, b), C.block<6, 6>(b, a), C.block<6, 6>(b, b);
    pair_covariances_[id_a] = joint;
  }
}

std::vector<std::pair<std::int64_t, std::int64_t>> SlidingWindow::ConsecutivePairs(
    const std::set<BlockKey>& used) const {
  // The summary edges of the global pose graph (pose_graph.hpp): each keyframe with the next.
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  const auto variable = [&](std::int64_t id) {
    return used.count({BlockKind::kPose, id}) && !IsConstant({BlockKind::kPose, id});
  };
  for (auto it = keyframes_.begin(); it != keyframes_.end() && std::next(it) != keyframes_.end();
       ++it)
    if (variable(*it) && variable(*std::next(it))) out.emplace_back(*it, *std::next(it));
  return out;
}

void SlidingWindow::PairCovarianceFrom(const ceres::Covariance& covariance,
                                       const std::pair<std::int64_t, std::int64_t>& pair) {
  const double* a = Values({BlockKind::kPose, pair.first});
  const double* b = Values({BlockKind::kPose, pair.second});
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> aa, ab, bb;
  if (!covariance.GetCovarianceBlockInTangentSpace(a, a, aa.data()) ||
      !covariance.GetCovarianceBlockInTangentSpace(a, b, ab.data()) ||
      !covariance.GetCovarianceBlockInTangentSpace(b, b, bb.data()))
    return;
  Eigen::Matrix<double, 12, 12> joint;
  joint << aa, ab, ab.transpose(), bb;
  pair_covariances_[pair.first] = joint;
}

}  // namespace fieldslam::backends
