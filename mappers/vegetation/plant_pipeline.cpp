#include "mappers/vegetation/plant_pipeline.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/console/print.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "core/units.hpp"
#include "mappers/vegetation/plant_split.hpp"

namespace fieldslam::mappers::vegetation {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// Step 1: one point (the centroid) per grid_m voxel, voxels hashed by a 63-bit index (PCL's
// VoxelGrid indexes voxels with 32 bits and returns the cloud unfiltered past 2^31 voxels: a
// 2 cm grid over 30 x 30 x 10 m).
Cloud::Ptr GridFilter(const std::vector<Eigen::Vector3f>& points, double grid_m) {
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
  };
  std::unordered_map<std::uint64_t, std::size_t> index;
  std::vector<Cell> cells;
  for (const Eigen::Vector3f& p : points) {
    std::uint64_t key = 0;  // 21 bits per axis: exact within +-2^20 cells (+-20 km at 2 cm)
    for (int a = 0; a < 3; ++a) {
      const auto k = static_cast<std::int64_t>(std::floor(p[a] / grid_m));
      key |= static_cast<std::uint64_t>(k & 0x1FFFFF) << (21 * a);
    }
    const auto [it, fresh] = index.try_emplace(key, cells.size());
    if (fresh) cells.emplace_back();
    cells[it->second].sum += p.cast<double>();
    ++cells[it->second].n;
  }
  Cloud::Ptr out(new Cloud);
  out->reserve(cells.size());
  for (const Cell& c : cells) {
    const Eigen::Vector3d m = c.sum / c.n;
    out->push_back(pcl::PointXYZ(float(m.x()), float(m.y()), float(m.z())));
  }
  return out;
}

// Step 2: the RANSAC plane with an up normal (within max_ground_tilt_deg of +z), or nullopt.
std::optional<Eigen::Vector4d> GroundPlane(const Cloud::Ptr& cloud, const PlantOptions& o,
                                           std::size_t* inliers) {
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setAxis(Eigen::Vector3f::UnitZ());
  sac.setEpsAngle(core::DegToRad(o.max_ground_tilt_deg));
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setMaxIterations(o.ransac_iterations);
  sac.setDistanceThreshold(o.ransac_threshold_m);
  sac.setInputCloud(cloud);
  pcl::PointIndices indices;
  pcl::ModelCoefficients coefficients;
  sac.segment(indices, coefficients);
  *inliers = indices.indices.size();
  if (coefficients.values.size() != 4 || indices.indices.empty()) return std::nullopt;
  Eigen::Vector4d plane(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                        coefficients.values[3]);
  plane /= plane.head<3>().norm();
  if (plane.z() < 0.0) plane = -plane;
  return plane;
}

double Distance(const Eigen::Vector4d& plane, const pcl::PointXYZ& p) {
  return plane.head<3>().dot(Eigen::Vector3d(p.x, p.y, p.z)) + plane.w();
}

// Step 3: radius outlier removal; returns the indices (into `cloud`) kept.
std::vector<int> RadiusFilter(const Cloud::Ptr& cloud, const std::vector<int>& above,
                              const PlantOptions& o) {
  if (above.empty()) return {};
  pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror;
  ror.setInputCloud(cloud);
  pcl::IndicesPtr in(new pcl::Indices(above.begin(), above.end()));
  ror.setIndices(in);
  ror.setRadiusSearch(o.outlier_radius_m);
  ror.setMinNeighborsInRadius(o.outlier_min_neighbours);
  pcl::Indices kept;
  ror.filter(kept);
  return {kept.begin(), kept.end()};
}

// Step 4: Euclidean clusters of the kept points (indices into `cloud`).
std::vector<pcl::PointIndices> Clusters(const Cloud::Ptr& cloud, const std::vector<int>& kept,
                                        const PlantOptions& o) {
  if (kept.empty()) return {};
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(o.cluster_gap_m);
  ec.setMinClusterSize(o.min_cluster_points);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  pcl::IndicesPtr in(new pcl::Indices(kept.begin(), kept.end()));
  ec.setIndices(in);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  return clusters;
}

