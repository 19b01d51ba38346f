// 2D geometry in the simulator's global frame (SPEC.md section 1): x toward the right goal,
// y "down" on the monitor, angle 0 = +x, positive angles rotate +x toward +y.
#pragma once

#include <cmath>
#include <numbers>

namespace mimic {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kEps = 1e-10;

constexpr double Deg2Rad(double deg) { return deg * (kPi / 180.0); }
constexpr double Rad2Deg(double rad) { return rad * (180.0 / kPi); }

// Maps to (-pi, pi].
inline double NormalizeRad(double a) {
  if (a > -kPi && a <= kPi) return a;
  a = std::fmod(a, 2.0 * kPi);
  if (a > kPi) a -= 2.0 * kPi;
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// Maps to (-180, 180].
inline double NormalizeDeg(double a) {
  if (a > -180.0 && a <= 180.0) return a;
  a = std::fmod(a, 360.0);
  if (a > 180.0) a -= 360.0;
  if (a <= -180.0) a += 360.0;
  return a;
}

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  constexpr Vec2() = default;
  constexpr Vec2(double x_, double y_) : x(x_), y(y_) {}

  static Vec2 Polar(double r, double theta_rad) {
    return {r * std::cos(theta_rad), r * std::sin(theta_rad)};
  }

  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr Vec2 operator/(double s) const { return {x / s, y / s}; }
  constexpr Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  constexpr Vec2& operator-=(Vec2 o) { x -= o.x; y -= o.y; return *this; }
  constexpr Vec2& operator*=(double s) { x *= s; y *= s; return *this; }
  constexpr bool operator==(const Vec2&) const = default;

  constexpr double Dot(Vec2 o) const { return x * o.x + y * o.y; }
  constexpr double Cross(Vec2 o) const { return x * o.y - y * o.x; }
  constexpr double SquaredLength() const { return x * x + y * y; }
  double Length() const { return std::sqrt(x * x + y * y); }
  // Direction in radians, atan2(y, x); 0 for the zero vector.
  double Angle() const { return (x == 0.0 && y == 0.0) ? 0.0 : std::atan2(y, x); }
  double DistanceTo(Vec2 o) const { return (*this - o).Length(); }
  // Rotated by `theta_rad` (positive = toward +y).
  Vec2 Rotated(double theta_rad) const {
    const double c = std::cos(theta_rad), s = std::sin(theta_rad);
    return {x * c - y * s, x * s + y * c};
  }
  // Scaled to length `len`; the zero vector stays zero.
  Vec2 WithLength(double len) const {
    const double l = Length();
    return l > 0.0 ? *this * (len / l) : Vec2{};
  }
};

inline Vec2 operator*(double s, Vec2 v) { return v * s; }

}  // namespace mimic
