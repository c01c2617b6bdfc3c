#include "core/geodesy.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace fieldslam::core {

namespace {
void CheckGeodetic(const Geodetic& g) {
  if (!std::isfinite(g.latitude_deg) || !std::isfinite(g.longitude_deg) ||
      !std::isfinite(g.altitude_m) || std::abs(g.latitude_deg) > 90.0 ||
      std::abs(g.longitude_deg) > 180.0) {
    ThrowInvalidArgument("invalid WGS84 coordinates (lat " + std::to_string(g.latitude_deg) +
                         ", lon " + std::to_string(g.longitude_deg) + ", alt " +
                         std::to_string(g.altitude_m) + ")");
  }
}
}  // namespace

LocalEnuFrame::LocalEnuFrame(const Geodetic& origin) : origin_(origin) {
  CheckGeodetic(origin);
  impl_ = std::make_unique<GeographicLib::LocalCartesian>(origin.latitude_deg, origin.longitude_deg,
                                                          origin.altitude_m);
}

LocalEnuFrame::~LocalEnuFrame() = default;

LocalEnuFrame::LocalEnuFrame(const LocalEnuFrame& other)
    : origin_(other.origin_),
      impl_(std::make_unique<GeographicLib::LocalCartesian>(*other.impl_)) {}

LocalEnuFrame& LocalEnuFrame::operator=(const LocalEnuFrame& other) {
  if (this != &other) {
    origin_ = other.origin_;
    impl_ = std::make_unique<GeographicLib::LocalCartesian>(*other.impl_);
  }
  return *this;
}

Eigen::Vector3d LocalEnuFrame::ToEnu(const Geodetic& g) const {
  CheckGeodetic(g);
  Eigen::Vector3d enu;
  impl_->Forward(g.latitude_deg, g.longitude_deg, g.altitude_m, enu.x(), enu.y(), enu.z());
  return enu;
}

Geodetic LocalEnuFrame::ToGeodetic(const Eigen::Vector3d& enu) const {
  Geodetic g;
  impl_->Reverse(enu.x(), enu.y(), enu.z(), g.latitude_deg, g.longitude_deg, g.altitude_m);
  return g;
}

UtmPosition ToUtm(const Geodetic& g) {
  CheckGeodetic(g);
  UtmPosition u;
  GeographicLib::UTMUPS::Forward(g.latitude_deg, g.longitude_deg, u.zone, u.northern, u.easting_m,
                                 u.northing_m);
  u.altitude_m = g.altitude_m;
  return u;
}

Geodetic FromUtm(const UtmPosition& u) {
  Geodetic g;
  GeographicLib::UTMUPS::Reverse(u.zone, u.northern, u.easting_m, u.northing_m, g.latitude_deg,
                                 g.longitude_deg);
  g.altitude_m = u.altitude_m;
  return g;
}

}  // namespace fieldslam::core
