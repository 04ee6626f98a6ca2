// physics/lanes.hpp — the number types a law is written over, so one text serves the
// scalar reference and the four-wide kernel (as LAMMPS shares its granular kernels
// between host and accelerated builds).
//
// Promise: V3<T> is a 3-vector of T, where T is double or a GCC/Clang vector of doubles
// (engine/bond_kernel4.hpp); its operations are written out component by component in
// one fixed order, so a law evaluated with T = double and with four lanes computes the
// same expressions in the same order, lane by lane. LaneMath<T> gives the square root and
// the absolute value for T (double here; the vector type specialises it where it is
// defined). Nothing here allocates or branches on values.
#pragma once

#include <cmath>

#include "arenite/math/vec.hpp"

// Instantiated for the four-lane vector type (engine/bond_kernel4.hpp), these templates
// pass and return 32-byte vectors by value; without AVX GCC notes that this ABI changed
// (GCC 4.6). They are inline code of one translation unit, never an interface.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace arenite::physics {

template <class T>
struct V3 {
  T x, y, z;
};

template <class T>
inline V3<T> operator+(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
inline V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
inline V3<T> operator-(const V3<T>& a) {
  return {-a.x, -a.y, -a.z};
}
template <class T>
inline V3<T> operator*(const T& s, const V3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
inline T dot(const V3<T>& a, const V3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Exact conversions between the scalar lane vector and the engine's Vec3.
inline V3<double> lanes(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
inline Vec3 vec3(const V3<double>& v) {
  return Vec3(v.x, v.y, v.z);
}

template <class T>
struct LaneMath;
template <>
struct LaneMath<double> {
  static double sqrt(double x) { return std::sqrt(x); }
  static double abs(double x) { return std::fabs(x); }
};

}  // namespace arenite::physics

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
