#include "frontends/loop/pcm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "core/error.hpp"

namespace fieldslam::frontends::loop {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void ThrowConfig(const std::string& key, const std::string& message) {
  core::ErrorLocation loc;
  loc.key = key;
  throw core::Error(core::ErrorKind::kConfig, loc, message);
}

// Covariance of [dt (in a), dphi] of T_a_b as the covariance of its right perturbation
// T_a_b Exp(rho, phi): to first order dt = R rho and dphi = phi.
core::Matrix6d ToRightTangent(const core::SE3& T, const core::Matrix6d& covariance) {
  core::Matrix6d J = core::Matrix6d::Identity();
  J.topLeftCorner<3, 3>() = T.rotation.toRotationMatrix().transpose();
  return J * covariance * J.transpose();
}

bool Finite(const core::SE3& T) {
  return T.translation.allFinite() && T.rotation.coeffs().allFinite() &&
         std::abs(T.rotation.norm() - 1.0) < 1e-6;
}

// The consistency graph the clique solver reads: adjacency, pair distances and the order ties
// are broken in.
struct Graph {
  std::size_t n = 0;
  std::vector<std::vector<char>> adjacent;
  std::vector<std::vector<double>> distance_sq;            // full, symmetric
  std::vector<std::pair<std::int64_t, std::int64_t>> key;  // (from_id, to_id) per vertex
};

struct Clique {
  std::vector<std::size_t> members;  // in canonical order (key, then index)
  double sum_distance_sq = 0.0;
};

class CliqueChooser {
 public:
  explicit CliqueChooser(const Graph& g) : g_(g) {}

  bool Before(std::size_t a, std::size_t b) const {
    return std::tie(g_.key[a], a) < std::tie(g_.key[b], b);
  }

  // Offers a clique (any order); keeps it when it beats the best so far.
  void Offer(std::vector<std::size_t> members) {
    std::sort(members.begin(), members.end(),
              [this](std::size_t a, std::size_t b) { return Before(a, b); });
    Clique c;
    for (std::size_t x = 0; x < members.size(); ++x) {
      for (std::size_t y = x + 1; y < members.size(); ++y) {
        c.sum_distance_sq += g_.distance_sq[members[x]][members[y]];
      }
    }
    c.members = std::move(members);
    if (!best_ || Better(c, *best_)) best_ = std::move(c);
  }

  std::size_t best_size() const { return best_ ? best_->members.size() : 0; }
  const std::optional<Clique>& best() const { return best_; }

 private:
  bool Better(const Clique& a, const Clique& b) const {
    if (a.members.size() != b.members.size()) return a.members.size() > b.members.size();
    if (a.sum_distance_sq != b.sum_distance_sq) return a.sum_distance_sq < b.sum_distance_sq;
    return std::lexicographical_compare(
        a.members.begin(), a.members.end(), b.members.begin(), b.members.end(),
        [this](std::size_t x, std::size_t y) { return Before(x, y); });
  }

  const Graph& g_;
  std::optional<Clique> best_;
};

// Bron-Kerbosch with Tomita pivoting over the maximal cliques; a branch that cannot reach the
// best size found so far is cut (ties are still explored, for the tie-break).
class BronKerbosch {
 public:
  BronKerbosch(const Graph& g, CliqueChooser& chooser) : g_(g), chooser_(chooser) {}

  void Run(const std::vector<std::size_t>& vertices) {
    std::vector<std::size_t> r;
    Expand(r, vertices, {});
  }

 private:
  std::vector<std::size_t> Neighbours(const std::vector<std::size_t>& set, std::size_t v) const {
    std::vector<std::size_t> out;
    for (std::size_t u : set) {
      if (g_.adjacent[v][u]) out.push_back(u);
    }
    return out;
  }

  void Expand(std::vector<std::size_t>& r, std::vector<std::size_t> p, std::vector<std::size_t> x) {
    if (p.empty()) {
      if (x.empty()) chooser_.Offer(r);
      return;
    }
    if (r.size() + p.size() < chooser_.best_size()) return;
    // The pivot: the vertex of P or X with the most neighbours in P (first in order on ties).
    std::size_t pivot = p.front(), pivot_degree = 0;
    bool have_pivot = false;
    for (const auto* set : {&p, &x}) {
      for (std::size_t u : *set) {
        std::size_t d = 0;
        for (std::size_t w : p) d += g_.adjacent[u][w] ? 1 : 0;
        if (!have_pivot || d > pivot_degree) {
          pivot = u;
          pivot_degree = d;
          have_pivot = true;
        }
      }
    }
    std::vector<std::size_t> branch;
    for (std::size_t v : p) {
      if (!g_.adjacent[pivot][v]) branch.push_back(v);
    }
    for (std::size_t v : branch) {
      r.push_back(v);
      Expand(r, Neighbours(p, v), Neighbours(x, v));
      r.pop_back();
      p.erase(std::find(p.begin(), p.end(), v));
      x.push_back(v);
      if (r.size() + p.size() < chooser_.best_size()) return;
    }
  }

