#pragma once

// Which of the running estimator's updates to log. Every update (one a
// second) that proposes nothing has a reason, and the same reason comes
// back second after second with other figures ("too few valid transitions:
// 1.20 s in the fit", then "2.20 s"): logged each time it would bury the
// log. So an update is logged when it proposed a version, or when its
// reason says something else than the last one's once the numbers are left
// out; the heartbeat carries the figures of every update.

#include <string>
#include <string_view>

namespace amc::estimator {

// `text` with each number (digits with a sign, a decimal point, an exponent)
// as "#": "body_mass -1.5e-05 kg" -> "body_mass # kg".
std::string without_numbers(std::string_view text);

class ReasonLog {
 public:
  // Whether an update with this reason (result.reason) and proposal is to
  // be logged; remembers the reason either way.
  bool should_log(std::string_view reason, bool proposed);

 private:
  std::string last_;  // without_numbers of the last reason
  bool any_ = false;
};

}  // namespace amc::estimator
