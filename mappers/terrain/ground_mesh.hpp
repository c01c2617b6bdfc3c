#pragma once
/// The ground mesh of the orchard paper: a 2-D Delaunay triangulation (CGAL, in x-y) over the
/// mean ground point of each cell of `cell_m`, and the distance of every ground point to it
/// (to the plane of the triangle below the point): MAE and RMSE.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fieldslam::mappers::terrain {

/// A triangle mesh with its fit figures.
struct GroundMesh {
  std::vector<Eigen::Vector3d> vertices;      ///< Mean ground point per cell, m.
  std::vector<std::array<int, 3>> triangles;  ///< Vertex indices, counter-clockwise from above.
  std::size_t points_evaluated = 0;           ///< Ground points inside the mesh.
  double mae_m = 0.0;                         ///< Mean absolute distance to the mesh, m.
  double rmse_m = 0.0;                        ///< Root mean square distance, m.
};

/// Builds the mesh from the selected points (`ground` 1) and measures them against it. Fewer
/// than 3 non-collinear cells give an empty mesh (no triangles, zero figures).
GroundMesh BuildGroundMesh(const std::vector<Eigen::Vector3f>& points,
                           const std::vector<std::uint8_t>& ground, double cell_m);

/// Writes the mesh as a binary PLY (vertex x y z float, face vertex_indices), atomically.
void WriteMeshPly(const std::string& path, const GroundMesh& mesh);

}  // namespace fieldslam::mappers::terrain
