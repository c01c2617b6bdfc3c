#pragma once
/// Keyframes' stereo features as the saved map holds them (section "visual_keyframe_features",
/// written by the visual frontend when mapping, read back to localize on the map), and the
/// descriptor matching both loop closure and map localization verify a keyframe with.
///
/// The section: a u64 keyframe count, then per keyframe its i64 stamp (ns), a u32 feature count
/// and per feature the ORB descriptor (4 u64), the point (3 f32, m, rectified left camera), the
/// left pixel (2 f32), the right column (f32) and the pixel sigma (f32): 60 bytes a feature.

#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "core/time.hpp"
#include "frontends/loop/binary_vocabulary.hpp"
#include "frontends/visual/pose_refiner.hpp"
#include "frontends/visual/stereo_rectifier.hpp"
#include "frontends/visual/visual_types.hpp"

namespace fieldslam::frontends::visual {

/// One keyframe's features, by its stamp.
using KeyframeFeatures = std::pair<core::Timestamp, StereoFeatures>;

/// The section's bytes.
std::string EncodeKeyframeFeatures(const std::vector<KeyframeFeatures>& keyframes);

/// Reads the section; throws core::Error kInput naming `map_name`, the section and the byte
/// when it is truncated, declares more than it holds, or holds a point or pixel that is not
/// finite.
std::vector<KeyframeFeatures> DecodeKeyframeFeatures(const std::string& payload,
                                                     const std::string& map_name);

/// The matching and PnP fields loop closure and map localization share (the same keys in
/// both sections): max_hamming, ratio, max_reprojection_px, ransac_iterations.
void VisitMatchFields(core::ConfigVisitor& v, int& max_hamming, double& ratio,
                      double& max_reprojection_px, int& ransac_iterations);

/// The features' ORB descriptors as the bag of words takes them.
std::vector<loop::BinaryDescriptor> BinaryDescriptorsOf(const StereoFeatures& features);

/// Brute-force Hamming matching of `query` to `stored` with the ratio test (a place seen again
/// has no usable projection prior): one observation of a stored point (its triangulation
/// covariance included) per matched query feature, for EstimatePose.
std::vector<PoseObservation> MatchToStored(const StereoFeatures& query,
                                           const StereoFeatures& stored,
                                           const RectifiedCamera& camera, int max_hamming,
                                           double ratio);

}  // namespace fieldslam::frontends::visual
