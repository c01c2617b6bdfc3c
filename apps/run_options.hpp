#pragma once
/// Options of `fieldslam run` itself (`run:` section): how its trajectory is evaluated when the
/// dataset has ground truth.

#include "core/config.hpp"

namespace fieldslam::apps {

/// Evaluation of a run against the dataset's ground truth.
struct RunOptions {
  double rpe_delta_m = 10.0;      ///< RPE pair distance, m (shorter paths: consecutive poses).
  double max_time_diff_s = 0.01;  ///< Largest stamp difference of an estimate/reference pair, s.

  void Visit(core::ConfigVisitor& v) {
    v.Field("rpe_delta_m", rpe_delta_m,
            core::Spec("m",
                       "RPE pair distance along the path (paths shorter than twice this "
                       "use consecutive poses)")
                .Min(1e-3));
    v.Field("max_time_diff_s", max_time_diff_s,
            core::Spec("s",
                       "largest |t_ref - t_est| of an associated pose pair (evo "
                       "--t_max_diff)")
                .Min(0.0));
  }
};

}  // namespace fieldslam::apps
