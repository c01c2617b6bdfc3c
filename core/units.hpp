#pragma once
/// Angle unit conversions (configs and reports speak degrees, the math radians).

#include <cmath>

namespace fieldslam::core {

/// Degrees to radians (evaluated as deg * pi / 180, the order of the hand conversions it
/// replaced, so results are unchanged to the bit).
constexpr double DegToRad(double deg) { return deg * M_PI / 180.0; }
/// Radians to degrees (rad * 180 / pi).
constexpr double RadToDeg(double rad) { return rad * 180.0 / M_PI; }

}  // namespace fieldslam::core
