#include "mappers/mapper_registry.hpp"

#include "mappers/point_map/point_map_mapper.hpp"
#include "mappers/semantic/semantic_mapper.hpp"
#include "mappers/terrain/terrain_mapper.hpp"
#include "mappers/vegetation/vegetation_mapper.hpp"
#include "mappers/water/water_mapper.hpp"

namespace fieldslam::mappers {

MapperRegistry DefaultMapperRegistry() {
  MapperRegistry r;
  r.Register(point_map::Module());
  r.Register(water::Module());
  r.Register(semantic::Module());
  r.Register(terrain::Module());
  r.Register(vegetation::Module());
  return r;
}

}  // namespace fieldslam::mappers
