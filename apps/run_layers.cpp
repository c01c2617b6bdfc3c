#include "apps/run_layers.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/csv_table.hpp"

namespace fieldslam::apps {
namespace {

std::string Fixed(double v, int digits) { return core::FormatFixed(v, digits); }

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const mappers::LayerOutput* Find(const RunLayers& layers, const std::string& name) {
  for (const auto& o : layers.outputs)
    if (o.mapper == name) return &o;
  return nullptr;
}

std::vector<std::pair<std::string, std::string>> ScoreRows(const eval::WaterLayerScore& s) {
  return {{"width error (mean |est - true|)", Fixed(s.mean_abs_width_error_m, 3) + " m"},
          {"height error (mean |est - true|)", Fixed(s.mean_abs_height_error_m, 3) + " m"},
          {"width bias / height bias",
           Fixed(s.mean_width_error_m, 3) + " / " + Fixed(s.mean_height_error_m, 3) + " m"},
          {"accuracy score width / height (segscore)",
           Fixed(s.width_score_pct, 2) + " / " + Fixed(s.height_score_pct, 2) + " %"},
          {"wet samples scored", std::to_string(s.wet_scored) + " of " + std::to_string(s.samples)},
          {"dry stretch samples reported dry",
           std::to_string(s.dry_reported_dry) + " of " + std::to_string(s.truly_dry) + " (" +
               std::to_string(s.dry_with_width) + " with a width)"},
          {"floating obstacles found (recall)", std::to_string(s.floating_found) + " of " +
                                                    std::to_string(s.floating_in_view) + " (" +
                                                    Fixed(s.recall_pct, 1) + " %)"},
          {"false alarms", std::to_string(s.false_alarms) + " of " + std::to_string(s.detections) +
                               " detections (" + Fixed(s.false_alarm_pct, 1) + " %)"},
          {"path to true centerline (RMS)", Fixed(s.path_rms_m, 3) + " m"}};
}

}  // namespace

std::string FigureText(const mappers::LayerFigure& f) {
  const bool whole = f.unit.empty() && f.value == static_cast<double>(static_cast<long>(f.value));
  if (whole) return std::to_string(static_cast<long>(f.value));
  return Fixed(f.value, 3) + (f.unit.empty() ? "" : " " + f.unit);
}

std::string FigureLines(const std::vector<mappers::LayerFigure>& figures) {
  std::string out;
  for (const mappers::LayerFigure& f : figures) out += "\n  " + f.label + ": " + FigureText(f);
  return out;
}

MapperThread::MapperThread(mappers::MapperHost* host) : host_(host) {
  thread_ = std::thread([this] {
    // SCHED_IDLE: the mappers run only on a core the estimator leaves free (its LiDAR
    // odometry computes on every core), and yield at once when it wakes; nice 10 or 19 still
    // cost the estimator 6-8 % per scan, SCHED_IDLE 2 %. When the estimator must wait for room
    // in the queue (or for a lock the mapper holds), it frees its core for the mapper.
    sched_param idle{};
    idle.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle);
    try {
      host_->Serve();
    } catch (...) {
      error_ = std::current_exception();
      host_->Close();  // the estimator must not wait for a queue nobody drains
    }
  });
}

MapperThread::~MapperThread() {
  if (!thread_.joinable()) return;
  host_->Close();
  thread_.join();
}

