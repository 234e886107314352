#include "amc/experiment/mcap_recorder.hpp"

#include <utility>

namespace amc::experiment {

McapRecorder::McapRecorder(const std::filesystem::path& file, int status_every, std::string topic_prefix,
                           double scene_hz)
    : file_(file.string(), monitor::McapRecordWriter::Clock::simulated),
      prefix_(std::move(topic_prefix)),
      status_every_(status_every < 1 ? 1 : status_every),
      scene_period_ns_(static_cast<std::uint64_t>(1e9 / scene_hz)) {}

void McapRecorder::on_start(std::uint64_t, const std::shared_ptr<const robots::RobotDescription>& robot) {
  views_ = std::make_unique<monitor::LiveViews>(robot);
  // The topics a running system has, declared before their first message.
  file_.add_channel(prefix_ + "/sim/true_state", state_cdr_.type_name());
  file_.add_channel(prefix_ + "/applied_input", input_cdr_.type_name());
  file_.add_channel(prefix_ + "/mpc/settings", settings_cdr_.type_name());
  file_.add_channel(prefix_ + "/mpc/status", status_cdr_.type_name());
  file_.add_json_channel(prefix_ + "/view/scene", "foxglove.SceneUpdate", monitor::LiveViews::scene_schema());
  file_.add_json_channel(prefix_ + "/view/plot", "amc.Plot", views_->plot_schema());
}

template <class T>
void McapRecorder::write(std::uint64_t log_ns, const char* topic, const T& m, dds::CdrSerializer<T>& serializer) {
  const auto cdr = serializer(m);
  if (cdr.empty()) throw monitor::RecordFileError(std::string(topic) + ": a message its type could not serialize");
  file_.write(log_ns, m.stamp_ns(), prefix_ + "/" + topic, serializer.type_name(), cdr.data(),
              static_cast<std::uint32_t>(cdr.size()));
}

void McapRecorder::on_tick(const msg::State& true_state, const msg::AppliedInput& input) {
  write(true_state.stamp_ns(), "sim/true_state", true_state, state_cdr_);
  write(input.stamp_ns(), "applied_input", input, input_cdr_);
  views_->on_applied_input(input);
  views_->on_state(true_state);
  const std::uint64_t t = true_state.stamp_ns();
  file_.write_json(t, t, prefix_ + "/view/plot", views_->plot_sample());
  if (!scene_yet_ || t >= last_scene_ns_ + scene_period_ns_) {
    scene_yet_ = true;
    last_scene_ns_ = t;
    file_.write_json(t, t, prefix_ + "/view/scene", views_->scene_update(t));
  }
}

void McapRecorder::on_settings(std::uint64_t t_ns, const msg::MpcSettings& m, double) {
  write(t_ns, "mpc/settings", m, settings_cdr_);
  views_->on_mpc_settings(m);
}

void McapRecorder::on_solve(const SolveRecord& s, const msg::MpcStatus& status, std::span<const double>) {
  if (solves_++ % static_cast<std::uint64_t>(status_every_) == 0) write(s.published_ns, "mpc/status", status, status_cdr_);
  views_->on_mpc_status(status);
}

void McapRecorder::close() { file_.close(); }

}  // namespace amc::experiment