// Step 4b: each cluster split at its prominent height peaks and the jumps of its top surface
// (plant_split.hpp).
std::vector<pcl::PointIndices> SplitClusters(const Cloud& cloud,
                                             const std::vector<pcl::PointIndices>& clusters,
                                             const Eigen::Vector4d& plane, const PlantOptions& o,
                                             std::size_t* small_points) {
  std::vector<pcl::PointIndices> out;
  for (const pcl::PointIndices& c : clusters) {
    std::vector<Eigen::Vector2d> xy;
    std::vector<double> h;
    for (int i : c.indices) {
      const auto& p = cloud[static_cast<std::size_t>(i)];
      xy.emplace_back(p.x, p.y);
      h.push_back(Distance(plane, p));
    }
    for (const std::vector<int>& peak :
         SplitByPeaks(xy, h, o.grid_m, o.split_persistence_m, o.split_fraction)) {
      std::vector<Eigen::Vector2d> peak_xy;
      std::vector<double> peak_h;
      for (int k : peak) {
        peak_xy.push_back(xy[static_cast<std::size_t>(k)]);
        peak_h.push_back(h[static_cast<std::size_t>(k)]);
      }
      for (const std::vector<int>& part : SplitAtJumps(peak_xy, peak_h, o.grid_m, o.split_jump_m)) {
        if (static_cast<int>(part.size()) < o.min_cluster_points) {
          *small_points += part.size();
          continue;
        }
        pcl::PointIndices piece;
        for (int k : part) {
          const int j = peak[static_cast<std::size_t>(k)];
          piece.indices.push_back(c.indices[static_cast<std::size_t>(j)]);
        }
        out.push_back(std::move(piece));
      }
    }
  }
  return out;
}

Plant PlantOf(const Cloud& cloud, const pcl::PointIndices& c, const Eigen::Vector4d& plane) {
  Plant plant;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (int i : c.indices) {
    const auto& p = cloud[static_cast<std::size_t>(i)];
    sum += Eigen::Vector3d(p.x, p.y, p.z);
    lo = lo.cwiseMin(Eigen::Vector2d(p.x, p.y));
    hi = hi.cwiseMax(Eigen::Vector2d(p.x, p.y));
    plant.height_m = std::max(plant.height_m, Distance(plane, p));
  }
  plant.points = static_cast<int>(c.indices.size());
  plant.centroid = sum / plant.points;
  plant.width_m = (hi - lo).maxCoeff();
  return plant;
}

// Labels the points on or below the plane as ground; returns the others (indices).
std::vector<int> LabelGround(const Cloud& cloud, const PlantOptions& o, PlantResult& r) {
  std::vector<int> above;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (Distance(r.ground_plane, cloud[i]) > o.ransac_threshold_m) {
      above.push_back(static_cast<int>(i));
    } else {
      r.labels[i] = kPlantGround;
      ++r.ground_points;
    }
  }
  return above;
}

// The clusters as plants, but those wider than a plant; returns the points of the wide ones.
std::size_t AddPlants(const Cloud& cloud, const std::vector<pcl::PointIndices>& clusters,
                      const PlantOptions& o, PlantResult& r) {
  std::size_t wide_points = 0;
  for (const pcl::PointIndices& c : clusters) {
    Plant plant = PlantOf(cloud, c, r.ground_plane);
    if (plant.width_m > o.max_plant_width_m) {
      ++r.wide_clusters;
      wide_points += c.indices.size();
      continue;
    }
    plant.id = static_cast<int>(r.plants.size());
    for (int i : c.indices) r.labels[static_cast<std::size_t>(i)] = plant.id;
    r.plants.push_back(plant);
  }
  r.noise_points = r.points.size() - r.ground_points;
  for (const Plant& p : r.plants) r.noise_points -= static_cast<std::size_t>(p.points);
  return wide_points;
}

// Options a config can get wrong beyond their ranges: kConfig naming the key.
void CheckOptions(const PlantOptions& o) {
  auto fail = [](const char* key, const char* what) {
    core::ErrorLocation loc;
    loc.key = key;
    throw core::Error(core::ErrorKind::kConfig, loc, what);
  };
  if (o.spray.valve_offset_m.size() != 2) {
    fail("vegetation.plants.spray.valve_offset_m", "expected [along, across] in m (2 numbers)");
  }
  for (double v : o.spray.valve_offset_m) {
    if (!std::isfinite(v))
      fail("vegetation.plants.spray.valve_offset_m", "expected finite numbers");
  }
  for (double v : o.rows.offsets_m) {
    if (!std::isfinite(v)) fail("vegetation.plants.rows.offsets_m", "expected finite numbers");
  }
}

// Step 5: crop or weed by row membership; spray targets and the plan.
void ClassifyAndPlan(const PlantOptions& o, PlantResult& r) {
  std::vector<Eigen::Vector2d> xy;
  for (const Plant& p : r.plants) xy.push_back(p.centroid.head<2>());
  std::vector<int> row_of;
  std::vector<double> distance;
  r.rows = FindRows(xy, o.rows, &row_of, &distance);
  std::vector<SprayTarget> targets;
  for (std::size_t i = 0; i < r.plants.size(); ++i) {
    Plant& p = r.plants[i];
    p.row = row_of[i];
    p.crop = p.row >= 0;
    p.row_distance_m = distance[i];
    p.spray_target = SprayTargetOf(xy[i], o.spray, o.rows.direction_deg);
    (p.crop ? r.crops : r.weeds) += 1;
    const bool sprayed = o.spray.target == "all" || (o.spray.target == "crop") == p.crop;
    if (!sprayed) continue;
    int valve = p.row;
    if (valve < 0 && !r.rows.empty()) {  // a weed: the valve of the nearest row
      const double u = AlongAcross(xy[i], o.rows.direction_deg).y();
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < r.rows.size(); ++k) {
        if (std::abs(u - r.rows[k].offset_m) < best) {
          best = std::abs(u - r.rows[k].offset_m);
          valve = static_cast<int>(k);
        }
      }
    }
    targets.push_back({valve, p.spray_target});
  }
  r.spray = PlanSpray(r.rows, targets, o.spray, o.rows.direction_deg);
}

