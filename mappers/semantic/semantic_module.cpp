#include "mappers/semantic/semantic_mapper.hpp"

namespace fieldslam::mappers::semantic {

void SemanticOptions::Visit(core::ConfigVisitor& v) {
  using core::Spec;
  v.Field("source", source,
          Spec("",
               "label images of the dataset (labels: mav0/label0, one class-id PNG per "
               "frame, needs dataset.labels: true) or the built-in classical labeler on "
               "colour images (classical: mav0/color0, needs dataset.color: true)")
              .Choices({"labels", "classical"}));
  v.Field("camera", camera,
          Spec("",
               "camera whose intrinsics and extrinsics place the points in the images "
               "(empty: label0 or color0, else cam0's calibration)"));
  v.Field("classes_file", classes_file,
          Spec("",
               "class table CSV id,name[,r,g,b] (empty: the simulator's "
               "ground_truth/classes.csv with built-in colours)"));
  v.Field("fusion", fusion,
          Spec("",
               "per voxel: the label of the most confident observation, or a Bayesian "
               "class distribution updated with the confusion matrix")
              .Choices({"bayesian", "max_confidence"}));
  v.Field("voxel_size_m", voxel_size_m,
          Spec("m", "voxel edge of the semantic map").Range(0.01, 10));
  v.Field("label_accuracy", label_accuracy,
          Spec("",
               "probability that a label pixel is right (the confusion matrix when "
               "confusion_matrix is empty: the rest spread evenly; also the confidence "
               "of a label image's pixel)")
              .Range(0.01, 1.0));
  v.Field("confusion_matrix", confusion_matrix,
          Spec("",
               "row-major n x n P(observed | true class), rows normalized (empty: from "
               "label_accuracy)"));
  v.Field("probability_floor", probability_floor,
          Spec("", "class probabilities are clamped to [floor, 1 - floor] after each update")
              .Range(0.0, 0.1));
  v.Field("min_range_m", min_range_m,
          Spec("m", "points nearer the camera are not labeled").Min(0.0));
  v.Field("max_range_m", max_range_m,
          Spec("m", "points farther from the camera are not labeled").Min(0.1));
  v.Field("max_image_offset_s", max_image_offset_s,
          Spec("s",
               "a keyframe's scan is paired with the nearest image within this time "
               "(the sweep motion moves the points to the image's time)")
              .Range(0.0, 1.0));
  v.Field("occlusion_cell_px", occlusion_cell_px,
          Spec("px", "cell of the depth test of the projected points").Range(1, 64));
  v.Field("occlusion_margin_m", occlusion_margin_m,
          Spec("m",
               "a point this far behind the nearest projected point around it is "
               "hidden from the camera")
              .Min(0.0));
  v.Field("occlusion_margin_rel", occlusion_margin_rel,
          Spec("", "... plus this fraction of its depth").Range(0.0, 1.0));
  v.Field("image_buffer", image_buffer,
          Spec("images", "images kept waiting for their keyframe at most").Range(2, 10000));
  v.Field("fuel_classes", fuel_classes,
          Spec("", "classes counted as fuel in the density grid and the fuel figures"));
  v.Field("density_cell_m", density_cell_m,
          Spec("m", "cell of the fuel density grid (fuel voxels per m^2)").Range(0.05, 100));
  v.Field("write_ply", write_ply, Spec("", "write semantic_voxels.ply"));
  v.Section("classical", classical, "the classical labeler (excess green + height)");
}

MapperModule Module() {
  return {"semantic",
          "image labels on LiDAR points fused in a semantic voxel map; fuel density grid",
          {core::SectionSpec::Of<SemanticOptions>(
              "semantic",
              "semantic mapper: label images or the classical labeler projected onto the "
              "keyframes' LiDAR points, fused per voxel (fire-mitigation paper)")},
          [](const MapperSetup& s) {
            SemanticOptions o;
            s.load_section("semantic", core::VisitOf(o));
            return std::make_unique<SemanticMapper>(o, s.calibration, s.logger);
          }};
}

}  // namespace fieldslam::mappers::semantic
