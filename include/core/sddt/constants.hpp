#pragma once
// Mathematical constants shared by every room (C++17 has no std::numbers).

namespace sddt {

inline constexpr double kPi = 3.14159265358979323846264338327950288;
inline constexpr double kTwoPi = 6.28318530717958647692528676655900577;

}  // namespace sddt
