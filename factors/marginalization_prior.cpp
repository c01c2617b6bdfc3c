#include "factors/marginalization_prior.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "factors/parameter_layout.hpp"
#include "factors/pose_manifold.hpp"

namespace fieldslam::factors {

namespace {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

int TangentSizeOf(const BlockRef& b) { return b.type == BlockType::kPose ? 6 : b.ambient_size; }

// d(x [+] delta)/d delta at 0, ambient x tangent.
Eigen::MatrixXd PlusJacobianOf(const BlockRef& b) {
  if (b.type == BlockType::kEuclidean) {
    return Eigen::MatrixXd::Identity(b.ambient_size, b.ambient_size);
  }
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
  PoseManifold().PlusJacobian(b.values, P.data());
  return P;
}

}  // namespace

LinearizedPrior MarginalizeSchur(const Eigen::MatrixXd& H, const Eigen::VectorXd& b,
                                 int marginalized_size, std::vector<PriorBlock> kept_blocks,
                                 double eigenvalue_threshold) {
  const int n = static_cast<int>(H.rows());
  int kept_size = 0;
  for (const PriorBlock& block : kept_blocks) kept_size += block.TangentSize();
  if (H.cols() != n || b.size() != n || marginalized_size < 0 ||
      marginalized_size + kept_size != n) {
    core::ThrowInvalidArgument("MarginalizeSchur: H is " + std::to_string(H.rows()) + "x" +
                               std::to_string(H.cols()) + ", b " + std::to_string(b.size()) +
                               ", marginalized " + std::to_string(marginalized_size) + " + kept " +
                               std::to_string(kept_size));
  }
  const int m = marginalized_size;
  const int k = kept_size;
  Eigen::MatrixXd H_star = H.bottomRightCorner(k, k);
  Eigen::VectorXd b_star = b.tail(k);
  if (m > 0) {
    const Eigen::MatrixXd H_mm = 0.5 * (H.topLeftCorner(m, m) + H.topLeftCorner(m, m).transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_mm(H_mm);
    const Eigen::VectorXd inv_lambda = (eig_mm.eigenvalues().array() > eigenvalue_threshold)
                                           .select(eig_mm.eigenvalues().array().inverse(), 0.0);
    const Eigen::MatrixXd H_mm_pinv =
        eig_mm.eigenvectors() * inv_lambda.asDiagonal() * eig_mm.eigenvectors().transpose();
    const Eigen::MatrixXd H_km = H.bottomLeftCorner(k, m);
    H_star -= H_km * H_mm_pinv * H_km.transpose();
    b_star -= H_km * H_mm_pinv * b.head(m);
  }
  H_star = 0.5 * (H_star + H_star.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H_star);
  std::vector<int> kept_directions;
  for (int i = 0; i < k; ++i) {
    if (eig.eigenvalues()(i) > eigenvalue_threshold) kept_directions.push_back(i);
  }
  LinearizedPrior prior;
  prior.blocks = std::move(kept_blocks);
  prior.num_dropped = k - static_cast<int>(kept_directions.size());
  const int rank = static_cast<int>(kept_directions.size());
  prior.J.resize(rank, k);
  prior.r0.resize(rank);
  for (int row = 0; row < rank; ++row) {
    const int i = kept_directions[row];
    const double sqrt_lambda = std::sqrt(eig.eigenvalues()(i));
    const Eigen::VectorXd v = eig.eigenvectors().col(i);
    prior.J.row(row) = sqrt_lambda * v.transpose();
    prior.r0(row) = v.dot(b_star) / sqrt_lambda;
  }
  return prior;
}

LinearizedPrior Marginalize(const std::vector<ResidualTerm>& terms,
                            const std::vector<BlockRef>& marginalized,
                            const std::vector<BlockRef>& kept, double eigenvalue_threshold,
                            const std::vector<const double*>& held) {
  const std::set<const double*> held_set(held.begin(), held.end());
  // Tangent offsets: marginalized blocks first, then the kept ones.
  std::map<const double*, std::pair<int, const BlockRef*>> index;
  int offset = 0;
  int marginalized_size = 0;
  for (const auto* list : {&marginalized, &kept}) {
    for (const BlockRef& block : *list) {
      if (block.values == nullptr || block.ambient_size <= 0 ||
          (block.type == BlockType::kPose && block.ambient_size != kPoseSize)) {
        core::ThrowInvalidArgument("Marginalize: a block has no values or a wrong size");
      }
      if (!index.emplace(block.values, std::make_pair(offset, &block)).second) {
        core::ThrowInvalidArgument("Marginalize: a block is listed twice");
      }
      offset += TangentSizeOf(block);
    }
    if (list == &marginalized) marginalized_size = offset;
  }
  const int n = offset;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);

  for (std::size_t t = 0; t < terms.size(); ++t) {
    const ResidualTerm& term = terms[t];
    const auto& sizes = term.cost->parameter_block_sizes();
    if (sizes.size() != term.blocks.size()) {
      core::ThrowInvalidArgument("Marginalize: term " + std::to_string(t) + " has " +
                                 std::to_string(term.blocks.size()) + " blocks, its cost " +
                                 std::to_string(sizes.size()));
    }
    const int num_residuals = term.cost->num_residuals();
    std::vector<RowMatrixXd> jacobians(sizes.size());
    std::vector<double*> jacobian_ptrs(sizes.size());
    std::vector<const BlockRef*> refs(sizes.size());
    std::vector<int> offsets(sizes.size());
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      if (held_set.count(term.blocks[i])) {
        jacobian_ptrs[i] = nullptr;
        continue;
      }
      const auto it = index.find(term.blocks[i]);
      if (it == index.end() || it->second.second->ambient_size != sizes[i]) {
        core::ThrowInvalidArgument("Marginalize: term " + std::to_string(t) + " block " +
                                   std::to_string(i) +
                                   " is neither marginalized nor kept (or has a wrong size)");
      }
      offsets[i] = it->second.first;
      refs[i] = it->second.second;
      jacobians[i].resize(num_residuals, sizes[i]);
      jacobian_ptrs[i] = jacobians[i].data();
    }
    Eigen::VectorXd r(num_residuals);
    if (!term.cost->Evaluate(term.blocks.data(), r.data(), jacobian_ptrs.data())) {
      core::ThrowNumerical("Marginalize: term " + std::to_string(t) + " failed to evaluate");
    }
    double weight = 1.0;
    if (term.loss != nullptr) {
      double rho[3];
      term.loss->Evaluate(r.squaredNorm(), rho);
      weight = std::sqrt(std::max(rho[1], 0.0));
    }
    std::vector<Eigen::MatrixXd> J_tangent(sizes.size());
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      if (jacobian_ptrs[i] != nullptr)
        J_tangent[i] = weight * (jacobians[i] * PlusJacobianOf(*refs[i]));
    }
    const Eigen::VectorXd r_weighted = weight * r;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      if (jacobian_ptrs[i] == nullptr) continue;
      const int ti = static_cast<int>(J_tangent[i].cols());
      b.segment(offsets[i], ti) += J_tangent[i].transpose() * r_weighted;
      for (std::size_t j = 0; j < sizes.size(); ++j) {
        if (jacobian_ptrs[j] == nullptr) continue;
        const int tj = static_cast<int>(J_tangent[j].cols());
        H.block(offsets[i], offsets[j], ti, tj) += J_tangent[i].transpose() * J_tangent[j];
      }
    }
  }

  std::vector<PriorBlock> kept_blocks;
  for (const BlockRef& block : kept) {
    PriorBlock prior_block;
    prior_block.type = block.type;
    prior_block.x0.assign(block.values, block.values + block.ambient_size);
    kept_blocks.push_back(std::move(prior_block));
  }
  return MarginalizeSchur(H, b, marginalized_size, std::move(kept_blocks), eigenvalue_threshold);
}

