#pragma once

// The translations between an estimate and its message, written once: the
// estimator fills a ModelEstimate from its proposal; the MPC and the RT loop
// make their robot from one (the robot file's with the message's values),
// refusing, with the reason, a message that is not for their robot's
// parameters or leaves its physical bounds.

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "amc/common/log.hpp"
#include "amc/dds/types.hpp"
#include "amc/estimator/parameter_estimator.hpp"
#include "amc/robots/robot.hpp"

namespace amc::estimator {

// A proposal (result.proposed) as the message; stamp and seq are the writer's.
template <robots::EstimableRobot R>
void to_message(const Estimate<robots::estimated_parameter_count<R>>& e, msg::ModelEstimate& m) {
  constexpr std::size_t K = robots::estimated_parameter_count<R>;
  m.version(e.version);
  m.names().resize(K);
  m.values().resize(K);
  m.std_devs().resize(K);
  for (std::size_t i = 0; i < K; ++i) {
    m.names()[i] = std::string(R::estimated_parameter_names[i]);
    m.values()[i] = e.values[i];
    m.std_devs()[i] = e.std_dev[i];
  }
  m.transitions(static_cast<std::uint32_t>(e.fit_transitions));
  m.residual_rms(e.holdout_rms);
  m.residual_rms_nominal(e.holdout_rms_nominal);
}

// What a consumer (the MPC, the RT loop) made of a ModelEstimate: applied or
// refused, and the log line saying which and why.
struct ModelApplied {
  bool applied = false;
  std::string text;
};

// `configured` (the robot file's) with the message's values; nothing, and
// why in `why`, when the names are not the robot's estimated parameters in
// its order, or a value is not finite or outside the robot's bounds.
template <robots::EstimableRobot R>
std::optional<R> robot_from_message(const R& configured, const msg::ModelEstimate& m, std::string& why) {
  constexpr std::size_t K = robots::estimated_parameter_count<R>;
  if (m.names().size() != K || m.values().size() != K) {
    why = log::text("model estimate version ", m.version(), " has ", m.names().size(), " names and ",
                    m.values().size(), " values; this robot estimates ", K);
    return std::nullopt;
  }
  const auto lower = configured.estimated_parameter_lower();
  const auto upper = configured.estimated_parameter_upper();
  std::array<double, K> values{};
  for (std::size_t i = 0; i < K; ++i) {
    const std::string_view name(m.names()[i].c_str());
    if (name != R::estimated_parameter_names[i]) {
      why = log::text("model estimate version ", m.version(), ": parameter ", i, " is ", std::string(name),
                      ", this robot's is ", std::string(R::estimated_parameter_names[i]));
      return std::nullopt;
    }
    const double v = m.values()[i];
    if (!std::isfinite(v) || v < lower[i] || v > upper[i]) {
      why = log::text("model estimate version ", m.version(), ": ", std::string(name), " = ", v, " ",
                      std::string(R::estimated_parameter_units[i]), " outside [", lower[i], ", ", upper[i], "]");
      return std::nullopt;
    }
    values[i] = v;
  }
  return configured.with_estimated_parameters(values);
}

// "body_com_offset_x 8.04 mm (0.05), body_com_offset_y -5.01 mm (0.05),
// body_mass 20.53 kg (0.03)": values and standard deviations, lengths in mm.
template <robots::EstimableRobot R>
std::string describe_values(const double* values, const double* std_devs) {
  std::string s;
  for (std::size_t i = 0; i < robots::estimated_parameter_count<R>; ++i) {
    const std::string_view unit = R::estimated_parameter_units[i];
    const double scale = unit == "m" ? 1e3 : 1.0;
    if (i > 0) s += ", ";
    s += log::text(std::string(R::estimated_parameter_names[i]), " ", values[i] * scale, " ",
                   unit == "m" ? std::string("mm") : std::string(unit));
    if (std_devs != nullptr) s += log::text(" (", std_devs[i] * scale, ")");
  }
  return s;
}

}  // namespace amc::estimator
