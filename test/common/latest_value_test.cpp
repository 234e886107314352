#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <thread>
#include <vector>

#include "amc/common/latest_value.hpp"

namespace {
// A value whose parts must agree: a torn copy shows as a mismatch.
struct Sample {
  std::uint64_t n = 0;
  std::vector<std::uint64_t> copies;  // n repeated; a vector so a tear could also crash
};
}  // namespace

TEST_CASE("LatestValue hands over the newest value and says when there is none", "[latest_value]") {
  amc::LatestValue<int> v;
  int out = -1;
  REQUIRE_FALSE(v.has_value());
  REQUIRE_FALSE(v.take_new(out));
  REQUIRE(out == -1);
  v.publish(1);
  v.publish(2);
  REQUIRE(v.take_new(out));
  REQUIRE(out == 2);  // 1 was overwritten before it was consumed
  REQUIRE_FALSE(v.take_new(out));
  REQUIRE(v.has_value());
  REQUIRE(v.front() == 2);
  // A producer that declines to fill publishes nothing.
  REQUIRE_FALSE(v.produce([](int& slot) {
    slot = 99;
    return false;
  }));
  REQUIRE_FALSE(v.take_new(out));
  v.publish(3);
  REQUIRE(v.take_new(out));
  REQUIRE(out == 3);
}

TEST_CASE("LatestValue never yields a torn or older value across threads", "[latest_value]") {
  amc::LatestValue<Sample> v;
  constexpr std::uint64_t kCount = 200000;
  std::atomic<bool> done{false};
  // Two producers, as DDS may deliver on two receive threads; each publishes
  // its own increasing sequence (even and odd numbers).
  auto produce = [&](std::uint64_t first) {
    for (std::uint64_t n = first; n < kCount; n += 2) {
      v.produce([&](Sample& s) {
        s.n = n;
        s.copies.assign(8, n);
        return true;
      });
    }
  };
  std::thread even(produce, 0), odd(produce, 1);
  std::uint64_t torn = 0, backwards = 0, seen = 0;
  std::array<std::int64_t, 2> last{-1, -1};
  std::thread consumer([&] {
    Sample s;
    while (!done.load()) {
      if (!v.take_new(s)) continue;
      ++seen;
      for (auto c : s.copies) torn += (c != s.n);
      auto& l = last[s.n % 2];
      if (static_cast<std::int64_t>(s.n) <= l) ++backwards;
      l = static_cast<std::int64_t>(s.n);
    }
  });
  even.join();
  odd.join();
  done = true;
  consumer.join();
  Sample s;
  if (v.take_new(s)) ++seen;
  REQUIRE(torn == 0);
  REQUIRE(backwards == 0);
  REQUIRE(seen > 0);
}
