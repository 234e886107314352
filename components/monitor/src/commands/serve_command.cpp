// amc-monitor serve: a Foxglove WebSocket server (FoxgloveServer) with every
// AMC topic as a channel (CDR as received, the OMG IDL schema of its type)
// and two views made from them (LiveViews): the robot's 3D scene and a plot
// channel.
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <amc/msg/idl_schemas.hpp>
#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/dds/topics.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/monitor/foxglove_server.hpp"
#include "amc/monitor/live_views.hpp"
#include "amc/process/node.hpp"

namespace amc::monitor {

namespace {

std::int64_t clock_ns(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

int serve_command(int argc, const char* const* argv) {
  process::CommandLine cl(
      "amc-monitor serve",
      "Serves the running system to Foxglove (or any client of the Foxglove WebSocket protocol, subprotocol\n"
      "foxglove.websocket.v1): every AMC topic of the configured robot as a channel (CDR payloads as received,\n"
      "the type's OMG IDL as schema), plus PREFIX/view/scene (foxglove.SceneUpdate, JSON: the robot at its\n"
      "measured state, the goal, the MPC's predicted path) and PREFIX/view/plot (JSON: tilt, inputs, mode,\n"
      "horizon, solve time, prediction error, distance to the goal; one per measured state). Message times are\n"
      "receive times on the wall clock (CLOCK_REALTIME). Open ws://ADDRESS:PORT in Foxglove; the layout\n"
      "tools/foxglove/ballbot_layout.json shows the scene and the plots. Ends after --duration or at SIGINT/SIGTERM.");
  add_system_option(cl);
  cl.option("--robot", "FILE", "robot file (how to draw it); default: the system file's robot_file", "")
      .option("--address", "IP", "the address to listen on (0.0.0.0: every interface)", "127.0.0.1")
      .option("--port", "N", "the TCP port; 0: any free one (the first line says which)", "8765")
      .numeric(0, 65535)
      .option("--scene-hz", "HZ", "scene updates per second at most (each carries the predicted path)", "30")
      .numeric(0.1, 1000)
      .option("--duration", "S", "stop after S seconds; 0: at SIGINT/SIGTERM", "0")
      .numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  if (cl.number("--port") != std::floor(cl.number("--port"))) {
    log::error("serve: --port must be a whole number, not ", cl.get("--port"));
    return process::exit_usage;
  }
  std::shared_ptr<const robots::RobotDescription> robot;
  try {
    robot = robots::load_description(process::robot_file(*system, cl.get("--robot")));
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  const std::string prefix = system->dds.topic_prefix;

  // The channels: the AMC topics in their table's order, then the two views.
  std::vector<FoxgloveChannel> channels;
  for (const TopicEntry& t : amc_topics()) {
    channels.push_back({static_cast<std::uint32_t>(channels.size() + 1), prefix + "/" + std::string(t.name), "cdr",
                        t.type_name, std::string(msg::idl_schema_of(t.type_name)), "omgidl"});
  }
  LiveViews views(robot);
  const std::uint32_t scene_channel = static_cast<std::uint32_t>(channels.size() + 1);
  channels.push_back({scene_channel, prefix + "/view/scene", "json", "foxglove.SceneUpdate", LiveViews::scene_schema(),
                      "jsonschema"});
  const std::uint32_t plot_channel = static_cast<std::uint32_t>(channels.size() + 1);
  channels.push_back({plot_channel, prefix + "/view/plot", "json", "amc.Plot", views.plot_schema(), "jsonschema"});

  FoxgloveServer::Settings settings;
  settings.address = cl.get("--address");
  settings.port = static_cast<std::uint16_t>(cl.number("--port"));
  settings.name = "amc-monitor serve (" + prefix + ", " + std::string(robot->kind()) + ")";
  std::unique_ptr<FoxgloveServer> server;
  try {
    server = std::make_unique<FoxgloveServer>(settings, channels);
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  std::printf("serving %zu channels on ws://%s:%u (%.*s)\n", channels.size(), settings.address.c_str(),
              static_cast<unsigned>(server->port()), static_cast<int>(kFoxgloveSubprotocol.size()),
              kFoxgloveSubprotocol.data());
  std::fflush(stdout);

  // Receive times on the wall clock, as Foxglove shows them.
  const std::int64_t realtime_minus_monotonic = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
  const auto wall = [&](std::uint64_t monotonic_ns) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(monotonic_ns) + realtime_minus_monotonic);
  };
  const std::uint64_t scene_period_ns = static_cast<std::uint64_t>(1e9 / cl.number("--scene-hz"));
  const TopicEntry* state_topic = find_topic(dds::topics::state.name, prefix);
  const TopicEntry* input_topic = find_topic(dds::topics::applied_input.name, prefix);
  const TopicEntry* status_topic = find_topic(dds::topics::mpc_status.name, prefix);
  const TopicEntry* settings_topic = find_topic(dds::topics::mpc_settings.name, prefix);

  dds::Participant participant(process::dds_settings(*system, cl), "amc-monitor");
  std::mutex views_mutex;  // the taps call back on several DDS threads
  std::uint64_t last_scene_ns = 0;
  TapOptions options;
  options.keep_all = true;
  options.serialize = true;
  std::vector<std::unique_ptr<Tap>> taps;
  const std::vector<TopicEntry>& topics = amc_topics();
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const std::uint32_t channel = static_cast<std::uint32_t>(i + 1);
    taps.push_back(topics[i].make_tap(participant, options, [&, channel](const TapSample& s) {
      const std::uint64_t t = wall(s.recv_ns);
      server->publish(channel, t, s.cdr);
      if (s.topic != state_topic && s.topic != input_topic && s.topic != status_topic && s.topic != settings_topic) {
        return;
      }
      std::string plot, scene;
      {
        std::lock_guard lock(views_mutex);
        if (s.topic == state_topic) {
          views.on_state(*static_cast<const msg::State*>(s.message));
          plot = views.plot_sample();
          if (s.recv_ns >= last_scene_ns + scene_period_ns) {
            last_scene_ns = s.recv_ns;
            scene = views.scene_update(t);
          }
        } else if (s.topic == input_topic) {
          views.on_applied_input(*static_cast<const msg::AppliedInput*>(s.message));
        } else if (s.topic == status_topic) {
          views.on_mpc_status(*static_cast<const msg::MpcStatus*>(s.message));
        } else {
          views.on_mpc_settings(*static_cast<const msg::MpcSettings*>(s.message));
        }
      }
      if (!plot.empty()) server->publish(plot_channel, t, bytes_of(plot));
      if (!scene.empty()) server->publish(scene_channel, t, bytes_of(scene));
    }));
  }
  const std::uint64_t end = end_after(cl.number("--duration"));
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(10)) && !past(end)) {
  }
  taps.clear();  // no callback runs after this
  const FoxgloveServer::Counters c = server->counters();
  std::fprintf(stderr, "served %llu clients (%llu refused): %llu messages sent, %llu dropped\n",
               static_cast<unsigned long long>(c.clients_connected), static_cast<unsigned long long>(c.clients_refused),
               static_cast<unsigned long long>(c.messages_sent), static_cast<unsigned long long>(c.messages_dropped));
  return 0;
}

}  // namespace amc::monitor
