#pragma once
/// Options of the GNSS frontend (`gnss:` section of a config).

#include <string>
#include <vector>

#include "core/config.hpp"

namespace fieldslam::frontends::gnss {

/// Weighting, gating, alignment and clock of GNSS fixes.
struct GnssOptions {
  double default_horizontal_sigma_m = 1.0;  ///< 1-sigma used when a fix reports none, m.
  double default_vertical_sigma_m = 2.0;    ///< 1-sigma used when a fix reports none, m.
  double accuracy_scale = 1.0;              ///< Factor on the reported accuracies.
  double min_sigma_m = 0.01;                ///< Reported accuracies are floored here, m.
  double max_accuracy_m = 50.0;             ///< Fixes reporting worse accuracy are rejected, m.
  std::vector<double> lever_arm_m = {0.0, 0.0, 0.0};  ///< Antenna in the body frame, m.
  std::string alignment = "auto";        ///< World-to-geo alignment: auto, none, yaw or full.
  double alignment_min_travel_m = 20.0;  ///< Spread of fixes needed before aligning, m.
  int alignment_min_fixes = 5;           ///< Fixes needed before aligning.
  double alignment_max_rms_m = 5.0;      ///< A worse initial fit waits for more fixes, m.
  double time_offset_s = 0.0;            ///< Sensor time of a fix = stamp + offset, s.
  bool estimate_time_offset = false;     ///< Refine the offset in the graph.
  bool estimate_scale = false;           ///< Estimate the geo-frame's scale (projected logs).
  double scale_sigma = 0.01;             ///< 1 sigma of the scale's prior at 1.
  double time_offset_search_s = 0.0;  ///< Grid-search +-this around time_offset_s at alignment, s.
  double gate_chi2 = 16.27;           ///< Chi-square gate on the innovation (3 dof, 99.9 %).
  double gate_prediction_sigma_m = 1.0;  ///< Prediction uncertainty right after a fix, m.
  double gate_sigma_growth_mps = 0.5;    ///< Growth of that uncertainty per second without fixes.
  double gate_drift_fraction = 0.05;     ///< Growth of that uncertainty per metre travelled.
  int reacquire_after_rejections = 5;    ///< Consistent rejected fixes in a row that re-acquire.
  double reacquire_innovation_rate_mps = 5.0;  ///< How fast the tracked innovation may move, m/s.
  int origin_min_fixes = 5;                    ///< Agreeing early fixes that choose the origin.
  double max_speed_mps = 100.0;                ///< Fixes implying a faster jump are rejected, m/s.

  void Visit(core::ConfigVisitor& v) {
    v.Field("default_horizontal_sigma_m", default_horizontal_sigma_m,
            core::Spec("m", "horizontal 1-sigma of fixes that report no accuracy").Min(1e-3));
    v.Field("default_vertical_sigma_m", default_vertical_sigma_m,
            core::Spec("m", "vertical 1-sigma of fixes that report no accuracy").Min(1e-3));
    v.Field("accuracy_scale", accuracy_scale,
            core::Spec("", "factor applied to the receiver-reported accuracies").Min(1e-3));
    v.Field("min_sigma_m", min_sigma_m,
            core::Spec("m", "floor of the reported accuracies (optimistic receivers)").Min(1e-4));
    v.Field("max_accuracy_m", max_accuracy_m,
            core::Spec("m", "fixes reporting a worse (or absurd) accuracy are rejected").Min(0.0));
    v.Field("lever_arm_m", lever_arm_m, core::Spec("m", "antenna position in the body frame"));
    v.Field("alignment", alignment,
            core::Spec("",
                       "world-to-geo alignment: none (world = ENU), yaw (gravity-aligned "
                       "world), full (any rotation), auto (yaw with an IMU, else full)")
                .Choices({"auto", "none", "yaw", "full"}));
    v.Field("alignment_min_travel_m", alignment_min_travel_m,
            core::Spec("m", "horizontal spread of buffered fixes needed to align").Min(0.0));
    v.Field("alignment_min_fixes", alignment_min_fixes,
            core::Spec("", "buffered fixes needed to align").Min(3));
    v.Field("alignment_max_rms_m", alignment_max_rms_m,
            core::Spec("m", "an initial alignment fitting worse waits for more fixes").Min(0.0));
    v.Field("estimate_scale", estimate_scale,
            core::Spec("",
                       "estimate the geo-frame's scale k (p_geo = T_geo_world k p_world) in the "
                       "graph: positions already projected to a map grid (UTM, Mercator) measure "
                       "ground distances times the projection's scale factor"));
    v.Field("scale_sigma", scale_sigma,
            core::Spec("", "1 sigma of the scale's prior at 1 (gnss.estimate_scale)").Min(1e-6));
    v.Field("time_offset_s", time_offset_s,
            core::Spec("s", "GNSS-to-sensor clock offset: sensor time = fix stamp + offset"));
    v.Field("estimate_time_offset", estimate_time_offset,
            core::Spec("", "estimate the clock offset in the graph (needs motion)"));
    v.Field("time_offset_search_s", time_offset_search_s,
            core::Spec("s", "grid-search the offset within +-this when aligning (0: off)")
                .Range(0.0, 10.0));
    v.Field("gate_chi2", gate_chi2,
            core::Spec("", "chi-square gate of the innovation (3 dof; 16.27 = 99.9 %)").Min(0.0));
    v.Field("gate_prediction_sigma_m", gate_prediction_sigma_m,
            core::Spec("m", "prediction uncertainty added to the fix's in the gate").Min(0.0));
    v.Field("gate_sigma_growth_mps", gate_sigma_growth_mps,
            core::Spec("m/s", "growth of the prediction uncertainty without fixes").Min(0.0));
    v.Field("gate_drift_fraction", gate_drift_fraction,
            core::Spec("",
                       "growth of the prediction uncertainty per metre travelled since the "
                       "last accepted fix (the odometry's drift; 0.05 = 5 %)")
                .Range(0.0, 1.0));
    v.Field("reacquire_after_rejections", reacquire_after_rejections,
            core::Spec("", "mutually consistent rejected fixes in a row that re-acquire").Min(1));
    v.Field("reacquire_innovation_rate_mps", reacquire_innovation_rate_mps,
            core::Spec("m/s",
                       "after a re-acquisition a fix is gated against the previous accepted "
                       "fix's innovation, which may move this fast (the estimate catching up)")
                .Min(0.0));
    v.Field("origin_min_fixes", origin_min_fixes,
            core::Spec("",
                       "agreeing early fixes that choose the ENU origin (the earliest of "
                       "them); fixes disagreeing with the set are rejected")
                .Min(1));
    v.Field(
        "max_speed_mps", max_speed_mps,
        core::Spec("m/s", "a fix implying a faster jump from the previous is rejected").Min(0.0));
  }
};

}  // namespace fieldslam::frontends::gnss
