#include "frontends/gnss/origin_selector.hpp"

#include <algorithm>
#include <cmath>

namespace fieldslam::frontends::gnss {

OriginSelector::OriginSelector(int min_fixes, double max_speed_mps)
    : min_fixes_(std::max(1, min_fixes)), max_speed_mps_(max_speed_mps) {}

bool OriginSelector::Agree(const Held& a, const Held& b) const {
  const double dt = std::abs(static_cast<double>(a.fix.stamp_ns - b.fix.stamp_ns)) * 1e-9;
  const double slack = 3.0 * std::sqrt(a.sigma_m * a.sigma_m + b.sigma_m * b.sigma_m);
  return (a.p - b.p).norm() <= max_speed_mps_ * dt + slack;
}

std::optional<OriginSelector::Choice> OriginSelector::Add(const core::GnssFix& fix, double sigma_m,
                                                          std::vector<core::GnssFix>* dropped) {
  const core::Geodetic g{fix.latitude_deg, fix.longitude_deg, fix.altitude_m};
  if (!provisional_) provisional_.emplace(g);
  held_.push_back({fix, provisional_->ToEnu(g), sigma_m});
  if (held_.size() > 4 * static_cast<std::size_t>(min_fixes_)) {
    dropped->push_back(held_.front().fix);
    held_.erase(held_.begin());
  }
  // The held fix agreeing with the most others, if enough.
  std::size_t best = held_.size(), best_count = 0;
  for (std::size_t i = 0; i < held_.size(); ++i) {
    std::size_t count = 0;
    for (std::size_t j = 0; j < held_.size(); ++j) count += Agree(held_[i], held_[j]) ? 1 : 0;
    if (count > best_count) {
      best = i;
      best_count = count;
    }
  }
  if (best_count < static_cast<std::size_t>(min_fixes_)) return std::nullopt;
  Choice choice;
  for (const Held& h : held_) {
    (Agree(held_[best], h) ? choice.consistent : choice.rejected).push_back(h.fix);
  }
  const core::GnssFix& first = choice.consistent.front();
  choice.origin = core::Geodetic{first.latitude_deg, first.longitude_deg, first.altitude_m};
  held_.clear();
  return choice;
}

}  // namespace fieldslam::frontends::gnss
