#include "mappers/water/water_mapper.hpp"

namespace fieldslam::mappers::water {

MapperModule Module() {
  return {"water",
          "canal water surface, floating obstacles, width/height profile and path",
          {core::SectionSpec::Of<WaterLayerOptions>(
              "water",
              "water mapper: canal water surface, obstacles, width/height profile, path "
              "(irrigation paper, section III; its parameter names)")},
          [](const MapperSetup& s) {
            WaterLayerOptions o;
            s.load_section("water", core::VisitOf(o));
            return std::make_unique<WaterMapper>(o, s.logger);
          }};
}

}  // namespace fieldslam::mappers::water
