#pragma once
// Small 3-vector templated on the scalar type (double or Jet).
#include <array>
#include <cmath>

#include "core/scalar.h"

namespace vg {

template <class T>
struct Vec3 {
  T x{0.0}, y{0.0}, z{0.0};
  Vec3() = default;
  Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  explicit Vec3(T s) : x(s), y(s), z(s) {}
  template <class U>
  requires(!std::is_same_v<T, U>) explicit Vec3(const Vec3<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}

  T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  const T& operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }

  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(const Vec3& o) const { return {x * o.x, y * o.y, z * o.z}; }
  Vec3 operator/(const Vec3& o) const { return {x / o.x, y / o.y, z / o.z}; }
  Vec3 operator*(const T& s) const { return {x * s, y * s, z * s}; }
  Vec3 operator/(const T& s) const {
    T inv = T(1.0) / s;
    return {x * inv, y * inv, z * inv};
  }
  Vec3 operator-() const { return {-x, -y, -z}; }
  Vec3& operator+=(const Vec3& o) { return *this = *this + o; }
  Vec3& operator-=(const Vec3& o) { return *this = *this - o; }
  Vec3& operator*=(const Vec3& o) { return *this = *this * o; }
  Vec3& operator*=(const T& s) { return *this = *this * s; }
};

template <class T>
inline Vec3<T> operator*(const T& s, const Vec3<T>& v) {
  return v * s;
}
template <class T>
inline Vec3<T> operator*(double s, const Vec3<T>& v) requires(!std::is_same_v<T, double>) {
  return v * T(s);
}
template <class T>
inline Vec3<T> operator*(const Vec3<T>& v, double s) requires(!std::is_same_v<T, double>) {
  return v * T(s);
}

template <class T>
inline T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
inline Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
inline T length_squared(const Vec3<T>& a) {
  return dot(a, a);
}
template <class T>
inline T length(const Vec3<T>& a) {
  return sqrt(dot(a, a));
}
template <class T>
inline Vec3<T> normalize(const Vec3<T>& a) {
  return a / length(a);
}

template <class T>
inline Vec3<double> value(const Vec3<T>& v) {
  return {value(v.x), value(v.y), value(v.z)};
}
template <class T>
inline Vec3<T> detach(const Vec3<T>& v) {
  return Vec3<T>(value(v));
}
template <class T>
inline bool has_derivative(const Vec3<T>& v) {
  return has_derivative(v.x) || has_derivative(v.y) || has_derivative(v.z);
}
template <class T>
inline bool all_finite(const Vec3<T>& v) {
  return all_finite(v.x) && all_finite(v.y) && all_finite(v.z);
}
template <class T>
inline T max_component(const Vec3<T>& v) {
  T m = value(v.x) > value(v.y) ? v.x : v.y;
  return value(m) > value(v.z) ? m : v.z;
}

using Vec3d = Vec3<double>;
using Color = Vec3<double>;

struct Vec2d {
  double x = 0, y = 0;
};

}  // namespace vg
