#pragma once
// Mathematical constants shared by the toolkit (std::numbers is C++20; M_PI is POSIX, not C++).

namespace varen::model {

// Pi to double precision (radians of a half turn).
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace varen::model
