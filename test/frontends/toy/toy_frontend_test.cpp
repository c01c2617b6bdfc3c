// A frontend outside the built-in tree joins by its folder and one registration line: the
// root config takes its section from the registry (a strict check accepts it, and rejects it
// without the registration), and the estimator runs it by the name a YAML config gives.
#include "test/frontends/toy/toy_frontend.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "apps/app_config.hpp"
#include "backends/estimator.hpp"
#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "frontends/builtin_frontends.hpp"
#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"
#include "mappers/mapper_registry.hpp"
#include "test/support/files.hpp"
#include "test/support/flight_cache.hpp"

namespace fieldslam {
namespace {

frontends::FrontendRegistry WithToy() {
  frontends::FrontendRegistry r = frontends::DefaultFrontendRegistry();
  r.Register(test::toy::Module());  // the one line
  return r;
}

/// 60 s of the small canal, GNSS only, without outliers or dropouts (the toy has no gate).
const std::string& Flight() {
  static const std::string dir = test::CachedFlight("sim_canal_small.yaml", [](sim::SimOptions& o) {
    o.duration_s = 60.0;
    o.lidar.enabled = false;
    o.camera.enabled = false;
    o.gnss.outlier_probability = 0.0;
    o.gnss.dropout_rate_per_min = 0.0;
  });
  return dir;
}

std::string WriteConfig() {
  const std::string path =
      (std::filesystem::current_path() / ("toy_" + std::to_string(::getpid()) + ".yaml")).string();
  test::RemoveAtExit(path);
  // Fixes come at 5 Hz; without a motion model the policy accepts a proposal by its age.
  std::ofstream(path) << "estimator:\n  frontends: [toy_fix_delta]\n"
                         "  keyframe_max_interval_s: 0.3\n"
                         "toy_fix_delta:\n  sigma_m: 0.4\n  keyframe_every_n_fixes: 2\n";
  return path;
}

TEST(ToyFrontend, TheRootConfigTakesItsSectionFromTheRegistry) {
  const std::string config = WriteConfig();
  apps::AppConfig with_toy(WithToy(), mappers::DefaultMapperRegistry());
  EXPECT_NO_THROW(core::LoadYamlFile(config, {}, core::VisitOf(with_toy)));
  EXPECT_DOUBLE_EQ(
      with_toy.frontend_sections.Get<test::toy::FixDeltaOptions>("toy_fix_delta").sigma_m, 0.4);
  apps::AppConfig built_in;
  try {
    core::LoadYamlFile(config, {}, core::VisitOf(built_in));
    ADD_FAILURE() << "the built-in root accepted the toy's section";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("toy_fix_delta"), std::string::npos) << e.what();
  }
}

TEST(ToyFrontend, TheEstimatorRunsItByNameFromAYamlConfig) {
  const std::string config = WriteConfig();
  const std::string dataset = Flight();
  const frontends::FrontendRegistry registry = WithToy();
  const auto eo = core::LoadConfigSection<backends::EstimatorOptions>(config, "estimator");
  const auto wo = core::LoadConfigSection<backends::WindowOptions>(config, "backend");
  frontends::FrontendSetup setup;
  setup.load_section = core::FileSectionLoader(config, {}, registry.Sections());
  setup.calibration = io::InspectDataset(dataset, {}).calibration;
  setup.window_size = wo.window_size;
  backends::Estimator estimator(eo, wo, registry.CreateAll(eo.frontends, setup));
  auto source = io::OpenDataset(dataset, {});
  while (auto m = source->Next()) estimator.Feed(*m);
  estimator.Finish();

  const core::Counters toy = estimator.Diagnostics().at("toy_fix_delta");
  const double fixes = toy.at("fixes");
  EXPECT_GT(fixes, 200.0);
  // keyframe_every_n_fixes: 2 came from the YAML: half the fixes are keyframes.
  EXPECT_NEAR(static_cast<double>(estimator.Keyframes().size()), fixes / 2.0, 3.0);
  EXPECT_GE(toy.at("relative_poses"), static_cast<double>(estimator.Keyframes().size()) - 2.0);

  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  const auto ape = eval::Evaluate(io::ReadTum(dataset + "/groundtruth.tum"),
                                  io::FromTrajectory(estimator.Trajectory(), "toy"), o);
  // Fixes of 0.3 m horizontal / 0.6 m vertical 1-sigma, differenced without drift.
  EXPECT_LT(ape.stats.rmse, 1.0) << "APE RMSE " << ape.stats.rmse << " m";
  EXPECT_GT(ape.stats.rmse, 0.05) << "better than its fixes: not the toy's estimate";
}

}  // namespace
}  // namespace fieldslam
