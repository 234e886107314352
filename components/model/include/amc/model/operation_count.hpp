#pragma once

// Counting the floating-point operations of straight-line model code: code
// written over a scalar type (the generated model functions, LaneLdlt, a
// model's lane evaluation) instantiated with CountedDouble counts every
// addition, subtraction, multiplication, division and negation it executes,
// and every sin and cos apart. amc-bench divides such counts by measured
// times (GFLOP/s). A fused multiply-add counts as two operations, as it does
// in a peak figure.

#include <cmath>

namespace amc::model {

struct OperationCount {
  long flops = 0;           // + - * / and negation
  long transcendental = 0;  // sin, cos
};

// The counter of the calling thread; reset it, run the code, read it.
inline OperationCount& operation_counter() {
  thread_local OperationCount count;
  return count;
}

struct CountedDouble {
  double v = 0.0;
  CountedDouble() = default;
  CountedDouble(double d) : v(d) {}  // implicit, as Lanes: constants and literals of model code

  CountedDouble& operator+=(const CountedDouble& b) { return count(v += b.v); }
  CountedDouble& operator-=(const CountedDouble& b) { return count(v -= b.v); }
  CountedDouble& operator*=(const CountedDouble& b) { return count(v *= b.v); }

 private:
  CountedDouble& count(double) {
    ++operation_counter().flops;
    return *this;
  }
};

inline CountedDouble counted(double d) {
  ++operation_counter().flops;
  return CountedDouble(d);
}
inline CountedDouble operator+(const CountedDouble& a, const CountedDouble& b) { return counted(a.v + b.v); }
inline CountedDouble operator-(const CountedDouble& a, const CountedDouble& b) { return counted(a.v - b.v); }
inline CountedDouble operator*(const CountedDouble& a, const CountedDouble& b) { return counted(a.v * b.v); }
inline CountedDouble operator/(const CountedDouble& a, const CountedDouble& b) { return counted(a.v / b.v); }
inline CountedDouble operator-(const CountedDouble& a) { return counted(-a.v); }
inline CountedDouble operator+(const CountedDouble& a, double b) { return counted(a.v + b); }
inline CountedDouble operator-(const CountedDouble& a, double b) { return counted(a.v - b); }
inline CountedDouble operator*(const CountedDouble& a, double b) { return counted(a.v * b); }
inline CountedDouble operator/(const CountedDouble& a, double b) { return counted(a.v / b); }
inline CountedDouble operator+(double a, const CountedDouble& b) { return counted(a + b.v); }
inline CountedDouble operator-(double a, const CountedDouble& b) { return counted(a - b.v); }
inline CountedDouble operator*(double a, const CountedDouble& b) { return counted(a * b.v); }
inline CountedDouble operator/(double a, const CountedDouble& b) { return counted(a / b.v); }

inline CountedDouble sin(const CountedDouble& a) {
  ++operation_counter().transcendental;
  return CountedDouble(std::sin(a.v));
}
inline CountedDouble cos(const CountedDouble& a) {
  ++operation_counter().transcendental;
  return CountedDouble(std::cos(a.v));
}

}  // namespace amc::model
