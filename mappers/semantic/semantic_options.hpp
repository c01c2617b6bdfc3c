#pragma once
/// Options of the semantic mapper (`semantic:` section): where the labels come from, how the
/// LiDAR points meet the image, how a voxel fuses its observations and what is exported.

#include <string>
#include <vector>

#include "core/config.hpp"

namespace fieldslam::mappers::semantic {

/// The built-in classical labeler (no trained model): excess green on colour images plus the
/// point's height above a local ground estimate.
struct ClassicalOptions {
  double exg_threshold = 0.06;        ///< Vegetation: (2G - R - B) / (R + G + B) above this.
  double ground_cell_m = 1.0;         ///< Cell of the local ground estimate (lowest points), m.
  double ground_max_height_m = 0.25;  ///< Non-green points this close to the ground: ground, m.
  double fuel_max_height_m = 1.2;     ///< Green points lower than this above ground: fuel, m.
  double trunk_cell_m = 0.3;          ///< Column of points tested for a vertical stem, m.
  double trunk_min_extent_m = 1.0;    ///< A stem column spans at least this vertically, m.
  double max_confidence = 0.9;        ///< Confidence of the clearest pixels (far from the cut).

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("exg_threshold", exg_threshold,
            Spec("",
                 "a pixel is vegetation when its normalized excess green (2G-R-B)/(R+G+B) "
                 "exceeds this")
                .Range(-1.0, 1.0));
    v.Field("ground_cell_m", ground_cell_m,
            Spec("m",
                 "cell of the local ground estimate (the lowest points of the keyframe's "
                 "scan, gravity-aligned)")
                .Min(0.1));
    v.Field("ground_max_height_m", ground_max_height_m,
            Spec("m", "points not green and this close above the ground are ground").Min(0.0));
    v.Field("fuel_max_height_m", fuel_max_height_m,
            Spec("m",
                 "green points lower than this above the ground are fuel (low "
                 "vegetation); higher ones are canopy")
                .Min(0.0));
    v.Field("trunk_cell_m", trunk_cell_m,
            Spec("m",
                 "horizontal cell in which non-green points above the ground are tested "
                 "for a vertical stem")
                .Min(0.05));
    v.Field("trunk_min_extent_m", trunk_min_extent_m,
            Spec("m", "a cell's non-green points spanning this much height are a trunk").Min(0.0));
    v.Field("max_confidence", max_confidence,
            Spec("",
                 "confidence of a label whose pixel is far from the vegetation cut (the "
                 "confidence falls to 0.5 at the cut)")
                .Range(0.5, 1.0));
  }
};

/// `semantic:` section.
struct SemanticOptions {
  std::string source = "labels";    ///< "labels" (label images) or "classical" (colour images).
  std::string camera;               ///< Camera whose calibration is used ("" = label0/color0).
  std::string classes_file;         ///< CSV id,name[,r,g,b] ("" = the simulator's table).
  std::string fusion = "bayesian";  ///< "bayesian" or "max_confidence".
  double voxel_size_m = 0.05;       ///< Voxel edge of the semantic map, m.
  double label_accuracy = 0.8;      ///< P(label right) when confusion_matrix is empty.
  std::vector<double> confusion_matrix;  ///< Row-major n x n P(observed | true), or empty.
  double probability_floor = 1e-3;       ///< Class probabilities clamped to [floor, 1 - floor].
  double min_range_m = 0.5;              ///< Points closer to the camera are not labeled, m.
  double max_range_m = 30.0;             ///< Points farther from the camera are not labeled, m.
  double max_image_offset_s = 0.05;      ///< An image is paired with a scan this close in time, s.
  int occlusion_cell_px = 8;             ///< Depth-test cell of the projected points, pixels.
  double occlusion_margin_m = 0.1;       ///< Behind the nearest point around by more: hidden, m.
  double occlusion_margin_rel = 0.03;    ///< ... plus this fraction of the depth.
  int image_buffer = 32;                 ///< Images waiting for their scan at most.
  std::vector<std::string> fuel_classes = {"fuel"};  ///< Classes counted as fuel.
  double density_cell_m = 0.5;                       ///< Cell of the fuel density grid, m.
  bool write_ply = true;                             ///< Write semantic_voxels.ply.
  ClassicalOptions classical;                        ///< The classical labeler.

  void Visit(core::ConfigVisitor& v);
};

}  // namespace fieldslam::mappers::semantic
