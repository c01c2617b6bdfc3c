// `fieldslam terrain --cloud FILE --out DIR [--config C] [--set terrain.k=v ...] [--epsg N]`:
// the terrain layer of mappers/terrain (outlier removal, Cloth Simulation Filter, DEM/DSM,
// slope, roughness, traversability, ground mesh) on one point cloud: a PLY, PCD or KITTI .bin
// file, or a run's output folder (its point_map.ply).
#include <chrono>
#include <filesystem>
#include <memory>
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
#include "mappers/terrain/terrain_outputs.hpp"

namespace fieldslam::apps {
namespace {

struct TerrainArgs {
  std::string cloud;
  std::string out;
  std::string config;
  std::vector<std::string> sets;
  int epsg = 0;
};

core::VisitFn TerrainSection(mappers::terrain::TerrainOptions& options) {
  return [&options](core::ConfigVisitor& v) {
    v.Section("terrain", options, "terrain mapper (mappers/terrain)");
  };
}

mappers::terrain::TerrainOptions ResolveOptions(const TerrainArgs& args) {
  const std::vector<core::ConfigOverride> overrides =
      SectionOverrides(args.sets, {"terrain"}, "terrain", "terrain.grid.gsd_m=0.2");
  mappers::terrain::TerrainOptions options;
  if (!args.config.empty())
    core::LoadYamlSection(args.config, "terrain", overrides, core::VisitOf(options));
  else
    core::LoadYamlText("{}", "--set", overrides, TerrainSection(options));
  return options;
}

/// The cloud file: the argument, or point_map.ply of a run folder.
std::string CloudPath(const std::string& arg) {
  if (!std::filesystem::is_directory(arg)) return arg;
  const std::string map = (std::filesystem::path(arg) / "point_map.ply").string();
  if (!std::filesystem::exists(map))
    core::ThrowNotFound(arg, "a run folder holds point_map.ply (mapping.mappers: point_map)");
  return map;
}

void RunTerrain(const TerrainArgs& args, Console& console) {
  namespace terrain = mappers::terrain;
  terrain::TerrainOptions options = ResolveOptions(args);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string path = CloudPath(args.cloud);
  io::PointCloudReadOptions read;
  read.logger = console.logger();
  const io::PointCloudReadResult cloud = io::ReadPointCloud(path, read);
  if (cloud.scan.points.empty())
    core::ThrowInput(path, std::nullopt, "the cloud has no finite points");
  // Keep float coordinates small: subtract the first point's rounded position.
  Eigen::Vector3d offset = cloud.scan.points.front().position.cast<double>();
  offset = (offset / 100.0).array().round() * 100.0;
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.scan.points.size());
  for (const core::LidarPoint& p : cloud.scan.points)
    points.push_back((p.position.cast<double>() - offset).cast<float>());
  terrain::TerrainResult result;
  try {
    result = terrain::ComputeTerrain(std::move(points), options, *console.logger());
  } catch (const core::Error& e) {
    core::ErrorLocation at = e.location();
    at.file = path;
    throw core::Error(e.kind(), at, e.message());
  }
  std::string command = "fieldslam terrain --cloud " + args.cloud + " --out " + args.out;
  if (!args.config.empty()) command += " --config " + args.config;
  const OutputFolder folder(args.out, command, {"terrain_config.yaml"}, false,
                            "the output folder holds a dataset: write the terrain elsewhere",
                            *console.logger());
  terrain::RasterCrs crs =
      args.epsg > 0
          ? terrain::RasterCrs{args.epsg, "EPSG:" + std::to_string(args.epsg), {}}
          : terrain::LocalCrs("local frame of " + std::filesystem::path(path).filename().string());
  crs.offset = offset;
  const mappers::LayerOutput out = terrain::WriteTerrainOutputs(result, options, crs, args.out);
  core::WriteFileAtomically((std::filesystem::path(args.out) / "terrain_config.yaml").string(),
                            core::WriteYaml(TerrainSection(options)));
  folder.Finish("complete");
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream s;
  s << path << ": " << cloud.scan.points.size() << " points read";
  s << FigureLines(out.figures);
  s << "\n  total time (read, compute, write): " << total_s << " s";
  s << "\n  wrote " << out.files.size() << " files into " << args.out;
  console.Out(s.str());
}

}  // namespace

void AddTerrainCommand(CLI::App& app, Console& console) {
  auto args = std::make_shared<TerrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "terrain",
      "Terrain layer of one point cloud: outlier removal, Cloth Simulation Filter ground "
      "segmentation, DEM/DSM (GeoTIFF + hillshade PNG), slope, roughness, heuristic and fuzzy "
      "traversability, ground mesh with its MAE/RMSE, classified PLY");
  cmd->add_option("--cloud", args->cloud,
                  "Point cloud (.ply, .pcd, KITTI .bin) or a run's output folder (point_map.ply)")
      ->required();
  cmd->add_option("-o,--out", args->out, "Output folder (created; files are replaced)")->required();
  cmd->add_option("-c,--config", args->config, "YAML whose terrain: section is read");
  cmd->add_option("--set", args->sets,
                  "Override a terrain.* key, e.g. --set terrain.grid.gsd_m=0.2");
  cmd->add_option("--epsg", args->epsg,
                  "EPSG code of the projected CRS the cloud is in (default: a local frame)");
  cmd->footer(
      "Example:\n  fieldslam terrain --cloud ../shared/data/terrain/csf_sample.ply "
      "--config configs/terrain_airborne.yaml --out /tmp/terrain\n"
      "Outputs: terrain_{dem,dsm,slope,roughness,trav_heuristic,trav_fuzzy,cost_fuzzy}.tif, "
      "hillshade/heat-map PNGs, terrain_classified.ply, terrain_mesh.ply, terrain_summary.json.");
  cmd->callback([args, &console] { RunTerrain(*args, console); });
}

}  // namespace fieldslam::apps