  const Graph& g_;
  CliqueChooser& chooser_;
};

// A clique grown greedily from every vertex: each step adds the candidate with the most
// neighbours among the remaining candidates (first in order on ties).
void GreedyCliques(const Graph& g, const std::vector<std::size_t>& vertices,
                   CliqueChooser& chooser) {
  for (std::size_t start : vertices) {
    std::vector<std::size_t> clique = {start};
    std::vector<std::size_t> cand;
    for (std::size_t u : vertices) {
      if (g.adjacent[start][u]) cand.push_back(u);
    }
    while (!cand.empty()) {
      std::size_t pick = cand.front(), pick_degree = 0;
      for (std::size_t k = 0; k < cand.size(); ++k) {
        std::size_t d = 0;
        for (std::size_t w : cand) d += g.adjacent[cand[k]][w] ? 1 : 0;
        if (k == 0 || d > pick_degree) {
          pick = cand[k];
          pick_degree = d;
        }
      }
      clique.push_back(pick);
      std::vector<std::size_t> next;
      for (std::size_t w : cand) {
        if (g.adjacent[pick][w]) next.push_back(w);
      }
      cand = std::move(next);
    }
    chooser.Offer(clique);
  }
}

struct Solution {
  std::vector<std::size_t> accepted;  // ascending
  std::size_t clique_size = 0;
  std::size_t consistent_pairs = 0;
  bool exact = true;
};

Solution SolveGraph(const Graph& g, const PcmOptions& o) {
  Solution s;
  for (std::size_t i = 0; i < g.n; ++i) {
    for (std::size_t j = i + 1; j < g.n; ++j) s.consistent_pairs += g.adjacent[i][j] ? 1 : 0;
  }
  if (g.n == 0) return s;
  CliqueChooser chooser(g);
  std::vector<std::size_t> vertices(g.n);
  for (std::size_t i = 0; i < g.n; ++i) vertices[i] = i;
  std::sort(vertices.begin(), vertices.end(),
            [&chooser](std::size_t a, std::size_t b) { return chooser.Before(a, b); });
  s.exact = g.n <= static_cast<std::size_t>(o.max_exact_candidates);
  if (s.exact) {
    BronKerbosch(g, chooser).Run(vertices);
  } else {
    GreedyCliques(g, vertices, chooser);
  }
  s.clique_size = chooser.best_size();
  if (s.clique_size >= static_cast<std::size_t>(o.min_clique_size)) {
    s.accepted = chooser.best()->members;
    std::sort(s.accepted.begin(), s.accepted.end());
  }
  return s;
}

void ValidateOptions(const PcmOptions& o) {
  if (!(o.max_mahalanobis_sq >= 0.0)) ThrowConfig("max_mahalanobis_sq", "must be >= 0");
  if (o.min_clique_size < 1) ThrowConfig("min_clique_size", "must be at least 1");
  if (o.max_exact_candidates < 0) ThrowConfig("max_exact_candidates", "must be >= 0");
}

void ValidateCandidate(const LoopCandidate& c) {
  const std::string what =
      "loop candidate " + std::to_string(c.from_id) + " -> " + std::to_string(c.to_id) + ": ";
  if (!Finite(c.T_from_to)) core::ThrowInvalidArgument(what + "pose is not finite or not unit");
  if (!c.covariance.allFinite() || !c.covariance.isApprox(c.covariance.transpose(), 1e-9)) {
    core::ThrowInvalidArgument(what + "covariance is not finite and symmetric");
  }
  if (Eigen::LLT<core::Matrix6d>(c.covariance).info() != Eigen::Success) {
    core::ThrowInvalidArgument(what + "covariance is not positive definite");
  }
}

}  // namespace

double CycleDistanceSq(const LoopCandidate& i, const LoopCandidate& j,
                       const RelativePoseEstimate& from_i_from_j,
                       const RelativePoseEstimate& to_j_to_i) {
  // The four factors of C = z_i^-1 T_{from_i, from_j} z_j T_{to_j, to_i} with the covariances
  // of their right perturbations.
  const core::SE3 A[4] = {i.T_from_to.Inverse(), from_i_from_j.T_a_b, j.T_from_to, to_j_to_i.T_a_b};
  const core::Matrix6d Ad_zi = i.T_from_to.Adjoint();
  const core::Matrix6d S[4] = {
      Ad_zi * ToRightTangent(i.T_from_to, i.covariance) * Ad_zi.transpose(),
      ToRightTangent(from_i_from_j.T_a_b, from_i_from_j.covariance),
      ToRightTangent(j.T_from_to, j.covariance),
      ToRightTangent(to_j_to_i.T_a_b, to_j_to_i.covariance)};
  core::Matrix6d cov = S[3];
  core::SE3 after = A[3];  // the product of the factors after the current one
  for (int k = 2; k >= 0; --k) {
    const core::Matrix6d Ad = after.Inverse().Adjoint();
    cov += Ad * S[k] * Ad.transpose();
    after = A[k] * after;
  }
  const core::Vector6d e = core::LogSE3(after);
  if (!e.allFinite() || !cov.allFinite()) return kInf;
  const Eigen::LDLT<core::Matrix6d> ldlt(0.5 * (cov + cov.transpose()));
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      ldlt.vectorD().minCoeff() <= 1e-12 * std::max(1e-300, ldlt.vectorD().maxCoeff())) {
    return kInf;
  }
  const double d2 = e.dot(ldlt.solve(e));
  return std::isfinite(d2) ? std::max(0.0, d2) : kInf;
}

