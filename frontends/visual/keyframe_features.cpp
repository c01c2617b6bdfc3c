#include "frontends/visual/keyframe_features.hpp"

#include <cstdint>
#include <cstring>
#include <limits>

#include "core/byte_codec.hpp"
#include "frontends/visual/landmark_map.hpp"
#include "frontends/visual/orb_extractor.hpp"

namespace fieldslam::frontends::visual {
namespace {

constexpr std::size_t kFeatureBytes = 4 * 8 + 3 * 4 + 2 * 4 + 4 + 4;

}  // namespace

std::string EncodeKeyframeFeatures(const std::vector<KeyframeFeatures>& keyframes) {
  core::ByteWriter w;
  w.Put(static_cast<std::uint64_t>(keyframes.size()));
  for (const auto& [stamp, f] : keyframes) {
    w.Put(static_cast<std::int64_t>(stamp));
    w.Put(static_cast<std::uint32_t>(f.size()));
    for (std::size_t i = 0; i < f.size(); ++i) {
      for (const std::uint64_t d : f.descriptors[i]) w.Put(d);
      for (int k = 0; k < 3; ++k) w.Put(f.points[i][k]);
      for (int k = 0; k < 2; ++k) w.Put(f.pixels[i][k]);
      w.Put(f.u_right[i]);
      w.Put(f.sigma_px[i]);
    }
  }
  return w.Take();
}

std::vector<KeyframeFeatures> DecodeKeyframeFeatures(const std::string& payload,
                                                     const std::string& map_name) {
  core::ByteReader r(payload, map_name + " section 'visual_keyframe_features'");
  const auto n = r.Get<std::uint64_t>("the keyframe count");
  // Each keyframe takes at least 12 bytes: an untrusted count cannot reserve more than that.
  if (n > r.left() / 12)
    r.Fail("declares " + std::to_string(n) + " keyframes in " + std::to_string(r.left()) +
           " bytes");
  std::vector<KeyframeFeatures> out(n);
  for (auto& [stamp, f] : out) {
    stamp = r.Get<std::int64_t>("a keyframe's stamp");
    const auto count = r.Get<std::uint32_t>("a keyframe's feature count");
    if (count > r.left() / kFeatureBytes)
      r.Fail("a keyframe declares " + std::to_string(count) + " features in " +
             std::to_string(r.left()) + " bytes");
    f.descriptors.resize(count);
    f.points.resize(count);
    f.pixels.resize(count);
    f.u_right.resize(count);
    f.sigma_px.resize(count);
    for (std::uint32_t i = 0; i < count; ++i) {
      for (std::uint64_t& d : f.descriptors[i]) d = r.Get<std::uint64_t>("a descriptor");
      for (int k = 0; k < 3; ++k) f.points[i][k] = r.Get<float>("a point");
      for (int k = 0; k < 2; ++k) f.pixels[i][k] = r.Get<float>("a pixel");
      f.u_right[i] = r.Get<float>("a right column");
      f.sigma_px[i] = r.Get<float>("a pixel sigma");
      if (!f.points[i].allFinite() || f.points[i].cwiseAbs().maxCoeff() > 1e7f ||
          !f.pixels[i].allFinite() || !std::isfinite(f.u_right[i]) || !(f.sigma_px[i] > 0.0f) ||
          !std::isfinite(f.sigma_px[i]))
        r.Fail("the keyframe at t=" + core::FormatSeconds(stamp) + " s has a feature whose " +
               "point, pixel or sigma is not finite (or a point not within 1e7 m)");
    }
  }
  if (!r.done()) r.Fail("bytes after the last keyframe");
  return out;
}

void VisitMatchFields(core::ConfigVisitor& v, int& max_hamming, double& ratio,
                      double& max_reprojection_px, int& ransac_iterations) {
  v.Field("max_hamming", max_hamming,
          core::Spec("bits", "largest descriptor distance of a feature match").Range(1, 256));
  v.Field("ratio", ratio,
          core::Spec("", "a match's best distance must be below ratio * the second best")
              .Range(0.1, 1.0));
  v.Field("max_reprojection_px", max_reprojection_px,
          core::Spec("px", "PnP-RANSAC inlier reprojection error").Range(0.1, 50.0));
  v.Field("ransac_iterations", ransac_iterations,
          core::Spec("", "PnP-RANSAC iterations").Range(1, 100000));
}

std::vector<loop::BinaryDescriptor> BinaryDescriptorsOf(const StereoFeatures& features) {
  std::vector<loop::BinaryDescriptor> out(features.size());
  for (std::size_t i = 0; i < features.size(); ++i)
    std::memcpy(out[i].data(), features.descriptors[i].data(), out[i].size());
  return out;
}

std::vector<PoseObservation> MatchToStored(const StereoFeatures& query,
                                           const StereoFeatures& stored,
                                           const RectifiedCamera& camera, int max_hamming,
                                           double ratio) {
  std::vector<PoseObservation> observations;
  observations.reserve(query.size());
  for (std::size_t i = 0; i < query.size(); ++i) {
    int best = std::numeric_limits<int>::max(), second = best;
    std::size_t best_j = 0;
    for (std::size_t j = 0; j < stored.size(); ++j) {
      const int d = Hamming(query.descriptors[i], stored.descriptors[j]);
      if (d < best) {
        second = best;
        best = d;
        best_j = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (best > max_hamming || !(best < ratio * second)) continue;
    PoseObservation o;
    const Eigen::Vector3d p = stored.points[best_j].cast<double>();
    o.p_world = p;
    o.covariance = TriangulationCovariance(
        camera, p, stored.pixels[best_j].x() - stored.u_right[best_j], stored.sigma_px[best_j]);
    o.pixel = query.pixels[i].cast<double>();
    o.u_right = query.u_right[i];
    o.has_right = true;
    o.sigma_px = query.sigma_px[i];
    observations.push_back(o);
  }
  return observations;
}

}  // namespace fieldslam::frontends::visual
