#include "amc/control/controller.hpp"

namespace amc::control {

const char* to_string(Fallback f) {
  switch (f) {
    case Fallback::none: return "none";
    case Fallback::no_schedule: return "no schedule";
    case Fallback::schedule_expired: return "schedule expired";
    case Fallback::schedule_stale: return "schedule stale";
    case Fallback::writer_silent: return "MPC silent";
    case Fallback::non_finite_gains: return "non-finite gains";
    case Fallback::non_finite_output: return "non-finite torque";
    case Fallback::non_finite_state: return "non-finite state";
    case Fallback::state_stale: return "no fresh state";
  }
  return "?";
}

}  // namespace amc::control
