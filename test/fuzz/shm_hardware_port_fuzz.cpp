// The hardware port between the robot (amc-sim, a driver) and the RT loop.
// Whatever the bytes, opening either side refuses with ShmError or its
// reads answer with a verified copy, the last good one or none.
#include "amc/shm/hardware_port.hpp"
#include "shm_fuzz.hpp"

namespace {
using namespace amc;
constexpr int NX = 10, NU = 3;
using Port = shm::HardwarePort<NX, NU>;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string name = fuzz::segment_name("port");
  fuzz::Bytes in(data, size);
  const auto options = in.take<std::uint8_t>();
  const auto new_size = in.take<std::uint32_t>();
  {
    Port robot(name, Port::Side::robot, {}, false);
    robot.write_state(1000, Port::State::Constant(0.5));
    Port controller(name, Port::Side::controller, {}, false);
    controller.write_command(2000, Port::Input::Constant(-1.0));
  }
  fuzz::resize(name, (options & 1) ? new_size : 0);
  fuzz::damage(name, in);
  try {
    // The controller side opens what the robot side left; or a new robot side takes it over.
    const auto side = (options & 2) ? Port::Side::robot : Port::Side::controller;
    Port port(name, side, {}, false);
    Port::State x;
    Port::Input u;
    std::uint64_t stamp = 0;
    for (int i = 0; i < 2; ++i) {
      (void)port.read_state(x, stamp);
      (void)port.read_command(u, stamp);
    }
    (void)port.peer_alive();
  } catch (const shm::ShmError&) {
  }
  shm::Segment::remove(name);
  return 0;
}
