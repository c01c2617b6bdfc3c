#include "mappers/point_map/point_map_mapper.hpp"

namespace fieldslam::mappers::point_map {

MapperModule Module() {
  return {"point_map",
          "global voxel-downsampled map of the keyframes' deskewed scans",
          {core::SectionSpec::Of<PointMapOptions>(
              "point_map", "point_map mapper: voxel map of the keyframes' scans")},
          [](const MapperSetup& s) {
            PointMapOptions o;
            s.load_section("point_map", core::VisitOf(o));
            return std::make_unique<PointMapMapper>(o, s.logger);
          }};
}

}  // namespace fieldslam::mappers::point_map
