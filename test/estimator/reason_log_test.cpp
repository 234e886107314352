// ReasonLog: amc-estimator logs a proposal always, an update without one
// only when its reason says something else than the last one's with the
// numbers left out.
#include <catch2/catch.hpp>

#include "amc/estimator/reason_log.hpp"

using amc::estimator::ReasonLog;
using amc::estimator::without_numbers;

TEST_CASE("without_numbers: every number is #, words and names stay") {
  CHECK(without_numbers("too few valid transitions: 1.20 s in the fit (need 4.00 s), 0.00 s held out (need 1.00 s)") ==
        "too few valid transitions: # s in the fit (need # s), # s held out (need # s)");
  CHECK(without_numbers("body_mass 56 kg outside [9.33, 37.3]") == "body_mass # kg outside [#, #]");
  CHECK(without_numbers("body_com_offset_x standard deviation 1.5e-05 m above 0.001; x -0.005 +3 .5") ==
        "body_com_offset_x standard deviation # m above #; x # # #");
  CHECK(without_numbers("within the change thresholds of version 12") == "within the change thresholds of version #");
  CHECK(without_numbers("3 elements, 2e") == "# elements, #e");  // an "e" without digits is no exponent
  CHECK(without_numbers("Levenberg-Marquardt - fine.") == "Levenberg-Marquardt - fine.");
  CHECK(without_numbers("") == "");
}

TEST_CASE("ReasonLog: the first update, a proposal, and a reason of another kind are logged, new figures are not") {
  ReasonLog log;
  CHECK(log.should_log("too few valid transitions: 0.80 s in the fit (need 4.00 s)", false));
  CHECK_FALSE(log.should_log("too few valid transitions: 1.80 s in the fit (need 4.00 s)", false));
  CHECK_FALSE(log.should_log("too few valid transitions: 2.80 s in the fit (need 4.00 s)", false));
  CHECK(log.should_log("body_mass standard deviation 2.1 kg above 0.93", false));
  CHECK_FALSE(log.should_log("body_mass standard deviation 1.7 kg above 0.93", false));
  CHECK(log.should_log("proposed version 1", true));
  CHECK(log.should_log("within the change thresholds of version 1", false));
  CHECK_FALSE(log.should_log("within the change thresholds of version 1", false));
  CHECK(log.should_log("proposed version 2", true));
  CHECK(log.should_log("proposed version 3", true));  // a proposal, whatever came before
  CHECK(log.should_log("within the change thresholds of version 3", false));
}