// PCL prints its diagnostics (a degenerate RANSAC sample, no model) to stderr; the library
// does not print, and the outcome is reported through PlantResult::status instead. PCL's
// verbosity is process-wide: it is restored on leaving.
class QuietPcl {
 public:
  QuietPcl() : level_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(level_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL level_;
};

std::vector<Eigen::Vector3f> FinitePoints(std::vector<Eigen::Vector3f> points,
                                          core::Logger& logger) {
  const std::size_t n = points.size();
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Eigen::Vector3f& p) { return !p.allFinite(); }),
               points.end());
  if (points.size() < n) {
    logger.Warn("plants: " + std::to_string(n - points.size()) + " non-finite points dropped");
  }
  return points;
}

}  // namespace

PlantResult DetectPlants(std::vector<Eigen::Vector3f> points, const PlantOptions& options,
                         core::Logger& logger) {
  const auto start = std::chrono::steady_clock::now();
  CheckOptions(options);
  const QuietPcl quiet;
  PlantResult r;
  auto finish = [&](std::string status) {
    r.status = std::move(status);
    if (!r.status.empty()) logger.Warn("plants: " + r.status);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return std::move(r);
  };
  points = FinitePoints(std::move(points), logger);
  r.input_points = points.size();
  if (points.empty()) return finish("no points: nothing to detect plants in");
  const Cloud::Ptr cloud = GridFilter(points, options.grid_m);
  for (const auto& p : *cloud) r.points.emplace_back(p.x, p.y, p.z);
  r.labels.assign(r.points.size(), kPlantNoise);
  std::size_t inliers = 0;
  const auto plane = cloud->size() >= 3 ? GroundPlane(cloud, options, &inliers) : std::nullopt;
  const double fraction = static_cast<double>(inliers) / static_cast<double>(cloud->size());
  if (!plane || fraction < options.min_ground_fraction) {
    return finish("no ground plane found (" + std::to_string(inliers) + " of " +
                  std::to_string(cloud->size()) + " gridded points within " +
                  core::FormatDouble(options.ransac_threshold_m) + " m of the best plane within " +
                  core::FormatDouble(options.max_ground_tilt_deg) +
                  " deg of level): plants stand on a ground plane");
  }
  r.ground_plane = *plane;
  r.has_ground = true;
  const std::vector<int> kept = RadiusFilter(cloud, LabelGround(*cloud, options, r), options);
  std::size_t small_points = 0;
  const std::size_t wide_points = AddPlants(
      *cloud, SplitClusters(*cloud, Clusters(cloud, kept, options), *plane, options, &small_points),
      options, r);
  if (r.plants.empty() && r.wide_clusters > 0) {
    return finish("no plants: " + std::to_string(r.wide_clusters) + " cluster(s) of " +
                  std::to_string(wide_points) + " points above the ground are wider than " +
                  core::FormatDouble(options.max_plant_width_m) +
                  " m (a single cluster of everything: not plants on a ground plane, or "
                  "cluster_gap_m too large)");
  }
  if (r.plants.empty()) {
    return finish("no plants: no cluster of at least " +
                  std::to_string(options.min_cluster_points) + " points above the ground plane");
  }
  ClassifyAndPlan(options, r);
  if (r.wide_clusters > 0) {
    logger.Warn("plants: " + std::to_string(r.wide_clusters) + " cluster(s) wider than " +
                core::FormatDouble(options.max_plant_width_m) + " m left out");
  }
  return finish("");
}

std::vector<LayerFigure> PlantFigures(const PlantResult& r) {
  std::vector<LayerFigure> f = {
      {"plants", static_cast<double>(r.plants.size()), "", "plants detected"},
      {"crops", static_cast<double>(r.crops), "", "crop plants (on a row)"},
      {"weeds", static_cast<double>(r.weeds), "", "weeds (off the rows)"},
      {"rows", static_cast<double>(r.rows.size()), "", "crop rows"},
  };
  if (std::isfinite(r.spray.liquid_saving_percent)) {
    f.push_back({"liquid_saving_percent", r.spray.liquid_saving_percent, "%",
                 "liquid saved against continuous spraying along the rows"});
  }
  return f;
}

}  // namespace fieldslam::mappers::vegetation