double MapperThread::Stop() {
  const auto t0 = std::chrono::steady_clock::now();
  host_->Close();
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<mappers::LayerOutput> WriteLayers(mappers::MapperHost& host, const std::string& out,
                                              const RunRecord& r) {
  mappers::LayerContext ctx;
  ctx.out_dir = out;
  if (r.geo_alignment && r.geo_origin) {
    ctx.geo_origin = r.geo_origin;
    ctx.T_geo_world = r.geo_alignment->T_geo_world;
  }
  return host.WriteLayers(ctx);
}

std::optional<eval::WaterLayerScore> ScoreWater(const RunLayers& layers, const std::string& out,
                                                const std::string& dataset,
                                                const eval::Report* report, core::Logger& log) {
  const std::filesystem::path truth = std::filesystem::path(dataset) / "ground_truth";
  if (Find(layers, "water") == nullptr || !std::filesystem::exists(truth / "canal_profile.csv"))
    return std::nullopt;
  if (report == nullptr || report->estimates.empty()) {
    log.Warn("water layer not scored: the trajectory was not evaluated (no alignment)");
    return std::nullopt;
  }
  try {
    return eval::ScoreWaterLayer(out, truth.string(), report->estimates.front().ape.alignment);
  } catch (const core::Error& e) {
    log.Warn(std::string("water layer not scored: ") + e.what());
    return std::nullopt;
  }
}

std::optional<SemanticScores> ScoreSemantic(const RunLayers& layers, const std::string& out,
                                            const RunRecord& r, const eval::Report* report,
                                            core::Logger& log) {
  const mappers::LayerOutput* layer = Find(layers, "semantic");
  const std::filesystem::path dir(out);
  const std::filesystem::path truth = std::filesystem::path(r.dataset_path) / "ground_truth";
  if (layer == nullptr || !std::filesystem::exists(truth / "lidar_labels") ||
      !std::filesystem::exists(dir / "semantic_voxels.ply") || r.trajectory.empty())
    return std::nullopt;
  try {
    double voxel_m = 0.0;
    for (const auto& f : layer->figures)
      if (f.key == "voxel_m") voxel_m = f.value;
    const io::CsvTable classes = io::ReadCsvTable((dir / "semantic_classes.csv").string());
    std::vector<std::string> names;
    const std::size_t name_col = classes.ColumnIndex("name").value_or(1);
    for (const auto& row : classes.rows) names.push_back(row[name_col]);
    const std::string ply = (dir / "semantic_voxels.ply").string();
    // A georeferenced run wrote the voxels in the geo-frame (WriteLayers): back to the world.
    eval::Alignment to_world;
    if (r.geo_alignment && r.geo_origin) {
      const core::SE3 T_world_geo = r.geo_alignment->T_geo_world.Inverse();
      to_world.rotation = T_world_geo.rotation.toRotationMatrix();
      to_world.translation = T_world_geo.translation;
    }
    SemanticScores scores;
    scores.labeling = eval::ScoreSemanticMap(
        ply, r.dataset_path, io::FromTrajectory(r.trajectory, "run"), to_world, voxel_m, names);
    const std::filesystem::path gt = std::filesystem::path(r.dataset_path) / "groundtruth.tum";
    if (report != nullptr && !report->estimates.empty() && std::filesystem::exists(gt)) {
      eval::Alignment to_ref = report->estimates.front().ape.alignment;  // world -> reference
      to_ref.translation += to_ref.scale * (to_ref.rotation * to_world.translation);
      to_ref.rotation = to_ref.rotation * to_world.rotation;
      scores.world = eval::ScoreSemanticMap(ply, r.dataset_path, io::ReadTum(gt.string()), to_ref,
                                            voxel_m, names);
    }
    return scores;
  } catch (const core::Error& e) {
    log.Warn(std::string("semantic map not scored: ") + e.what());
    return std::nullopt;
  }
}

namespace {

nlohmann::json ScoreJson(const eval::SemanticScore& s) {
  nlohmann::json classes = nlohmann::json::object();
  for (const auto& c : s.classes) {
    if (c.map_voxels + c.truth_voxels == 0) continue;
    classes[c.name] = {{"id", c.id},
                       {"iou", c.iou},
                       {"map_voxels", c.map_voxels},
                       {"truth_voxels", c.truth_voxels},
                       {"true_positive", c.true_positive}};
  }
  return {{"voxels", s.voxels},     {"scored", s.scored},     {"correct", s.correct},
          {"accuracy", s.accuracy}, {"mean_iou", s.mean_iou}, {"truth_points", s.truth_points},
          {"classes", classes}};
}

}  // namespace

std::string SemanticScoreJson(const SemanticScores& s) {
  nlohmann::json j = ScoreJson(s.labeling);
  j["placement"] = "the truth returns placed with the run's trajectory (labeling alone)";
  if (s.world) {
    j["world"] = ScoreJson(*s.world);
    j["world"]["placement"] =
        "the truth returns placed with the true trajectory, the map by the APE alignment "
        "(labeling and localization error)";
  }
  return j.dump(2) + "\n";
}

std::string WaterScoreJson(const eval::WaterLayerScore& s) {
  const nlohmann::json j = {{"samples", s.samples},
                            {"wet_scored", s.wet_scored},
                            {"mean_abs_width_error_m", s.mean_abs_width_error_m},
                            {"mean_abs_height_error_m", s.mean_abs_height_error_m},
                            {"mean_width_error_m", s.mean_width_error_m},
                            {"mean_height_error_m", s.mean_height_error_m},
                            {"width_score_pct", s.width_score_pct},
                            {"height_score_pct", s.height_score_pct},
                            {"truly_dry", s.truly_dry},
                            {"dry_reported_dry", s.dry_reported_dry},
                            {"dry_with_width", s.dry_with_width},
                            {"wet_reported_dry", s.wet_reported_dry},
                            {"floating_in_view", s.floating_in_view},
                            {"floating_found", s.floating_found},
                            {"detections", s.detections},
                            {"false_alarms", s.false_alarms},
                            {"recall_pct", s.recall_pct},
                            {"false_alarm_pct", s.false_alarm_pct},
                            {"path_points", s.path_points},
                            {"path_rms_m", s.path_rms_m}};
  return j.dump(2) + "\n";
}

std::vector<eval::ReportSection> LayerSections(const RunLayers& layers, const std::string& out) {
  std::vector<eval::ReportSection> sections;
  for (const auto& o : layers.outputs) {
    eval::ReportSection s;
    s.title = "Layer: " + o.mapper;
    for (const auto& f : o.figures) s.rows.push_back({f.label, FigureText(f)});
    for (const auto& row : o.rows) s.rows.push_back(row);
    for (const auto& f : o.files) s.files.push_back(std::filesystem::path(f).filename().string());
    if (o.mapper == "water") {
      if (layers.water_score)
        for (auto& row : ScoreRows(*layers.water_score)) s.rows.push_back(row);
      const std::filesystem::path dir(out);
      s.svgs.push_back(ReadText((dir / "water_profile.svg").string()));
      s.svgs.push_back(ReadText((dir / "water_topview.svg").string()));
    }
    if (o.mapper == "semantic" && layers.semantic_score) {
      const SemanticScores& scores = *layers.semantic_score;
      const auto with_world = [&](const char* what, auto get) {
        std::string text = get(scores.labeling);
        if (scores.world) text += " (true trajectory: " + get(*scores.world) + ")";
        s.rows.push_back({what, text});
      };
      with_world("voxel label accuracy vs the simulator's labels",
                 [](const eval::SemanticScore& x) {
                   return Fixed(100.0 * x.accuracy, 2) + " % of " + std::to_string(x.scored);
                 });
      for (std::size_t k = 0; k < scores.labeling.classes.size(); ++k) {
        const auto& c = scores.labeling.classes[k];
        if (c.map_voxels + c.truth_voxels == 0) continue;
        with_world(("IoU " + c.name).c_str(),
                   [k](const eval::SemanticScore& x) { return Fixed(x.classes[k].iou, 3); });
      }
    }
    sections.push_back(std::move(s));
  }
  return sections;
}

void PrintLayers(const RunLayers& layers, Console& console) {
  for (const auto& o : layers.outputs) {
    std::string line = "  layer " + o.mapper + ":";
    for (const auto& f : o.figures) line += " " + f.label + " " + FigureText(f) + ",";
    line.pop_back();
    console.Out(line);
  }
  if (layers.semantic_score) {
    const auto line = [&](const char* what, const eval::SemanticScore& s) {
      std::string text = std::string("  semantic vs the simulator's labels (") + what +
                         "): voxel accuracy " + Fixed(100.0 * s.accuracy, 2) + " % (" +
                         std::to_string(s.scored) + " voxels), IoU";
      for (const auto& c : s.classes)
        if (c.map_voxels + c.truth_voxels > 0) text += " " + c.name + " " + Fixed(c.iou, 3);
      console.Out(text);
    };
    line("placed with the run's trajectory", layers.semantic_score->labeling);
    if (layers.semantic_score->world)
      line("placed with the true trajectory", *layers.semantic_score->world);
  }
  if (const auto& s = layers.water_score) {
    console.Out("  water vs ground truth: width error " + Fixed(s->mean_abs_width_error_m, 3) +
                " m, height error " + Fixed(s->mean_abs_height_error_m, 3) + " m (" +
                std::to_string(s->wet_scored) + " samples), floating obstacles " +
                std::to_string(s->floating_found) + "/" + std::to_string(s->floating_in_view) +
                " found, " + std::to_string(s->false_alarms) + " false alarms, path " +
                Fixed(s->path_rms_m, 3) + " m RMS from the centerline, dry " +
                std::to_string(s->dry_reported_dry) + "/" + std::to_string(s->truly_dry));
  }
}

}  // namespace fieldslam::apps
