// RunCamera: stereo frames (with label and colour images of cam0) rendered in parallel batches,
// PNGs encoded by OpenCV, indexes in order.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "sim/camera_model.hpp"
#include "sim/dataset_files.hpp"
#include "sim/faults.hpp"
#include "sim/imu_model.hpp"
#include "sim/random.hpp"
#include "sim/sensor_runs.hpp"

namespace fieldslam::sim {

namespace {

// Encodes `mat` as PNG and writes it atomically.
void WriteMatPng(const std::string& path, const cv::Mat& mat, int compression) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", mat, bytes, {cv::IMWRITE_PNG_COMPRESSION, compression})) {
    core::ErrorLocation loc;
    loc.file = path;
    throw core::Error(core::ErrorKind::kIo, loc, "PNG encoding failed");
  }
  core::AtomicFileWriter w(path, true);
  w.stream().write(reinterpret_cast<const char*>(bytes.data()),
                   static_cast<std::streamsize>(bytes.size()));
  w.Commit();
}

void WritePng(const std::string& path, const core::ImageU8& image, int compression) {
  WriteMatPng(
      path,
      cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data())),
      compression);
}

/// Writes an RGB image as an 8-bit 3-channel PNG (converted to OpenCV's BGR order, so viewers
/// show the right colours).
void WriteColorPng(const std::string& path, const core::ColorImage& image, int compression) {
  std::vector<std::uint8_t> bgr(image.rgb.size());
  for (std::size_t i = 0; i + 2 < bgr.size(); i += 3) {
    bgr[i] = image.rgb[i + 2];
    bgr[i + 1] = image.rgb[i + 1];
    bgr[i + 2] = image.rgb[i];
  }
  WriteMatPng(path, cv::Mat(image.height, image.width, CV_8UC3, bgr.data()), compression);
}

std::string CameraYaml(const CameraOptions& o, const core::SE3& T_body_cam, const char* what) {
  return std::string("# fieldslam simulate: ") + what + "\nsensor_type: camera\n" +
         TbsYaml(T_body_cam) + "rate_hz: " + Num(o.rate_hz) + "\nresolution: [" +
         std::to_string(o.width) + ", " + std::to_string(o.height) +
         "]\ncamera_model: pinhole\nintrinsics: [" + Num(o.fx) + ", " + Num(o.fy) + ", " +
         Num(o.cx) + ", " + Num(o.cy) +
         "]\ndistortion_model: radial-tangential\ndistortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n";
}

}  // namespace

void RunCamera(const std::string& dir, const SimOptions& options, const Scene& scene,
               const Trajectory& trajectory, const GenerateHooks& hooks, DatasetSummary* summary) {
  const CameraOptions& o = options.camera;
  const CameraModel model(o);
  const core::SE3 T_body_cam0 = PoseFromXyzRpyDeg(o.T_body_sensor, "sim.camera.T_body_sensor");
  const core::SE3 T_cam0_cam1(Eigen::Quaterniond::Identity(), Eigen::Vector3d(o.baseline_m, 0, 0));
  const core::SE3 T_body_cam1 = T_body_cam0 * T_cam0_cam1;
  const auto n =
      static_cast<std::int64_t>(std::floor(trajectory.duration() * o.rate_hz + 1e-9)) + 1;
  std::vector<std::pair<std::int64_t, std::string>> index(static_cast<std::size_t>(n));
  const std::string mav = dir + "/mav0/";
  constexpr std::int64_t kBatch = 8;
  if (hooks.progress) hooks.progress("camera", 0, static_cast<std::uint64_t>(n));
  for (std::int64_t b0 = 0; b0 < n; b0 += kBatch) {
    const std::int64_t b1 = std::min(n, b0 + kBatch);
    tbb::parallel_for(b0, b1, [&](std::int64_t k) {
      if (InOutage(options.faults, "camera", static_cast<double>(k) / o.rate_hz)) return;
      const core::Timestamp stamp = SampleStamp(options.start_time_ns, k, o.rate_hz);
      const core::SE3 T_world_body = trajectory.Pose(static_cast<double>(k) / o.rate_hz);
      const std::string name = std::to_string(stamp) + ".png";
      const auto frame = static_cast<std::uint64_t>(k);
      core::ImageU8 gray, labels;
      core::ColorImage color;
      model.Render(*scene.world, T_world_body * T_body_cam0,
                   StreamSeed(NoiseSeed(options), 500, frame), &gray,
                   o.write_labels ? &labels : nullptr, o.write_color ? &color : nullptr,
                   StreamSeed(NoiseSeed(options), 502, frame));
      WritePng(mav + "cam0/data/" + name, gray, o.png_compression);
      if (o.write_labels) {
        CorruptLabels(o.label_noise_fraction, StreamSeed(NoiseSeed(options), 503, frame), &labels);
        WritePng(mav + "label0/data/" + name, labels, o.png_compression);
      }
      if (o.write_color) WriteColorPng(mav + "color0/data/" + name, color, o.png_compression);
      model.Render(*scene.world, T_world_body * T_body_cam1,
                   StreamSeed(NoiseSeed(options), 501, frame), &gray, nullptr);
      WritePng(mav + "cam1/data/" + name, gray, o.png_compression);
      index[static_cast<std::size_t>(k)] = {stamp, name};
    });
    if (hooks.progress)
      hooks.progress("camera", static_cast<std::uint64_t>(b1), static_cast<std::uint64_t>(n));
  }
  DropOutageRows(&index);
  WriteFileIndex(mav + "cam0/data.csv", index);
  WriteFileIndex(mav + "cam1/data.csv", index);
  core::WriteFileAtomically(mav + "cam0/sensor.yaml", CameraYaml(o, T_body_cam0, "left camera"));
  core::WriteFileAtomically(mav + "cam1/sensor.yaml", CameraYaml(o, T_body_cam1, "right camera"));
  if (o.write_labels) {
    WriteFileIndex(mav + "label0/data.csv", index);
    core::WriteFileAtomically(
        mav + "label0/sensor.yaml",
        CameraYaml(o, T_body_cam0, "class labels of cam0 (ids in ground_truth/classes.csv)") +
            "label_image: true\n");
  }
  if (o.write_color) {
    WriteFileIndex(mav + "color0/data.csv", index);
    core::WriteFileAtomically(
        mav + "color0/sensor.yaml",
        CameraYaml(o, T_body_cam0, "colour images of cam0 (same pose and pixels, RGB PNG)") +
            "color_image: true\n");
  }
  summary->camera_frames = index.size();
}

}  // namespace fieldslam::sim
