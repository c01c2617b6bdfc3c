#pragma once
/// Named counters of a component for the run summary (accepted, rejected, ...). Writing is
/// explicit (Set, Add); reading a name that was never written throws instead of creating it,
/// so a misspelt counter cannot silently read as zero.

#include <initializer_list>
#include <map>
#include <string>
#include <utility>

namespace fieldslam::core {

class Counters {
 public:
  using Map = std::map<std::string, double, std::less<>>;

  Counters() = default;
  Counters(std::initializer_list<std::pair<const std::string, double>> values) : values_(values) {}

  /// Sets `name` to `value` (creating it).
  void Set(const std::string& name, double value) { values_[name] = value; }
  /// Adds `value` to `name` (creating it at 0).
  void Add(const std::string& name, double value = 1.0) { values_[name] += value; }
  /// The value of `name`; throws core::Error (invalid argument) naming it when absent.
  double at(const std::string& name) const;
  /// True when `name` was written.
  bool Has(const std::string& name) const { return values_.count(name) != 0; }
  /// The value of `name`, or `fallback` when absent.
  double ValueOr(const std::string& name, double fallback) const {
    const auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
  }

  bool empty() const { return values_.empty(); }
  std::size_t size() const { return values_.size(); }
  Map::const_iterator begin() const { return values_.begin(); }
  Map::const_iterator end() const { return values_.end(); }
  bool operator==(const Counters& o) const { return values_ == o.values_; }

 private:
  Map values_;
};

/// Counters per module ("lidar", "gnss", "window", ...).
using ModuleCounters = std::map<std::string, Counters>;

}  // namespace fieldslam::core
