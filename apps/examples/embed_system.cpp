// fieldslam as the localization backend of your own program (README, "Embedding"): build a
// System from an experiment config, push a recorded dataset's measurements as a driver would,
// and print the state at IMU rate. Builds against the installed package
// (apps/examples/installed/CMakeLists.txt: find_package(fieldslam CONFIG), fieldslam::api).
//
//   embed_system CONFIG.yaml DATASET_DIR
#include <cstdio>
#include <variant>

#include "api/system.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  namespace fs = fieldslam;
  if (argc != 3) return std::fprintf(stderr, "usage: %s CONFIG.yaml DATASET_DIR\n", argv[0]), 2;
  try {
    fs::api::Recording recording(argv[2], argv[1]);
    fs::api::SystemOptions options;
    options.config = argv[1];
    options.calibration = recording.calibration();
    fs::api::System system(options);
    while (auto m = recording.Next()) {
      system.Push(*m);  // your sensor drivers call this, from any thread
      if (!std::holds_alternative<fs::core::ImuSample>(*m)) continue;
      const fs::api::LatestState s = system.Latest();  // your controller reads this
      const Eigen::Vector3d& p = s.state.T_world_body.translation;
      std::printf("%.3f %s %.3f %.3f %.3f\n", static_cast<double>(s.state.stamp_ns) * 1e-9,
                  fs::api::ToString(s.status), p.x(), p.y(), p.z());
    }
    system.Finish();
  } catch (const fs::core::Error& e) {
    return std::fprintf(stderr, "error: %s\n", e.what()), 1;
  }
  return 0;
}
