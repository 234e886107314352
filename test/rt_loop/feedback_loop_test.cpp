// One tick with its I/O: sensor state from the hardware port, schedule step
// from shared memory, torques back into the port; the reader hand-over that
// lets the MPC restart under a running loop.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <memory>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "amc/rt_loop/feedback_loop.hpp"

using namespace amc;
using namespace amc::rt_loop;
using Loop = FeedbackLoop<10, 3>;
using Port = shm::HardwarePort<10, 3>;
using Reader = shm::GainScheduleReader<10, 3>;

namespace {

std::string name(const char* what) { return "/amc_test_" + std::to_string(getpid()) + "_" + what; }

constexpr std::uint64_t kT0 = 10'000'000'000ull;  // 10 s on the monotonic clock

Loop::Controller::Gain lqr_gain() {
  Loop::Controller::Gain g = Loop::Controller::Gain::Zero();
  g(0, 1) = -2.0;  // u_0 = -2 theta_x
  return g;
}

Loop::Controller make_controller() {
  return Loop::Controller({0.1, 0.1}, lqr_gain(), Loop::Controller::Input::Constant(-10),
                          Loop::Controller::Input::Constant(10));
}

// A schedule of 10 steps of 20 ms from start_ns with u = [1 2 3] + 3 theta_x.
void publish_schedule(shm::GainScheduleWriter& w, std::uint64_t id, std::uint64_t start_ns, std::uint64_t now_ns) {
  std::vector<double> gains(10 * 3 * 11, 0.0), states(10 * 10, 0.0);
  for (int k = 0; k < 10; ++k) {
    double* g = gains.data() + k * 33;  // row-major 3 x 11
    g[0] = 1;
    g[11] = 2;
    g[22] = 3;
    g[1] = 3.0;  // row 0, column of theta_x
  }
  w.publish({id, start_ns, 0.02, 10}, gains.data(), states.data(), now_ns);
}

}  // namespace

TEST_CASE("feedback loop: hold without a sensor state, LQR without a schedule, MPC with one") {
  const std::string port_name = name("loop_port"), gains_name = name("loop_gains");
  Port robot(port_name, Port::Side::robot);
  Port port(port_name, Port::Side::controller);
  Loop::Controller controller = make_controller();
  ReaderHandover<Reader> schedules;
  Loop loop(controller, port, schedules, 0.02);

  Port::Input u;
  std::uint64_t stamp = 0;
  Loop::Record r = loop.tick(kT0);
  CHECK(r.mode == ControlMode::hold);
  CHECK(r.fallback == control::Fallback::state_stale);
  CHECK(r.state_stamp_ns == 0);
  REQUIRE(robot.read_command(u, stamp) == shm::PortRead::fresh);
  CHECK(u.isZero());
  CHECK(stamp == kT0);

  Port::State x = Port::State::Zero();
  x(0) = 0.1;
  robot.write_state(kT0 + 4'000'000, x);
  r = loop.tick(kT0 + 5'000'000);
  CHECK(r.mode == ControlMode::lqr);
  CHECK(r.fallback == control::Fallback::no_schedule);
  CHECK(r.u[0] == Approx(-0.2));
  CHECK(r.x[0] == 0.1);
  CHECK(r.state_stamp_ns == kT0 + 4'000'000);

  shm::GainScheduleWriter writer(gains_name, {10, 3, 50});
  publish_schedule(writer, 7, kT0 + 5'000'000, kT0 + 5'000'000);
  schedules.offer(std::make_unique<Reader>(gains_name, shm::Interpolation::linear));
  robot.write_state(kT0 + 9'000'000, x);
  r = loop.tick(kT0 + 10'000'000);
  CHECK(r.mode == ControlMode::mpc);
  CHECK(r.fallback == control::Fallback::none);
  CHECK(r.schedule_id == 7);
  CHECK(r.u[0] == Approx(1.3));
  CHECK(r.u[1] == Approx(2.0));
  CHECK(r.u[2] == Approx(3.0));
  REQUIRE(robot.read_command(u, stamp) == shm::PortRead::fresh);
  CHECK(u(0) == Approx(1.3));

  // The robot side stops writing: after sensor_timeout_s the loop holds.
  r = loop.tick(kT0 + 9'000'000 + 20'000'001);
  CHECK(r.mode == ControlMode::hold);
  CHECK(r.fallback == control::Fallback::state_stale);
  // A state stamped in the future beyond the timeout is no better.
  robot.write_state(kT0 + 200'000'000, x);
  r = loop.tick(kT0 + 100'000'000);
  CHECK(r.fallback == control::Fallback::state_stale);
}

TEST_CASE("feedback loop: a tick allocates nothing") {
  const std::string port_name = name("alloc_port"), gains_name = name("alloc_gains");
  Port robot(port_name, Port::Side::robot);
  Port port(port_name, Port::Side::controller);
  Loop::Controller controller = make_controller();
  ReaderHandover<Reader> schedules;
  shm::GainScheduleWriter writer(gains_name, {10, 3, 50});
  publish_schedule(writer, 1, kT0, kT0);
  schedules.offer(std::make_unique<Reader>(gains_name, shm::Interpolation::linear));
  Loop loop(controller, port, schedules, 0.02);
  robot.write_state(kT0, Port::State::Constant(0.01));
  loop.tick(kT0);
  const auto before = amc::test::allocations();
  for (int i = 0; i < 100; ++i) {
    robot.write_state(kT0 + i * 1'000'000ull, Port::State::Constant(0.01));
    const Loop::Record r = loop.tick(kT0 + i * 1'000'000ull);
    REQUIRE(r.mode == ControlMode::mpc);
  }
  CHECK(amc::test::allocations() == before);
}

TEST_CASE("reader hand-over: old readers live until the RT side has moved to the newest") {
  struct Dummy {
    int id;
  };
  ReaderHandover<Dummy> h;
  CHECK(h.acquire() == nullptr);
  h.offer(std::make_unique<Dummy>(Dummy{1}));
  Dummy* first = h.acquire();
  REQUIRE(first != nullptr);
  CHECK(first->id == 1);
  h.offer(std::make_unique<Dummy>(Dummy{2}));
  h.offer(std::make_unique<Dummy>(Dummy{3}));
  h.collect();
  CHECK(h.retired() == 2);  // the RT side still holds reader 1
  CHECK(first->id == 1);    // (still alive: ASan would object otherwise)
  Dummy* third = h.acquire();
  CHECK(third->id == 3);
  h.collect();
  CHECK(h.retired() == 0);
  CHECK(h.newest() == third);
}
