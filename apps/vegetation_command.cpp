// `fieldslam vegetation --cloud FILE|RUN --out DIR [--mode trees|plants|auto] [--config C]
// [--set vegetation.k=v|terrain.k=v ...] [--epsg N] [--dataset DIR]`: the vegetation layer of
// mappers/vegetation on one point cloud (a PLY, PCD or KITTI .bin file, or a run's output folder:
// its point_map.ply, georeferenced when the run was): the terrain layer's ground and DEM
// (mappers/terrain, the `terrain:` section), then trees (stems, DBH, instances, density map) or
// plants (the `vegetation.plants:` stage, also from a dataset's sonar0 stream).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/output_folder.hpp"
#include "apps/run_layers.hpp"
#include "apps/set_overrides.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "io/point_cloud_io.hpp"
#include "mappers/terrain/direct_georeference.hpp"
#include "mappers/terrain/terrain_pipeline.hpp"
#include "mappers/vegetation/plant_pipeline.hpp"
#include "mappers/vegetation/plant_sonar.hpp"
#include "mappers/vegetation/tree_outputs.hpp"
#include "mappers/vegetation/vegetation_options.hpp"

namespace fieldslam::apps {
namespace {

namespace fs = std::filesystem;
namespace terrain = mappers::terrain;
namespace vegetation = mappers::vegetation;

struct VegetationArgs {
  std::string cloud;
  std::string dataset;
  std::string trajectory;
  std::string out;
  std::string config;
  std::string mode = "auto";
  std::vector<std::string> sets;
  int epsg = 0;
};

struct Options {
  terrain::TerrainOptions terrain;
  vegetation::VegetationOptions vegetation;
};

core::VisitFn Sections(Options& o) {
  return [&o](core::ConfigVisitor& v) {
    v.Section("terrain", o.terrain, "terrain layer: the ground and DEM (mappers/terrain)");
    v.Section("vegetation", o.vegetation, "vegetation layer (mappers/vegetation)");
  };
}

Options ResolveOptions(const VegetationArgs& args) {
  const std::vector<core::ConfigOverride> overrides = SectionOverrides(
      args.sets, {"vegetation", "terrain"}, "vegetation", "vegetation.trees.dbh.band_m=0.2");
  Options options;
  if (!args.config.empty()) {
    core::LoadYamlSection(args.config, "terrain", overrides, core::VisitOf(options.terrain));
    core::LoadYamlSection(args.config, "vegetation", overrides, core::VisitOf(options.vegetation));
  } else {
    core::LoadYamlText("{}", "--set", overrides, Sections(options));
  }
  return options;
}

/// The cloud to read and the frame it is in.
struct Input {
  std::string path;                          ///< The cloud file.
  terrain::RasterCrs crs;                    ///< Its frame (offset set by LoadPoints).
  std::optional<core::Geodetic> geo_origin;  ///< A run's WGS84 origin (UTM output) if any.
  core::SE3 T_geo_world;                     ///< A run's world to geo-frame.
  std::string out_dir;                       ///< The output folder.
};

/// The --dataset has a sonar0 stream.
bool HasSonar(const VegetationArgs& args) {
  return !args.dataset.empty() && fs::exists(fs::path(args.dataset) / "mav0/sonar0");
}

/// A run folder's georeferencing from its diagnostics.json (geo_origin, geo_alignment).
void ReadRunGeoreference(const fs::path& run, Input& in) {
  std::ifstream file(run / "diagnostics.json");
  if (!file) return;
  const nlohmann::json j = nlohmann::json::parse(file, nullptr, false);
  if (j.is_discarded() || !j.contains("geo_origin") || j["geo_origin"].is_null()) return;
  const auto& g = j["geo_origin"];
  in.geo_origin = core::Geodetic{g.value("latitude_deg", 0.0), g.value("longitude_deg", 0.0),
                                 g.value("altitude_m", 0.0)};
  if (j.contains("geo_alignment") && j["geo_alignment"].is_object()) {
    const auto& m = j["geo_alignment"]["T_geo_world"];
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = m.at(r).at(c).get<double>();
    in.T_geo_world = core::SE3(Eigen::Matrix3d(T.topLeftCorner<3, 3>()),
                               Eigen::Vector3d(T.topRightCorner<3, 1>()));
  }
}

Input ResolveInput(const VegetationArgs& args) {
  Input in;
  if (args.cloud.empty()) return in;
  if (fs::is_directory(args.cloud)) {
    in.path = (fs::path(args.cloud) / "point_map.ply").string();
    if (!fs::exists(in.path))
      core::ThrowNotFound(args.cloud,
                          "a run folder holds point_map.ply (mapping.mappers: point_map)");
    ReadRunGeoreference(args.cloud, in);
    in.crs = terrain::LocalCrs("fieldslam run world frame (not georeferenced)");
  } else {
    in.path = args.cloud;
    in.crs = args.epsg > 0
                 ? terrain::RasterCrs{args.epsg, "EPSG:" + std::to_string(args.epsg), {}}
                 : terrain::LocalCrs("local frame of " + fs::path(in.path).filename().string());
  }
  return in;
}

/// The cloud's finite points minus a rounded offset (float coordinates stay small), in UTM when
/// the run was georeferenced.
std::vector<Eigen::Vector3f> LoadPoints(Input& in, Console& console) {
  io::PointCloudReadOptions read;
  read.logger = console.logger();
  const io::PointCloudReadResult cloud = io::ReadPointCloud(in.path, read);
  if (cloud.scan.points.empty())
    core::ThrowInput(in.path, std::nullopt, "the cloud has no finite points");
  std::vector<Eigen::Vector3d> world;
  world.reserve(cloud.scan.points.size());
  for (const core::LidarPoint& p : cloud.scan.points) world.push_back(p.position.cast<double>());
  if (in.geo_origin) {
    for (auto& p : world) p = in.T_geo_world * p;
    core::UtmPosition zone;
    world = terrain::ToUtmPoints(world, *in.geo_origin, &zone);
    const Eigen::Vector3d keep = in.crs.offset;
    in.crs = terrain::UtmCrs(zone.zone, zone.northern);
    in.crs.offset = keep;
  }
  in.crs.offset = (world.front() / 100.0).array().round() * 100.0;
  std::vector<Eigen::Vector3f> points;
  points.reserve(world.size());
  for (const auto& p : world) points.push_back((p - in.crs.offset).cast<float>());
  return points;
}

/// trees, or plants: auto picks plants for a dataset with a sonar0 stream or when the config
/// enables the plant stage.
std::string ResolveMode(const VegetationArgs& args, const Options& options) {
  if (args.mode != "auto") return args.mode;
  return HasSonar(args) || options.vegetation.plants.enabled ? "plants" : "trees";
}

std::string Command(const VegetationArgs& args) {
  std::string c = "fieldslam vegetation";
  if (!args.cloud.empty()) c += " --cloud " + args.cloud;
  if (!args.dataset.empty()) c += " --dataset " + args.dataset;
  c += " --out " + args.out;
  if (!args.config.empty()) c += " --config " + args.config;
  if (args.mode != "auto") c += " --mode " + args.mode;
  return c;
}

void WriteSummary(const fs::path& out, const std::string& mode, const Input& in,
                  const std::vector<mappers::LayerOutput>& layers) {
  nlohmann::json j;
  j["mode"] = mode;
  j["input"] = in.path;
  j["crs"] = {{"name", in.crs.name},
              {"epsg", in.crs.epsg},
              {"offset", {in.crs.offset.x(), in.crs.offset.y(), in.crs.offset.z()}}};
  for (const mappers::LayerOutput& layer : layers) {
    nlohmann::json& l = j[layer.mapper];
    for (const mappers::LayerFigure& f : layer.figures)
      l["figures"][f.key] = {{"value", f.value}, {"unit", f.unit}, {"label", f.label}};
    for (const auto& [k, v] : layer.rows) l[k] = v;
  }
  core::WriteFileAtomically((out / "vegetation_summary.json").string(), j.dump(2) + "\n");
}

/// What a stage wrote and why it found nothing ("" when it found something).
struct StageOutput {
  mappers::LayerOutput layer;
  std::string empty_reason;
};

StageOutput RunTrees(const Options& options, Input& in, Console& console) {
  std::vector<Eigen::Vector3f> points = LoadPoints(in, console);
  terrain::TerrainResult ground;
  try {
    ground = terrain::ComputeTerrain(std::move(points), options.terrain, *console.logger());
  } catch (const core::Error& e) {
    core::ErrorLocation at = e.location();
    at.file = in.path;
    throw core::Error(e.kind(), at, e.message());
  }
  const vegetation::TreeResult trees =
      vegetation::DetectTrees(ground, options.vegetation.trees, *console.logger());
  return {vegetation::WriteTreeOutputs(in.out_dir, trees, ground, in.crs), trees.message};
}

// PLANT STAGE (mappers/vegetation/plant_pipeline.hpp): the points of the dataset's sonar0
// stream placed with the gantry's poses (the run's trajectory.tum when --cloud is a run folder,
// --trajectory, or the dataset's ground truth), else the cloud's points; then DetectPlants.
StageOutput RunPlants(const VegetationArgs& args, const Options& options, Input& in,
                      Console& console) {
  const vegetation::PlantOptions& o = options.vegetation.plants;
  std::vector<Eigen::Vector3f> points;
  std::optional<core::Geodetic> enu_origin;
  if (HasSonar(args)) {
    std::string trajectory = args.trajectory;
    if (trajectory.empty() && !args.cloud.empty() && fs::is_directory(args.cloud))
      trajectory = (fs::path(args.cloud) / "trajectory.tum").string();
    const std::vector<Eigen::Vector3d> world =
        vegetation::SonarPoints(args.dataset, trajectory, o, *console.logger());
    in.path = (fs::path(args.dataset) / "mav0/sonar0").string();
    in.crs = terrain::LocalCrs(trajectory.empty() ? "dataset world frame (ENU)"
                                                  : "frame of " + trajectory);
    if (trajectory.empty()) enu_origin = vegetation::DatasetEnuOrigin(args.dataset);
    if (!world.empty()) in.crs.offset = (world.front() / 100.0).array().round() * 100.0;
    for (const auto& p : world) points.push_back((p - in.crs.offset).cast<float>());
  } else {
    if (args.cloud.empty())
      core::ThrowInvalidArgument("--mode plants needs --cloud, or --dataset with a sonar0 stream");
    points = LoadPoints(in, console);
  }
  const vegetation::PlantResult plants =
      vegetation::DetectPlants(std::move(points), o, *console.logger());
  return {vegetation::WritePlantOutputs(in.out_dir, plants, o, in.crs, enu_origin), plants.status};
}

void RunVegetation(const VegetationArgs& args, Console& console) {
  Options options = ResolveOptions(args);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string mode = ResolveMode(args, options);
  if (mode == "trees" && args.cloud.empty())
    core::ThrowInvalidArgument("--mode trees needs --cloud (a point cloud or a run folder)");
  Input in = ResolveInput(args);
  in.out_dir = args.out;
  const OutputFolder folder(
      args.out, Command(args), {"vegetation_config.yaml", "vegetation_summary.json"}, false,
      "the output folder holds a dataset: write the vegetation elsewhere", *console.logger());
  const StageOutput stage =
      mode == "plants" ? RunPlants(args, options, in, console) : RunTrees(options, in, console);
  WriteSummary(args.out, mode, in, {stage.layer});
  core::WriteFileAtomically((fs::path(args.out) / "vegetation_config.yaml").string(),
                            core::WriteYaml(Sections(options)));
  folder.Finish("complete", stage.empty_reason);
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream s;
  s << in.path << " (" << mode << ")";
  if (!stage.empty_reason.empty()) s << "\n  " << stage.empty_reason << " (empty outputs written)";
  s << FigureLines(stage.layer.figures);
  s << "\n  total time (read, compute, write): " << total_s << " s";
  s << "\n  wrote " << stage.layer.files.size() + 2 << " files into " << args.out;
  console.Out(s.str());
}

}  // namespace

void AddVegetationCommand(CLI::App& app, Console& console) {
  auto args = std::make_shared<VegetationArgs>();
  CLI::App* cmd = app.add_subcommand(
      "vegetation",
      "Vegetation layer of one point cloud on the terrain layer's ground: trees (stems, DBH by "
      "circle fit, instances by stem-seeded region growing, height, crown radius, kernel density "
      "map of trees per hectare) or plants");
  cmd->add_option("--cloud", args->cloud,
                  "Point cloud (.ply, .pcd, KITTI .bin) or a run's output folder (point_map.ply, "
                  "trajectory.tum)");
  cmd->add_option("-o,--out", args->out, "Output folder (created; files are replaced)")->required();
  cmd->add_option("--mode", args->mode,
                  "trees, plants, or auto: plants for a --dataset with a sonar0 stream or when "
                  "vegetation.plants is enabled, trees otherwise")
      ->check(CLI::IsMember({"trees", "plants", "auto"}));
  cmd->add_option("--dataset", args->dataset,
                  "Dataset whose sonar0 stream the plant stage turns into points");
  cmd->add_option("--trajectory", args->trajectory,
                  "Gantry poses for sonar0 (TUM/KITTI/EuRoC; default: the run folder's "
                  "trajectory.tum, else the dataset's ground truth)");
  cmd->add_option("-c,--config", args->config,
                  "YAML whose terrain: and vegetation: sections are read");
  cmd->add_option("--set", args->sets,
                  "Override a vegetation.* or terrain.* key, e.g. --set "
                  "vegetation.trees.dbh.band_m=0.2");
  cmd->add_option("--epsg", args->epsg,
                  "EPSG code of the projected CRS the cloud is in (default: a local frame)");
  cmd->footer(
      "Example:\n  fieldslam vegetation --cloud ../shared/data/terrain/forest_plot/LPine1_demo.ply "
      "--config configs/vegetation_forest_tls.yaml --out /tmp/vegetation\n"
      "Outputs: trees.csv, trees.geojson, trees_density.tif/.png, vegetation_instances.ply, "
      "vegetation_summary.json, vegetation_config.yaml (docs/VEGETATION.md).");
  cmd->callback([args, &console] { RunVegetation(*args, console); });
}

}  // namespace fieldslam::apps
