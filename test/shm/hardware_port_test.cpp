// The hardware port: state one way, torques the other, each side refusing a
// mismatched or already-served port.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <string>

#include "amc/shm/hardware_port.hpp"

using namespace amc::shm;
using Port = HardwarePort<10, 3>;

namespace {
std::string port_name(const char* what) { return "/amc_test_" + std::to_string(getpid()) + "_port_" + what; }
}  // namespace

TEST_CASE("state goes from robot to controller, torques back", "[shm][port]") {
  const std::string name = port_name("roundtrip");
  Port robot(name, Port::Side::robot);
  Port controller(name, Port::Side::controller);
  Port::State x;
  Port::Input u;
  std::uint64_t stamp = 0;
  REQUIRE(controller.read_state(x, stamp) == PortRead::none);  // nothing written yet
  REQUIRE(robot.read_command(u, stamp) == PortRead::none);

  Port::State sent = Port::State::LinSpaced(-1.0, 1.0);
  robot.write_state(123456789, sent);
  REQUIRE(controller.read_state(x, stamp) == PortRead::fresh);
  CHECK(x == sent);
  CHECK(stamp == 123456789);

  const Port::Input torque(0.5, -1.25, 2.0);
  controller.write_command(987654321, torque);
  REQUIRE(robot.read_command(u, stamp) == PortRead::fresh);
  CHECK(u == torque);
  CHECK(stamp == 987654321);
  CHECK(robot.peer_alive());
  CHECK(controller.peer_alive());

  // The two slots do not overlap: each side keeps writing while the other's
  // value stays readable (a state slot too small for its header once ran into
  // the command slot, and the robot never saw a torque).
  for (int i = 0; i < 3; ++i) {
    robot.write_state(200 + i, sent * i);
    controller.write_command(300 + i, torque * i);
    robot.write_state(400 + i, sent * (i + 1));
    REQUIRE(robot.read_command(u, stamp) == PortRead::fresh);
    CHECK(u == torque * i);
    CHECK(stamp == static_cast<std::uint64_t>(300 + i));
    REQUIRE(controller.read_state(x, stamp) == PortRead::fresh);
    CHECK(x == sent * (i + 1));
    CHECK(stamp == static_cast<std::uint64_t>(400 + i));
  }
  const PortGeometry g{10, 3};
  CHECK(g.command_offset() >= g.sensor_offset() + sizeof(PortSlotHeader) + (10 + 1) * sizeof(double));
  CHECK(g.segment_bytes() >= g.command_offset() + sizeof(PortSlotHeader) + (3 + 1) * sizeof(double));
}

TEST_CASE("a port slot caught mid-write yields the last good copy", "[shm][port]") {
  const std::string name = port_name("torn");
  Port robot(name, Port::Side::robot);
  Port controller(name, Port::Side::controller);
  robot.write_state(1, Port::State::Constant(1.0));
  Port::State x;
  std::uint64_t stamp = 0;
  REQUIRE(controller.read_state(x, stamp) == PortRead::fresh);
  // Leave the sensor slot odd, as a robot process killed mid-write would.
  Segment raw = Segment::open_read_write(name);
  auto* slot = reinterpret_cast<PortSlotHeader*>(static_cast<unsigned char*>(raw.data()) +
                                                 PortGeometry{10, 3}.sensor_offset());
  slot->seq.store(slot->seq.load() | 1);
  REQUIRE(controller.read_state(x, stamp) == PortRead::last_good);
  CHECK(x == Port::State::Constant(1.0));
  CHECK(stamp == 1);
  // The next write repairs it.
  robot.write_state(2, Port::State::Constant(2.0));
  REQUIRE(controller.read_state(x, stamp) == PortRead::fresh);
  CHECK(x == Port::State::Constant(2.0));
}

TEST_CASE("a port of other dimensions, or one already served, is refused", "[shm][port][errors]") {
  const std::string name = port_name("refuse");
  Port robot(name, Port::Side::robot);
  CHECK_THROWS_WITH((HardwarePort<4, 1>(name, HardwarePort<4, 1>::Side::controller)),
                    name + ": port has nx=10, nu=3; this side needs nx=4, nu=1");
  Port controller(name, Port::Side::controller);
  CHECK_THROWS_WITH(Port(name, Port::Side::controller),
                    name + ": controller side already served by live process " + std::to_string(getpid()));
  CHECK_THROWS_WITH(Port(port_name("missing"), Port::Side::controller),
                    port_name("missing") + ": no such shared-memory segment");
}
