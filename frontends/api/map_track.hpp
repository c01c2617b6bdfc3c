#pragma once
/// What every frontend that localizes on a saved map (estimator.mode: localize) keeps the same
/// way (the LiDAR's scans, the stereo keyframes' features): the start before the first keyframe
/// (from a given pose, a GNSS fix in the map's georeference, or a search over the whole map),
/// the poor fits in a row that make it lost, and a whole-map search's answer held until the
/// next keyframe, tracked from it by the odometry, fits too (a look-alike place in a
/// repetitive scene is not handed to the graph). The fits are the frontend's own (`Fit` has
/// T_world_body, information and good); its registration and its messages' details stay there.

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "core/counters.hpp"
#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "core/graph_constraints.hpp"
#include "core/map_data.hpp"
#include "core/measurements.hpp"
#include "frontends/api/frontend.hpp"

namespace fieldslam::frontends {

/// Throws core::Error kInput naming the map file.
[[noreturn]] inline void MapError(const core::LocalizationMap& map, const std::string& message) {
  core::ErrorLocation at;
  at.file = map.name;
  throw core::Error(core::ErrorKind::kInput, at, message);
}

/// The map's section `name`; MapError "no 'name' section: <why>" when it has none.
inline const std::string& MapSectionOf(const core::LocalizationMap& map, const std::string& name,
                                       const std::string& why) {
  const auto section = map.sections.find(name);
  if (section == map.sections.end()) MapError(map, "no '" + name + "' section: " + why);
  return section->second;
}

/// The keyframes' poses must be rigid transforms (MapError otherwise).
inline void CheckMapPoses(const core::LocalizationMap& map) {
  for (const core::MapKeyframePose& k : map.keyframes) {
    const Eigen::Quaterniond& q = k.T_world_body.rotation;
    if (!k.T_world_body.translation.allFinite() || !q.coeffs().allFinite() ||
        std::abs(q.norm() - 1.0) > 1e-6)
      MapError(map, "section 'keyframes': the keyframe at t=" + core::FormatSeconds(k.stamp_ns) +
                        " s has no valid pose");
  }
}

/// The localization state of one frontend (see the file comment).
template <class Fit>
class MapTrack {
 public:
  /// A fit at a stamp.
  struct Found {
    core::Timestamp stamp_ns = 0;
    Fit fit;
  };
  /// A start search's guesses and where they came from (for the log).
  struct StartGuess {
    std::optional<core::SE3> guess;  ///< nullopt: search the whole map.
    std::string from;
  };

  /// `who` prefixes the log lines ("lidar"), `frame` names a measurement ("scan").
  MapTrack(std::string who, std::string frame) : who_(std::move(who)), frame_(std::move(frame)) {}

  /// Keeps the map's georeference, for GNSS fixes.
  void SetGeoreference(const core::LocalizationMap& map) {
    if (!map.geo_origin || !map.T_geo_world) return;
    geo_origin_ = map.geo_origin;
    T_geo_world_ = map.T_geo_world;
  }
  /// The fix in the map's world, when the map is georeferenced.
  void ConsumeFix(const core::GnssFix& fix) {
    if (!geo_origin_ || fix.status == core::GnssFix::Status::kNoFix) return;
    Eigen::Vector3d p_geo = fix.local_position_m;
    if (!fix.local)
      p_geo = core::LocalEnuFrame(*geo_origin_)
                  .ToEnu({fix.latitude_deg, fix.longitude_deg, fix.altitude_m});
    const Eigen::Vector3d p_world = T_geo_world_->Inverse() * p_geo;
    if (p_world.allFinite()) fix_world_ = p_world;
  }

