#pragma once

// Four doubles computed as one: the scalar type of batched model evaluations,
// one lane per time step. Straight-line model code instantiated with Lanes
// runs four independent evaluations with one AVX2 instruction per operation,
// where the scalar code is limited by its dependency chains (about two
// operations per cycle). The linearization of iLQG evaluates the model at
// every step of the horizon independently, so it fills the lanes with four
// steps.
//
// A lane computes what the scalar code computes with the same operations in
// the same order; the results agree to rounding (the compiler may fuse a
// multiply and an add into one FMA in one form and not in the other). sin and
// cos are the C library's, lane by lane.
//
// LaneMatrix<R, C> is a row-major R x C array of Lanes with the element
// access of an Eigen matrix (m(i, j), v(i), v[i]), so that the same generated
// model code takes either. Its element type is a parameter: with
// CountedDouble (amc/model/operation_count.hpp) the same code counts its own
// operations.

#include <cmath>

namespace amc::model {

struct Lanes {
  static constexpr int size = 4;
  using Native = double __attribute__((vector_size(4 * sizeof(double))));
  Native v;

  Lanes() = default;
  // Implicit: constants and literals of model code broadcast to all lanes.
  Lanes(double d) : v{d, d, d, d} {}
  explicit Lanes(const Native& n) : v(n) {}
  double operator[](int lane) const { return v[lane]; }
  void set(int lane, double value) { v[lane] = value; }

  Lanes& operator+=(const Lanes& b) { v += b.v; return *this; }
  Lanes& operator-=(const Lanes& b) { v -= b.v; return *this; }
  Lanes& operator*=(const Lanes& b) { v *= b.v; return *this; }
};

inline Lanes operator+(const Lanes& a, const Lanes& b) { return Lanes(a.v + b.v); }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return Lanes(a.v - b.v); }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return Lanes(a.v * b.v); }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return Lanes(a.v / b.v); }
inline Lanes operator-(const Lanes& a) { return Lanes(-a.v); }
inline Lanes operator+(const Lanes& a, double b) { return Lanes(a.v + b); }
inline Lanes operator-(const Lanes& a, double b) { return Lanes(a.v - b); }
inline Lanes operator*(const Lanes& a, double b) { return Lanes(a.v * b); }
inline Lanes operator/(const Lanes& a, double b) { return Lanes(a.v / b); }
inline Lanes operator+(double a, const Lanes& b) { return Lanes(a + b.v); }
inline Lanes operator-(double a, const Lanes& b) { return Lanes(a - b.v); }
inline Lanes operator*(double a, const Lanes& b) { return Lanes(a * b.v); }
inline Lanes operator/(double a, const Lanes& b) { return Lanes(a / b.v); }

// Found by argument-dependent lookup from model code that says sin(x), with
// std::sin in scope for doubles.
inline Lanes sin(const Lanes& a) {
  return Lanes(Lanes::Native{std::sin(a.v[0]), std::sin(a.v[1]), std::sin(a.v[2]), std::sin(a.v[3])});
}
inline Lanes cos(const Lanes& a) {
  return Lanes(Lanes::Native{std::cos(a.v[0]), std::cos(a.v[1]), std::cos(a.v[2]), std::cos(a.v[3])});
}

template <int R, int C, class T = Lanes>
struct LaneMatrix {
  static constexpr int rows = R;
  static constexpr int cols = C;
  T data[R * C];

  T& operator()(int i, int j) { return data[i * C + j]; }
  const T& operator()(int i, int j) const { return data[i * C + j]; }
  // Vectors (one column): v(i), v[i].
  T& operator()(int i) { return data[i]; }
  const T& operator()(int i) const { return data[i]; }
  T& operator[](int i) { return data[i]; }
  const T& operator[](int i) const { return data[i]; }

  // Lane `lane` of each element from / into an Eigen matrix of the same shape.
  template <class Matrix>
  void set_lane(int lane, const Matrix& m) {
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) (*this)(i, j).set(lane, m(i, j));
  }
  template <class Matrix>
  void get_lane(int lane, Matrix& m) const {
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) m(i, j) = (*this)(i, j)[lane];
  }
};

}  // namespace amc::model
