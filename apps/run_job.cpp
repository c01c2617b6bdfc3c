#include "apps/run_job.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "api/saved_map.hpp"
#include "apps/app_config.hpp"
#include "apps/component_names.hpp"
#include "apps/glog_route.hpp"
#include "apps/interrupt.hpp"
#include "apps/output_folder.hpp"
#include "backends/estimator.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "frontends/builtin_frontends.hpp"
#include "frontends/visual/visual_options.hpp"
#include "io/dataset.hpp"
#include "io/manifest.hpp"
#include "mappers/mapper_registry.hpp"

namespace fieldslam::apps {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// User + system CPU time of the process so far (every thread), s.
double ProcessCpuSeconds() {
  struct rusage usage {};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

/// The measurement kind each built-in frontend consumes, and whether the dataset has it.
std::vector<std::pair<std::string, bool>> StreamsOf(const std::vector<std::string>& frontends,
                                                    const io::DatasetInfo& info) {
  const std::map<std::string, std::pair<std::string, bool>> kinds = {
      {"lidar", {"lidar", info.has_lidar}},
      {"visual", {"stereo", info.has_stereo}},
      {"imu", {"imu", info.has_imu}},
      {"gnss", {"gnss", info.has_gnss}},
      {"odometry", {"odometry", info.has_odometry}}};
  std::vector<std::pair<std::string, bool>> out;
  for (const auto& f : frontends) {
    auto it = kinds.find(f);
    if (it != kinds.end()) out.push_back(it->second);
  }
  return out;
}

/// A configured frontend whose sensor the dataset lacks, or whose stream came out empty, runs
/// on nothing: say so (the run goes on with the others).
void WarnAbsentStreams(const RunRecord& r, bool after_stream, core::Logger& log) {
  const auto& frontends = r.config.estimator.frontends;
  const auto streams = StreamsOf(frontends, r.info);
  for (std::size_t i = 0; i < streams.size(); ++i) {
    const auto& [kind, present] = streams[i];
    if (!after_stream && !present) {
      log.Warn("the dataset " + r.info.path + " has no " + kind +
               " stream, but estimator.frontends names a frontend that reads it");
    }
    const auto n = r.measurements.find(kind);
    if (after_stream && present && (n == r.measurements.end() || n->second == 0)) {
      log.Warn("no " + kind +
               " measurement came out of the dataset (empty files, the time window or the "
               "dataset section's switches): its frontend had nothing to read");
    }
  }
}

/// The command as typed (run.log's first line, the manifest).
std::string CommandLine(const RunJob& job) {
  return job.command + " --config " + job.config + " --dataset " + job.dataset + " --out " +
         job.out + (job.sets.empty() ? "" : " --set " + Join(job.sets));
}

/// One measurement to the estimator, or to the mappers: label and colour images are theirs
/// (mappers/semantic), not the estimator's.
void Dispatch(const core::Measurement& m, backends::Estimator& estimator,
              mappers::MapperHost* host) {
  if (std::holds_alternative<std::shared_ptr<const core::LabelImage>>(m) ||
      std::holds_alternative<std::shared_ptr<const core::ColorImage>>(m)) {
    if (host) host->AcceptImage(m);
    return;
  }
  estimator.Feed(m);
}

/// Says so when the dataset's label or colour images reach no mapper.
void WarnUnusedImages(const RunRecord& r, const mappers::MapperHost* host, core::Logger& log) {
  std::size_t images = 0;
  for (const char* kind : {"label", "color"})
    if (const auto it = r.measurements.find(kind); it != r.measurements.end()) images += it->second;
  if (images > 0 && (host == nullptr || !host->wants_images()))
    log.Warn(std::to_string(images) +
             " label/colour images read but no mapper takes them (mapping.mappers: semantic); "
             "dataset.labels / dataset.color: false skips reading them");
}

/// Streams the dataset through the estimator, timing the reading and the estimating.
void Estimate(const RunJob& job, RunRecord& r, backends::Estimator& estimator,
              mappers::MapperHost* host, RunLayers& layers, const core::LoggerPtr& log,
              Console& console) {
  const auto start = Clock::now();
  std::optional<MapperThread> mapper_thread;
  if (host) mapper_thread.emplace(host);
  const double cpu_start = ProcessCpuSeconds();
  auto source = io::OpenDataset(job.dataset, r.config.dataset, log);
  std::vector<core::Timestamp> stereo, lidar;
  std::map<std::string, backends::ModuleTiming> reading;
  std::uint64_t n = 0;
  {
    Progress progress(console, "run " + r.info.format, source->SizeHint(), "measurements");
    for (;;) {
      if (InterruptRequested()) {
        r.interrupted_at_ns = r.last_stamp_ns.value_or(0);
        log->Warn("interrupted (Ctrl-C) after the measurement at t=" +
                  core::FormatSeconds(*r.interrupted_at_ns) +
                  " s: the estimate so far is finished and written, marked interrupted");
        break;
      }
      const auto t0 = Clock::now();
      auto m = source->Next();
      const double read_s = SecondsSince(t0);
      r.read_s += read_s;
      if (!m) break;
      const std::string kind = core::KindOf(*m);
      reading[kind].Add(read_s * 1e3);
      ++r.measurements[kind];
      const core::Timestamp stamp = core::StampOf(*m);
      if (!r.first_stamp_ns) r.first_stamp_ns = stamp;
      r.last_stamp_ns = stamp;
      if (std::holds_alternative<std::shared_ptr<const core::StereoFrame>>(*m)) {
        stereo.push_back(stamp);
      } else if (std::holds_alternative<std::shared_ptr<const core::LidarScan>>(*m)) {
        lidar.push_back(stamp);
      }
      const auto t1 = Clock::now();
      Dispatch(*m, estimator, host);
      r.feed_s += SecondsSince(t1);
      progress.Update(++n);
    }
    progress.Finish();
  }
  WarnUnusedImages(r, host, *log);
  WarnAbsentStreams(r, true, *log);
  const auto t2 = Clock::now();
  estimator.Finish();
  r.finish_s = SecondsSince(t2);
  if (mapper_thread) layers.wait_s = mapper_thread->Stop();
  r.wall_s = SecondsSince(start);
  r.cpu_s = ProcessCpuSeconds() - cpu_start;

  r.frame_stamps = stereo.empty() ? lidar : stereo;
  r.trajectory = estimator.Trajectory();
  // A localizing run leaves the map it loaded as it was.
  if (!estimator.localizing()) r.map = api::SavedMapOf(estimator);
  r.keyframes = estimator.Keyframes().size();
  r.geo_alignment = estimator.geo_alignment();
  r.geo_origin = estimator.geo_origin();
  r.timing = estimator.timing();
  r.timing["dataset"] = reading;
  r.diagnostics = estimator.Diagnostics();
}

/// The mappers of mapping.mappers fed by `estimator` (nullptr when none is named).
std::unique_ptr<mappers::MapperHost> MakeMapperHost(const mappers::MappingOptions& options,
                                                    const mappers::MapperRegistry& registry,
                                                    const frontends::FrontendSetup& setup,
                                                    backends::Estimator& estimator) {
  if (options.mappers.empty()) return nullptr;
  mappers::MapperSetup ms;
  ms.load_section = setup.load_section;
  ms.logger = setup.logger;
  ms.calibration = setup.calibration;
  auto host = std::make_unique<mappers::MapperHost>(
      options, registry.CreateAll(options.mappers, ms), estimator.pose_bus(), setup.logger);
  estimator.SetKeyframeDataSink(host.get());
  return host;
}

/// The mappers' layers into `out`, their files in `written`, their counters in diagnostics.
void WriteRunLayers(mappers::MapperHost& host, const std::string& out, RunRecord& r,
                    RunResult& result, core::Logger& log) {
  const auto t0 = Clock::now();
  result.layers.outputs = WriteLayers(host, out, r);
  result.layers.write_s = SecondsSince(t0);
  for (const auto& o : result.layers.outputs)
    result.written.insert(result.written.end(), o.files.begin(), o.files.end());
  for (auto& [module, counts] : host.Diagnostics()) r.diagnostics[module] = counts;
  r.timing["mapping"]["wait_after_data"].Add(result.layers.wait_s * 1e3);
  r.timing["mapping"]["write_layers"].Add(result.layers.write_s * 1e3);
  log.Info("mappers: layers written in " + Fixed(result.layers.write_s, 2) + " s (waited " +
           Fixed(result.layers.wait_s, 2) + " s for them after the data)");
}

/// With ground truth: the trajectory's evaluation, the water layer's score (water_score.json)
/// and the report with one section per layer.
void WriteEvaluation(const RunJob& job, const std::filesystem::path& out, const RunRecord& r,
                     RunResult& result, core::Logger& log) {
  std::optional<eval::Report> report = EvaluateRun(out, r, log);
  if (!report) return;
  result.evaluation = report->estimates.front();
  result.layers.water_score = ScoreWater(result.layers, out.string(), job.dataset, &*report, log);
  if (const auto& score = result.layers.water_score) {
    const std::string path = (out / "water_score.json").string();
    core::WriteFileAtomically(path, WaterScoreJson(*score));
    result.written.push_back(path);
  }
  result.layers.semantic_score = ScoreSemantic(result.layers, out.string(), r, &*report, log);
  if (const auto& score = result.layers.semantic_score) {
    const std::string path = (out / "semantic_score.json").string();
    core::WriteFileAtomically(path, SemanticScoreJson(*score));
    result.written.push_back(path);
  }
  report->sections = LayerSections(result.layers, out.string());
  eval::WriteReports(out.string(), *report);
  for (const char* name : {"report.json", "report.md", "report.html"})
    result.written.push_back((out / name).string());
}

}  // namespace

RunResult RunEstimator(const RunJob& job, Console& console) {
  const auto start = Clock::now();
  std::vector<core::ConfigOverride> overrides;
  for (const auto& s : job.sets) overrides.push_back(core::ParseOverride(s));
  RunResult result;
  RunRecord& r = result.record;
  r.command = job.command;
  r.config_path = job.config;
  r.dataset_path = job.dataset;
  const std::vector<std::string> config_warnings =
      core::LoadYamlFile(job.config, overrides, core::VisitOf(r.config));
  const frontends::FrontendRegistry registry = frontends::DefaultFrontendRegistry();
  const mappers::MapperRegistry mapper_registry = mappers::DefaultMapperRegistry();
  // Config errors before any data is touched, at the list item's file:line.
  CheckComponentNames(r.config, registry, mapper_registry, job.config, overrides);
  r.info = io::InspectDataset(job.dataset, r.config.dataset);

  auto log = std::make_shared<RunLog>(console.logger());
  // Ceres' glog records (printed at debug by apps/glog_route) are kept in run.log.
  const GlogRecorder glog_records(
      [log](std::string_view record) { log->Keep(core::LogLevel::kDebug, record); });
  for (const auto& w : config_warnings) log->Warn(w);
  std::vector<core::SectionSpec> sections = registry.Sections();
  for (const auto& s : mapper_registry.Sections()) sections.push_back(s);
  frontends::FrontendSetup setup;
  setup.load_section = core::FileSectionLoader(job.config, overrides, sections);
  setup.calibration = r.info.calibration;
  setup.window_size = r.config.backend.window_size;
  setup.logger = log;
  // The app's call, never the library's.
  frontends::visual::ApplyOpenCvThreads(
      r.config.frontend_sections.Get<frontends::visual::VisualOdometryOptions>("visual"));
  backends::Estimator estimator(r.config.estimator, r.config.backend,
                                registry.CreateAll(r.config.estimator.frontends, setup), log);
  if (auto loaded = api::LoadMapToLocalize(estimator, r.config.estimator, job.config))
    r.map = std::move(*loaded);
  std::unique_ptr<mappers::MapperHost> host =
      MakeMapperHost(r.config.mapping, mapper_registry, setup, estimator);

  const std::filesystem::path out(job.out);
  const OutputFolder folder(job.out, CommandLine(job), RunOutputNames(), false,
                            "the output folder holds a dataset (mav0/, velodyne/, image_0/ or "
                            "sequences/): write the run's outputs elsewhere",
                            *log);
  log->Info(CommandLine(job));
  log->Info("dataset " + r.info.path + " (" + r.info.format + "), frontends " +
            Join(r.config.estimator.frontends));
  WarnAbsentStreams(r, false, *log);
  const std::string log_path = (out / "run.log").string();
  std::vector<std::string>& written = result.written;
  try {
    const std::string config_path = (out / "config.yaml").string();
    core::WriteFileAtomically(
        config_path,
        core::WriteYaml(core::VisitOf(r.config), std::string(kConfigHeader) + "\nresolved by " +
                                                     job.command + " from " + job.config));
    written.push_back(config_path);

    Estimate(job, r, estimator, host.get(), result.layers, log, console);

    // The layers first: a mapping run's map.fsmap carries them.
    if (host) WriteRunLayers(*host, out.string(), r, result, *log);
    if (host && !estimator.localizing()) r.map.layers = api::LayerFilesOf(result.layers.outputs);
    if (!r.trajectory.empty()) {
      const auto paths = WriteTrajectories(out, r, *log);
      written.insert(written.end(), paths.begin(), paths.end());
    }
    WriteEvaluation(job, out, r, result, *log);
    const std::string diagnostics = (out / "diagnostics.json").string();
    core::WriteFileAtomically(diagnostics, DiagnosticsJson(r, log->warnings()));
    const std::string timing = (out / "timing.json").string();
    core::WriteFileAtomically(timing, TimingJson(r));
    written.push_back(diagnostics);
    written.push_back(timing);
    written.push_back(log_path);
    if (r.trajectory.empty()) {
      throw core::Error(core::ErrorKind::kInput, core::ErrorLocation{},
                        "the estimator produced no pose from " + job.dataset + " (frontends " +
                            Join(r.config.estimator.frontends) +
                            "; diagnostics.json has their counters)");
    }
    log->Info("run finished in " + Fixed(SecondsSince(start), 2) + " s");
    log->Save(log_path);
    if (r.interrupted_at_ns) {
      folder.Finish("interrupted",
                    "Ctrl-C after t=" + core::FormatSeconds(*r.interrupted_at_ns) + " s");
    } else {
      folder.Finish("complete");
    }
    written.push_back((out / io::kManifestName).string());
  } catch (const std::exception& e) {
    // The log of a failed run is complete up to the failure and ends with the error (main.cpp
    // prints it): keep it, then fail with the original error.
    log->Keep(core::LogLevel::kError, e.what());
    try {
      log->Save(log_path);
      folder.Finish("failed", e.what());
    } catch (const core::Error&) {
    }
    throw;
  }
  return result;
}

void PrintRunSummary(const RunJob& job, const RunResult& result, Console& console) {
  const RunRecord& r = result.record;
  std::size_t total = 0;
  for (const auto& [kind, count] : r.measurements) total += count;
  const double stream_s =
      r.first_stamp_ns ? core::ToSeconds(*r.last_stamp_ns - *r.first_stamp_ns) : 0.0;
  console.Out(job.command + ": " + r.dataset_path + " (" + r.info.format + "), frontends " +
              Join(r.config.estimator.frontends));
  console.Out("  " + std::to_string(total) + " measurements, " + Fixed(stream_s, 1) +
              " s of data in " + Fixed(r.wall_s, 2) + " s (" +
              Fixed(r.wall_s > 0 ? stream_s / r.wall_s : 0.0, 1) + "x real time, " +
              Fixed(r.wall_s > 0 ? static_cast<double>(total) / r.wall_s : 0.0, 0) + " Hz), CPU " +
              Fixed(r.cpu_s, 2) + " s");
  if (r.interrupted_at_ns) {
    console.Out("  INTERRUPTED after t=" + core::FormatSeconds(*r.interrupted_at_ns) +
                " s: the outputs hold the run up to then (manifest.json status interrupted)");
  }
  if (!r.frame_stamps.empty()) {
    const double frames = static_cast<double>(r.frame_stamps.size());
    const auto stereo = r.measurements.find("stereo");
    const bool stereo_frames = stereo != r.measurements.end() && stereo->second > 0;
    console.Out("  " + std::to_string(r.frame_stamps.size()) +
                (stereo_frames ? " stereo frames: " : " LiDAR scans: ") +
                Fixed(1e3 * r.wall_s / frames, 2) + " ms per frame (wall), " +
                Fixed(1e3 * r.cpu_s / frames, 2) + " ms CPU");
  }
  console.Out("  " + std::to_string(r.keyframes) + " keyframes, " +
              std::to_string(r.trajectory.size()) + " poses in trajectory.tum");
  if (r.geo_alignment) {
    std::string line =
        "  georeferenced: clock offset " + Fixed(r.geo_alignment->time_offset_s, 3) + " s";
    if (r.geo_alignment->estimate_scale) {
      line += ", geo-frame scale " + Fixed(r.geo_alignment->scale, 6);
    }
    if (r.geo_origin) {
      line += ", ENU origin " + Fixed(r.geo_origin->latitude_deg, 7) + " deg, " +
              Fixed(r.geo_origin->longitude_deg, 7) + " deg, " +
              Fixed(r.geo_origin->altitude_m, 2) + " m";
    } else {
      line += " (local metric GNSS frame, no WGS84 origin)";
    }
    console.Out(line);
  } else if (r.info.has_gnss) {
    console.Out("  not georeferenced (no GNSS alignment was made)");
  }
  if (result.evaluation) {
    const auto& e = *result.evaluation;
    console.Out("  APE (SE(3)-aligned) rmse " + Fixed(e.ape.stats.rmse, 3) + " m, mean " +
                Fixed(e.ape.stats.mean, 3) + " m, max " + Fixed(e.ape.stats.max, 3) + " m (" +
                std::to_string(e.ape.stats.count) + " poses vs " + r.info.ground_truth_path + ")");
    if (e.rpe) {
      const auto& o = e.rpe->options.rpe;
      console.Out("  RPE over " + Fixed(o.delta, o.unit == eval::DeltaUnit::kMeters ? 1 : 0) +
                  (o.unit == eval::DeltaUnit::kMeters ? " m" : " frame") + ": rmse " +
                  Fixed(e.rpe->stats.rmse, 3) + " m (" + std::to_string(e.rpe->stats.count) +
                  " pairs)");
    }
    if (e.drift) {
      console.Out("  KITTI drift " + Fixed(e.drift->t_drift_percent, 3) + " % translation, " +
                  Fixed(e.drift->r_drift_deg_per_100m, 3) + " deg/100 m rotation");
    } else if (!e.drift_note.empty()) {
      console.Out("  KITTI drift: " + e.drift_note);
    }
  } else if (r.info.ground_truth_path.empty()) {
    console.Out("  no ground truth in the dataset: not evaluated");
  }
  PrintLayers(result.layers, console);
  std::string names;
  for (const auto& w : result.written) {
    names += (names.empty() ? "" : ", ") + std::filesystem::path(w).filename().string();
  }
  console.Out("  wrote " + job.out + "/: " + names);
}

}  // namespace fieldslam::apps
