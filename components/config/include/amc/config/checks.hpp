// Value checks for TableReader: small callables that return nothing when a
// value is acceptable and the problem ("must be in [0, 232], got 400") when
// it is not. The reader prefixes the position and the key.
//
// Any callable `std::optional<std::string>(const T&)` is a check, so a loader
// can write its own lambda; satisfies() covers the common case.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace amc::config {

template <class C, class T>
concept CheckOf = std::is_invocable_r_v<std::optional<std::string>, const C&, const T&>;

namespace detail {

// Values as they would be written in TOML, so messages quote the file back.
std::string format_value(bool value);
std::string format_value(std::int64_t value);
std::string format_value(std::uint64_t value);
std::string format_value(double value);  // shortest text that reads back exactly; nan, inf, -inf
std::string format_value(std::string_view value);  // quoted, with TOML escapes

template <class T>
std::string describe(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    return format_value(value);
  } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    return format_value(static_cast<std::int64_t>(value));
  } else if constexpr (std::is_integral_v<T>) {
    return format_value(static_cast<std::uint64_t>(value));
  } else if constexpr (std::is_floating_point_v<T>) {
    return format_value(static_cast<double>(value));
  } else {
    return format_value(std::string_view(value));
  }
}

// Comparisons across integer and floating-point types without sign-compare
// surprises. Written as "a >= b" / "a > b" so NaN never passes a bound.
template <class A, class B>
constexpr bool greater_equal(A a, B b) {
  if constexpr (std::is_integral_v<A> && std::is_integral_v<B>) {
    return std::cmp_greater_equal(a, b);
  } else {
    return static_cast<double>(a) >= static_cast<double>(b);
  }
}

template <class A, class B>
constexpr bool greater(A a, B b) {
  if constexpr (std::is_integral_v<A> && std::is_integral_v<B>) {
    return std::cmp_greater(a, b);
  } else {
    return static_cast<double>(a) > static_cast<double>(b);
  }
}

template <class T>
inline constexpr bool is_number_v = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

}  // namespace detail

enum class Bound { inclusive, exclusive };

// lo <= v <= hi by default; either end may be exclusive.
// Message: "must be in [lo, hi], got v" ("(" / ")" for exclusive ends).
template <class L, class H>
struct InRange {
  L lo;
  H hi;
  Bound lo_bound;
  Bound hi_bound;

  template <class T>
    requires detail::is_number_v<T>
  std::optional<std::string> operator()(const T& value) const {
    const bool above_lo = lo_bound == Bound::inclusive ? detail::greater_equal(value, lo)
                                                       : detail::greater(value, lo);
    const bool below_hi = hi_bound == Bound::inclusive ? detail::greater_equal(hi, value)
                                                       : detail::greater(hi, value);
    if (above_lo && below_hi) return std::nullopt;
    return std::string("must be in ") + (lo_bound == Bound::inclusive ? "[" : "(") +
           detail::describe(lo) + ", " + detail::describe(hi) +
           (hi_bound == Bound::inclusive ? "]" : ")") + ", got " + detail::describe(value);
  }
};

template <class L, class H>
  requires detail::is_number_v<L> && detail::is_number_v<H>
constexpr InRange<L, H> in_range(L lo, H hi, Bound lo_bound = Bound::inclusive,
                                 Bound hi_bound = Bound::inclusive) {
  return {lo, hi, lo_bound, hi_bound};
}

// One-sided bound. Message: "must be > 0, got -1".
enum class Relation { greater, greater_equal, less, less_equal };

template <class B>
struct Compared {
  B bound;
  Relation relation;

  template <class T>
    requires detail::is_number_v<T>
  std::optional<std::string> operator()(const T& value) const {
    bool ok = false;
    const char* symbol = "";
    switch (relation) {
      case Relation::greater: ok = detail::greater(value, bound); symbol = ">"; break;
      case Relation::greater_equal: ok = detail::greater_equal(value, bound); symbol = ">="; break;
      case Relation::less: ok = detail::greater(bound, value); symbol = "<"; break;
      case Relation::less_equal: ok = detail::greater_equal(bound, value); symbol = "<="; break;
    }
    if (ok) return std::nullopt;
    return std::string("must be ") + symbol + " " + detail::describe(bound) + ", got " +
           detail::describe(value);
  }
};

template <class B> requires detail::is_number_v<B>
constexpr Compared<B> greater_than(B bound) { return {bound, Relation::greater}; }
template <class B> requires detail::is_number_v<B>
constexpr Compared<B> at_least(B bound) { return {bound, Relation::greater_equal}; }
template <class B> requires detail::is_number_v<B>
constexpr Compared<B> less_than(B bound) { return {bound, Relation::less}; }
template <class B> requires detail::is_number_v<B>
constexpr Compared<B> at_most(B bound) { return {bound, Relation::less_equal}; }
constexpr Compared<int> positive() { return {0, Relation::greater}; }
constexpr Compared<int> non_negative() { return {0, Relation::greater_equal}; }

// A string from a fixed set (an enum in the file).
// Message: `must be one of "debug", "info", got "verbose"`.
struct OneOf {
  std::vector<std::string> allowed;
  std::optional<std::string> operator()(const std::string& value) const;
};
OneOf one_of(std::initializer_list<std::string_view> allowed);

// Strings (and arrays read whole): "must not be empty".
struct NonEmpty {
  template <class T>
  std::optional<std::string> operator()(const T& value) const {
    if (!value.empty()) return std::nullopt;
    return std::string("must not be empty");
  }
};
constexpr NonEmpty non_empty() { return {}; }

// "must be at most 63 characters long, got 70"; counts bytes, which is what
// bounded IDL strings and POSIX names limit.
struct MaxLength {
  std::size_t max;
  std::optional<std::string> operator()(const std::string& value) const;
};
constexpr MaxLength max_length(std::size_t max) { return {max}; }

// A custom predicate; the message says what is required and the value is
// appended: satisfies(is_name, "must contain only a-z, 0-9 and _") gives
// `must contain only a-z, 0-9 and _, got "Ballbot"`.
template <class P>
struct Satisfies {
  P predicate;
  std::string message;

  template <class T>
    requires std::is_invocable_r_v<bool, const P&, const T&>
  std::optional<std::string> operator()(const T& value) const {
    if (predicate(value)) return std::nullopt;
    return message + ", got " + detail::describe(value);
  }
};
template <class P>
Satisfies<P> satisfies(P predicate, std::string message) {
  return {std::move(predicate), std::move(message)};
}

// Number of elements an array must have.
// Messages: "must have 3 elements, got 2", "must have at least 1 element, got 0",
// "must have at most 8 elements, got 9", "must have 2 to 5 elements, got 7".
struct Length {
  std::size_t min = 0;
  std::size_t max = std::numeric_limits<std::size_t>::max();

  static constexpr Length any() { return {}; }
  static constexpr Length exactly(std::size_t n) { return {n, n}; }
  static constexpr Length at_least(std::size_t n) { return {n, std::numeric_limits<std::size_t>::max()}; }
  static constexpr Length at_most(std::size_t n) { return {0, n}; }
  static constexpr Length between(std::size_t lo, std::size_t hi) { return {lo, hi}; }

  std::optional<std::string> operator()(std::size_t count) const;
};

}  // namespace amc::config
