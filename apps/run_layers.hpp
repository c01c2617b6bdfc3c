#pragma once
/// The mappers in `fieldslam run`: the host fed by the estimator, its thread (the library
/// starts none), the layers it writes, and their place in the report and the summary.

#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "apps/console.hpp"
#include "apps/run_outputs.hpp"
#include "eval/report.hpp"
#include "eval/semantic_metrics.hpp"
#include "eval/water_metrics.hpp"
#include "mappers/mapper_host.hpp"
#include "mappers/mapper_registry.hpp"

namespace fieldslam::apps {

/// A layer figure as printed: a whole unitless count as an integer, otherwise 3 decimals and
/// the unit.
std::string FigureText(const mappers::LayerFigure& f);
/// "\n  label: value unit" for each figure (the layer summaries of run, terrain, vegetation).
std::string FigureLines(const std::vector<mappers::LayerFigure>& figures);

/// The mapper thread: Serve() of a host at idle priority (SCHED_IDLE), stopped and joined by
/// Stop() or the destructor; an error thrown in it closes the host (the estimator stops
/// waiting for room) and is rethrown by Stop().
class MapperThread {
 public:
  explicit MapperThread(mappers::MapperHost* host);
  ~MapperThread();
  MapperThread(const MapperThread&) = delete;
  MapperThread& operator=(const MapperThread&) = delete;
  /// Closes the host's queue, waits for the mappers to catch up (s waited), rethrows.
  double Stop();

 private:
  mappers::MapperHost* host_;
  std::thread thread_;
  std::exception_ptr error_;
};

/// The semantic layer's scores against the dataset's labels (ground_truth/lidar_labels).
struct SemanticScores {
  eval::SemanticScore labeling;  ///< Truth placed with the run's trajectory: the labels alone.
  std::optional<eval::SemanticScore> world;  ///< With the true trajectory and APE alignment.
};

/// The layers of a run and their score against ground truth.
struct RunLayers {
  std::vector<mappers::LayerOutput> outputs;         ///< What each mapper wrote.
  std::optional<eval::WaterLayerScore> water_score;  ///< With the simulator's water layers.
  std::optional<SemanticScores> semantic_score;      ///< With the simulator's point labels.
  double wait_s = 0.0;                               ///< Waiting for the mappers after the data, s.
  double write_s = 0.0;                              ///< Placing and writing the layers, s.
};

/// Writes every mapper's layers into `out`, georeferenced when the run is.
std::vector<mappers::LayerOutput> WriteLayers(mappers::MapperHost& host, const std::string& out,
                                              const RunRecord& r);

/// With the dataset's ground_truth/canal_profile.csv and a water layer: its score, with the
/// trajectory's APE alignment; logged as a warning and nullopt when it cannot be scored.
std::optional<eval::WaterLayerScore> ScoreWater(const RunLayers& layers, const std::string& out,
                                                const std::string& dataset,
                                                const eval::Report* report, core::Logger& log);

/// With the dataset's ground_truth/lidar_labels and a semantic layer: its scores against them
/// (eval/semantic_metrics.hpp); a warning and nullopt when it cannot be scored.
std::optional<SemanticScores> ScoreSemantic(const RunLayers& layers, const std::string& out,
                                            const RunRecord& r, const eval::Report* report,
                                            core::Logger& log);

/// semantic_score.json's content: accuracy, mean IoU and every class's IoU of the labeling
/// score, and the same under "world" (with the localization error).
std::string SemanticScoreJson(const SemanticScores& s);

/// water_score.json's content: every field of the score, by name.
std::string WaterScoreJson(const eval::WaterLayerScore& s);

/// One report section per layer (figures, files, the water layer's plots and score).
std::vector<eval::ReportSection> LayerSections(const RunLayers& layers, const std::string& out);

/// The summary lines of the layers.
void PrintLayers(const RunLayers& layers, Console& console);

}  // namespace fieldslam::apps