  /// True once a second of data passed since the last start or whole-map search (they take a
  /// while), which `stamp` then becomes.
  bool SearchDue(core::Timestamp stamp) {
    if (last_search_ && stamp - *last_search_ < core::FromSeconds(1.0)) return false;
    last_search_ = stamp;
    return true;
  }
  /// Where to look for the start: the given pose, else the fix's horizontal position with
  /// `nearest(fix)`'s height and orientation, else the whole map (`whole_map` names it); a
  /// given pose or fix that found nothing kGuessedAttempts times gives way to the whole map.
  template <class Nearest>
  StartGuess StartGuessOf(const std::optional<core::SE3>& given, const std::string& given_key,
                          const Nearest& nearest, const std::string& whole_map) const {
    if (given && start_failures_ < kGuessedAttempts)
      return {given, "the given pose (" + given_key + ")"};
    if (fix_world_ && start_failures_ < kGuessedAttempts) {
      // A fix's height is its worst coordinate: the map keyframe's.
      core::SE3 g = nearest(*fix_world_);
      g.translation.head<2>() = fix_world_->head<2>();
      return {g, "the GNSS fix"};
    }
    return {std::nullopt, whole_map};
  }
  /// Records a start search's fit; true when it found the start. `what` describes the fit.
  bool NoteStart(core::Timestamp stamp, const Fit& fit, const std::string& from,
                 const std::string& what, EstimatorContext& ctx, core::Counters& counts) {
    counts.Add("map_start_attempts");
    if (!fit.good) {
      ++start_failures_;
      counts.Add("map_start_failures");
      if (start_failures_ == 1 || start_failures_ == kGuessedAttempts)
        ctx.log().Warn(who_ + ": " + frame_ + " at t=" + core::FormatSeconds(stamp) +
                       " s not found in the map from " + from + " (" + what + ")" +
                       (start_failures_ == 1 ? "; trying again on the next " + frame_ + "s"
                                             : "; from now on by the search over the whole map"));
      return false;
    }
    start_ = Found{stamp, fit};
    start_carried_ = fit.T_world_body;
    ctx.log().Info(who_ + ": found in the map at t=" + core::FormatSeconds(stamp) + " s from " +
                   from + " (" + what + ")");
    return true;
  }
  /// The start moved along by the odometry to the newest frame.
  void CarryStart(const core::SE3& T_world_body) { start_carried_ = T_world_body; }
  const std::optional<Found>& start() const { return start_; }
  /// Frontend::MapStartPose: the first keyframe starts there (the map pose handed at it
  /// holds it).
  std::optional<StartPose> StartPoseOf() const {
    if (!start_) return std::nullopt;
    return StartPose{start_carried_.value_or(start_->fit.T_world_body), 1.0, core::DegToRad(5.0)};
  }

  /// Guess with the motion `motion_of(frame at previous, frame at stamp)` between two of the
  /// frontend's `frames` (a map by stamp), when both are there.
  template <class Frames, class MotionOf>
  std::optional<core::SE3> GuessFrom(const Frames& frames, std::optional<core::Timestamp> previous,
                                     core::Timestamp stamp, const MotionOf& motion_of,
                                     EstimatorContext& ctx) const {
    const auto a = previous ? frames.find(*previous) : frames.end();
    const auto b = frames.find(stamp);
    std::optional<core::SE3> motion;
    if (a != frames.end() && b != frames.end()) motion = motion_of(a->second, b->second);
    return Guess(previous, stamp, motion, ctx);
  }
  /// The keyframe's predicted pose: `motion` (the odometry from `previous`) applied to a
  /// held relocalization at `previous` or the estimate there, else the estimate at `stamp`.
  std::optional<core::SE3> Guess(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                 const std::optional<core::SE3>& motion,
                                 EstimatorContext& ctx) const {
    if (previous && motion) {
      if (relocalized_ && relocalized_->stamp_ns == *previous)
        return relocalized_->fit.T_world_body * *motion;
      if (const auto s = ctx.PredictState(*previous)) return s->T_world_body * *motion;
    }
    if (const auto s = ctx.PredictState(stamp)) return s->T_world_body;
    return std::nullopt;
  }
  /// One keyframe's fit: the start's at the first keyframe; else, lost with no relocalization
  /// held, `search()` over the whole map (once a second; *searched is then set); else
  /// `track(guess)`. nullopt without a guess.
  template <class TrackFn, class SearchFn>
  std::optional<Fit> FitKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                 const std::optional<core::SE3>& guess, core::Counters& counts,
                                 const TrackFn& track, const SearchFn& search, bool* searched) {
    *searched = false;
    if (!previous && start_ && start_->stamp_ns == stamp) return start_->fit;
    if (!guess) return std::nullopt;
    if (lost_ && !relocalized_ && SearchDue(stamp)) {
      counts.Add("map_global_searches");
      *searched = true;
      return search();
    }
    return track(*guess);
  }

