#include <catch2/catch.hpp>

#include <cstdint>
#include <thread>

#include "amc/common/spsc_ring.hpp"

TEST_CASE("SpscRing: FIFO order, full and empty") {
  amc::SpscRing<int> ring(4);
  int v = 0;
  CHECK_FALSE(ring.pop(v));
  for (int i = 0; i < 4; ++i) CHECK(ring.push(i));
  CHECK_FALSE(ring.push(99));  // full: refused, not overwritten
  for (int i = 0; i < 4; ++i) {
    REQUIRE(ring.pop(v));
    CHECK(v == i);
  }
  CHECK_FALSE(ring.pop(v));
  CHECK_THROWS_AS(amc::SpscRing<int>(6), std::invalid_argument);
}

TEST_CASE("SpscRing: two threads see every value once, in order") {
  amc::SpscRing<std::uint64_t> ring(64);
  constexpr std::uint64_t n = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= n;) {
      if (ring.push(i)) ++i;
    }
  });
  std::uint64_t expected = 1, v = 0;
  while (expected <= n) {
    if (ring.pop(v)) {
      REQUIRE(v == expected);
      ++expected;
    }
  }
  producer.join();
  CHECK_FALSE(ring.pop(v));
}