PairwiseConsistency::PairwiseConsistency(const PcmOptions& options, RelativePoseOf relative_pose_of)
    : options_(options), relative_pose_of_(std::move(relative_pose_of)) {
  ValidateOptions(options_);
  if (!relative_pose_of_) core::ThrowInvalidArgument("PairwiseConsistency: no relative_pose_of");
}

double PairwiseConsistency::ComputePair(std::size_t i, std::size_t j) const {
  // Always from the candidate that sorts first, so d^2 does not depend on the order of Add.
  const LoopCandidate* a = &candidates_[i];
  const LoopCandidate* b = &candidates_[j];
  if (std::tie(b->from_id, b->to_id, j) < std::tie(a->from_id, a->to_id, i)) std::swap(a, b);
  const std::optional<RelativePoseEstimate> from = relative_pose_of_(a->from_id, b->from_id);
  const std::optional<RelativePoseEstimate> to = relative_pose_of_(b->to_id, a->to_id);
  if (!from || !to || !Finite(from->T_a_b) || !Finite(to->T_a_b)) return kInf;
  return CycleDistanceSq(*a, *b, *from, *to);
}

void PairwiseConsistency::Append(const LoopCandidate& candidate) {
  candidates_.push_back(candidate);
  const std::size_t i = candidates_.size() - 1;
  std::vector<double> row(i);
  for (std::size_t j = 0; j < i; ++j) row[j] = ComputePair(i, j);
  distance_sq_.push_back(std::move(row));
}

PcmUpdate PairwiseConsistency::Add(const LoopCandidate& candidate) {
  ValidateCandidate(candidate);
  Append(candidate);
  return Solve();
}

PcmUpdate PairwiseConsistency::AddAll(const std::vector<LoopCandidate>& candidates) {
  for (const LoopCandidate& c : candidates) ValidateCandidate(c);
  for (const LoopCandidate& c : candidates) Append(c);
  return Solve();
}

PcmUpdate PairwiseConsistency::Recheck() {
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) distance_sq_[i][j] = ComputePair(i, j);
  }
  return Solve();
}

double PairwiseConsistency::PairDistanceSq(std::size_t i, std::size_t j) const {
  if (i == j) return 0.0;
  return i > j ? distance_sq_[i][j] : distance_sq_[j][i];
}

bool PairwiseConsistency::Consistent(std::size_t i, std::size_t j) const {
  return i != j && PairDistanceSq(i, j) <= options_.max_mahalanobis_sq;
}

PcmUpdate PairwiseConsistency::Solve() {
  Graph g;
  g.n = candidates_.size();
  g.adjacent.assign(g.n, std::vector<char>(g.n, 0));
  g.distance_sq.assign(g.n, std::vector<double>(g.n, 0.0));
  for (std::size_t i = 0; i < g.n; ++i) {
    g.key.emplace_back(candidates_[i].from_id, candidates_[i].to_id);
    for (std::size_t j = 0; j < i; ++j) {
      g.distance_sq[i][j] = g.distance_sq[j][i] = distance_sq_[i][j];
      g.adjacent[i][j] = g.adjacent[j][i] = Consistent(i, j) ? 1 : 0;
    }
  }
  const Solution s = SolveGraph(g, options_);
  PcmUpdate u;
  u.accepted = s.accepted;
  u.clique_size = s.clique_size;
  u.consistent_pairs = s.consistent_pairs;
  u.exact = s.exact;
  std::set_difference(s.accepted.begin(), s.accepted.end(), accepted_.begin(), accepted_.end(),
                      std::back_inserter(u.added));
  std::set_difference(accepted_.begin(), accepted_.end(), s.accepted.begin(), s.accepted.end(),
                      std::back_inserter(u.removed));
  accepted_ = s.accepted;
  return u;
}

PcmUpdate SelectConsistentLoops(const std::vector<LoopCandidate>& candidates,
                                const RelativePoseOf& relative_pose_of, const PcmOptions& options) {
  return PairwiseConsistency(options, relative_pose_of).AddAll(candidates);
}

}  // namespace fieldslam::frontends::loop