  /// Judges a keyframe's fit (`searched`: from the whole-map search): a good one goes to the
  /// graph as a core::MapPoseConstraint from `source` (a search's only once confirmed); poor
  /// ones in a row make the track lost; the fit's figures go to `counts` (NoteFit). `what`
  /// describes the fit.
  void Judge(core::Timestamp stamp, const Fit& fit, bool searched, int lost_after_poor_fits,
             const std::string& what, const std::string& source, EstimatorContext& ctx,
             core::Counters& counts) {
    counts.Add("map_registrations");
    const bool confirming = relocalized_.has_value();
    relocalized_.reset();
    if (fit.good && searched) {
      relocalized_ = Found{stamp, fit};
      NoteFit(fit, counts);
      return;
    }
    if (!fit.good) {
      counts.Add("map_poor_fits");
      if (++poor_fits_ >= lost_after_poor_fits && !lost_) {
        lost_ = true;
        counts.Add("map_tracks_lost");
        ctx.log().Warn(who_ + ": lost in the map at t=" + core::FormatSeconds(stamp) + " s after " +
                       std::to_string(poor_fits_) + " poor fits (" + what +
                       "); searching the whole map");
      }
      NoteFit(fit, counts);
      return;
    }
    if (lost_ && confirming) {
      counts.Add("map_relocalized");
      ctx.log().Info(who_ + ": relocalized in the map at t=" + core::FormatSeconds(stamp) + " s (" +
                     what + ")");
    }
    lost_ = false;
    poor_fits_ = 0;
    NoteFit(fit, counts);
    core::MapPoseConstraint c;
    c.stamp_ns = stamp;
    c.T_world_body = fit.T_world_body;
    c.information = fit.information;
    c.source = source;
    if (!c.information.isZero(0.0)) ctx.Add(c);
  }
  bool lost() const { return lost_; }
  /// The newest fit's figures (`Fit` has inlier_ratio and weakest_sigma) and the track's state
  /// in `counts`, for diagnostics.json and api::MapQuality.
  void NoteFit(const Fit& fit, core::Counters& counts) const {
    counts.Set("map_inlier_ratio", fit.inlier_ratio);
    // Finite for diagnostics.json: 1e9 stands for a direction the map does not constrain.
    counts.Set("map_weakest_sigma", std::min(fit.weakest_sigma, 1e9));
    counts.Set("map_fit_good", fit.good ? 1.0 : 0.0);
    counts.Set("map_lost", lost_ ? 1.0 : 0.0);
  }

 private:
  static constexpr int kGuessedAttempts = 5;
  std::string who_, frame_;
  std::optional<core::Geodetic> geo_origin_;
  std::optional<core::SE3> T_geo_world_;
  std::optional<Eigen::Vector3d> fix_world_;  // the newest fix in the map's world
  std::optional<Found> start_;
  std::optional<core::SE3> start_carried_;
  std::optional<core::Timestamp> last_search_;  // the last start or whole-map search
  std::optional<Found> relocalized_;            // a search's fit awaiting the next keyframe's
  int start_failures_ = 0;
  int poor_fits_ = 0;
  bool lost_ = false;
};

}  // namespace fieldslam::frontends
