#include "mappers/terrain/ground_mesh.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "core/atomic_file.hpp"

namespace fieldslam::mappers::terrain {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Projection_traits_xy_3<Kernel>;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Traits>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<Traits, Tds>;

std::int64_t CellKey(const Eigen::Vector3f& p, double cell_m) {
  const std::int64_t cx = static_cast<std::int64_t>(std::floor(p.x() / cell_m));
  const std::int64_t cy = static_cast<std::int64_t>(std::floor(p.y() / cell_m));
  // Shifted as unsigned: a left shift of a negative cell index is undefined behaviour.
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(cx) << 32) ^
                                   (static_cast<std::uint64_t>(cy) & 0xffffffffu));
}

/// Mean selected point per cell (first-seen order); `index` maps a cell key to its mean.
std::vector<Eigen::Vector3d> CellMeans(const std::vector<Eigen::Vector3f>& points,
                                       const std::vector<std::uint8_t>& ground, double cell_m,
                                       std::unordered_map<std::int64_t, std::size_t>& index) {
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!ground[i]) continue;
    const auto [it, added] = index.emplace(CellKey(points[i], cell_m), sum.size());
    if (added) {
      sum.emplace_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    sum[it->second] += points[i].cast<double>();
    ++count[it->second];
  }
  for (std::size_t k = 0; k < sum.size(); ++k) sum[k] /= count[k];
  return sum;
}

/// Distance of p to the plane through the face's vertices.
double PlaneDistance(const Delaunay::Face_handle& f, const Eigen::Vector3d& p) {
  const auto v = [&f](int k) {
    const auto& q = f->vertex(k)->point();
    return Eigen::Vector3d(q.x(), q.y(), q.z());
  };
  const Eigen::Vector3d n = (v(1) - v(0)).cross(v(2) - v(0));
  const double len = n.norm();
  return len > 0 ? std::abs(n.dot(p - v(0))) / len : std::abs(p.z() - v(0).z());
}

}  // namespace

GroundMesh BuildGroundMesh(const std::vector<Eigen::Vector3f>& points,
                           const std::vector<std::uint8_t>& ground, double cell_m) {
  GroundMesh mesh;
  std::unordered_map<std::int64_t, std::size_t> cell_index;
  mesh.vertices = CellMeans(points, ground, cell_m, cell_index);
  if (mesh.vertices.size() < 3) return mesh;
  std::vector<std::pair<Kernel::Point_3, int>> input;
  input.reserve(mesh.vertices.size());
  for (std::size_t k = 0; k < mesh.vertices.size(); ++k) {
    const Eigen::Vector3d& q = mesh.vertices[k];
    input.emplace_back(Kernel::Point_3(q.x(), q.y(), q.z()), static_cast<int>(k));
  }
  Delaunay dt(input.begin(), input.end());
  if (dt.dimension() < 2) return mesh;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
    mesh.triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  // Each point's walk starts at a face of its own cell's vertex: a few steps, in any order.
  std::vector<Delaunay::Face_handle> start(mesh.vertices.size());
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
    start[static_cast<std::size_t>(v->info())] = v->face();
  double sum_abs = 0.0, sum_sq = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!ground[i]) continue;
    const Eigen::Vector3d p = points[i].cast<double>();
    const Delaunay::Face_handle hint = start[cell_index.at(CellKey(points[i], cell_m))];
    const Delaunay::Face_handle f = dt.locate(Kernel::Point_3(p.x(), p.y(), p.z()), hint);
    if (f == Delaunay::Face_handle() || dt.is_infinite(f)) continue;
    const double d = PlaneDistance(f, p);
    sum_abs += d;
    sum_sq += d * d;
    ++mesh.points_evaluated;
  }
  if (mesh.points_evaluated > 0) {
    const double n = static_cast<double>(mesh.points_evaluated);
    mesh.mae_m = sum_abs / n;
    mesh.rmse_m = std::sqrt(sum_sq / n);
  }
  return mesh;
}

void WriteMeshPly(const std::string& path, const GroundMesh& mesh) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment fieldslam terrain mesh\n";
  out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  const auto put = [&out](const void* p, std::size_t n) {
    out.append(static_cast<const char*>(p), n);
  };
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const float xyz[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()),
                          static_cast<float>(v.z())};
    put(xyz, sizeof(xyz));
  }
  for (const auto& t : mesh.triangles) {
    const unsigned char three = 3;
    put(&three, 1);
    put(t.data(), 3 * sizeof(int));
  }
  core::WriteFileAtomically(path, out);
}

}  // namespace fieldslam::mappers::terrain