MarginalizationPrior::MarginalizationPrior(LinearizedPrior prior) : prior_(std::move(prior)) {
  int offset = 0;
  for (const PriorBlock& block : prior_.blocks) {
    if (block.type == BlockType::kPose && block.AmbientSize() != kPoseSize) {
      core::ThrowInvalidArgument("MarginalizationPrior: a pose block must have 7 values");
    }
    mutable_parameter_block_sizes()->push_back(block.AmbientSize());
    tangent_offsets_.push_back(offset);
    offset += block.TangentSize();
  }
  if (offset != prior_.J.cols() || prior_.J.rows() != prior_.r0.size()) {
    core::ThrowInvalidArgument("MarginalizationPrior: J is " + std::to_string(prior_.J.rows()) +
                               "x" + std::to_string(prior_.J.cols()) + " for blocks of tangent " +
                               std::to_string(offset) + " and r0 of " +
                               std::to_string(prior_.r0.size()));
  }
  set_num_residuals(static_cast<int>(prior_.r0.size()));
}

bool MarginalizationPrior::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const int rows = static_cast<int>(prior_.r0.size());
  const int n = static_cast<int>(prior_.J.cols());
  Eigen::VectorXd dx(n);
  std::vector<Eigen::Matrix3d> Jr_inv(prior_.blocks.size());
  for (std::size_t i = 0; i < prior_.blocks.size(); ++i) {
    const PriorBlock& block = prior_.blocks[i];
    const int o = tangent_offsets_[i];
    const double* x = parameters[i];
    if (block.type == BlockType::kEuclidean) {
      for (int d = 0; d < block.AmbientSize(); ++d) dx(o + d) = x[d] - block.x0[d];
    } else {
      PoseManifold().Minus(x, block.x0.data(), dx.data() + o);
      Jr_inv[i] = core::RightJacobianInverseSO3(dx.segment<3>(o + 3));
    }
  }
  Eigen::Map<Eigen::VectorXd> residuals_out(residuals, rows);
  residuals_out = prior_.r0 + prior_.J * dx;
  if (jacobians == nullptr) return true;
  for (std::size_t i = 0; i < prior_.blocks.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const PriorBlock& block = prior_.blocks[i];
    const int o = tangent_offsets_[i];
    Eigen::Map<RowMatrixXd> J_out(jacobians[i], rows, block.AmbientSize());
    if (block.type == BlockType::kEuclidean) {
      J_out = prior_.J.middleCols(o, block.TangentSize());
    } else {
      Eigen::Matrix<double, Eigen::Dynamic, 6> J_tangent(rows, 6);
      J_tangent.leftCols<3>() = prior_.J.middleCols(o, 3);
      J_tangent.rightCols<3>() = prior_.J.middleCols(o + 3, 3) * Jr_inv[i];
      const Eigen::Quaterniond q(Eigen::Map<const Eigen::Vector4d>(parameters[i] + 3));
      J_out = LiftPoseJacobian<Eigen::Dynamic>(J_tangent, q.normalized());
    }
  }
  return true;
}

}  // namespace fieldslam::factors
