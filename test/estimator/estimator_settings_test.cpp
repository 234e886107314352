// config/estimator.toml: the shipped file is the defaults, every key is checked.
#include <catch2/catch.hpp>

#include <string>

#include "amc/config/reader.hpp"
#include "amc/estimator/estimator_settings.hpp"
#include "config_error.hpp"

using amc::estimator::EstimatorSettings;

namespace {

EstimatorSettings load(const std::string& text) {
  return amc::config::load_string(text, "estimator.toml", amc::estimator::read_estimator_settings);
}

}  // namespace

TEST_CASE("estimator settings: the shipped estimator.toml loads with the defaults it documents",
          "[estimator][config]") {
  const EstimatorSettings s =
      amc::estimator::load_estimator_settings(std::string(AMC_SOURCE_DIR) + "/config/estimator.toml");
  CHECK(s == EstimatorSettings{});
  CHECK(load("") == EstimatorSettings{});
  CHECK(load("[estimator]\n") == EstimatorSettings{});
}

TEST_CASE("estimator settings: values are read, a parameter's limits alone", "[estimator][config]") {
  const EstimatorSettings s = load(
      "[estimator]\nwindow_s = 20\nholdout_fraction = 0.25\n"
      "[estimator.parameters.body_mass]\nrelative = false\nmax_std = 0.5\n");
  CHECK(s.window_s == 20.0);
  CHECK(s.holdout_fraction == 0.25);
  REQUIRE(s.parameters.size() == 3);
  CHECK(s.parameters[2].name == "body_mass");
  CHECK_FALSE(s.parameters[2].relative);
  CHECK(s.parameters[2].max_std == 0.5);
  CHECK(s.parameters[2].min_change == 0.02);      // the default kept
  CHECK(s.parameters[0] == EstimatorSettings{}.parameters[0]);
}

TEST_CASE("estimator settings: bad values are refused at their position", "[estimator][config]") {
  using amc::test::error_of;
  CHECK(error_of([] { load("[estimator]\nperiod_s = 0\n"); }) ==
        "estimator.toml:2:12: estimator.period_s: must be in (0, 1], got 0");
  CHECK(error_of([] { load("[estimator]\nholdout_fraction = 0.7\n"); }) ==
        "estimator.toml:2:20: estimator.holdout_fraction: must be in (0, 0.5], got 0.7");
  CHECK(error_of([] { load("[estimator]\nwindow_s = 0.01\n"); }) ==
        "estimator.toml:2:12: estimator.window_s: must be at least 10 periods of period_s (0.05 s), got 0.01");
  CHECK(error_of([] { load("[estimator]\nmin_fit_s = 9\n"); }) ==
        "estimator.toml:2:13: estimator.min_fit_s: must be at most the fit part of the window, "
        "window_s * (1 - holdout_fraction) = 8 s");
  CHECK(error_of([] { load("[estimator.parameters.body_mass]\nmax_std = -1\n"); }) ==
        "estimator.toml:2:11: estimator.parameters.body_mass.max_std: must be > 0, got -1");
  CHECK(error_of([] { load("[estimator]\nwindow = 10\n"); }) ==
        "estimator.toml:2:10: estimator.window: unknown key; did you mean \"window_s\"?");
  // A parameter the defaults do not name (a misspelt one) is refused like any key.
  CHECK(error_of([] { load("[estimator.parameters.body_mas]\nmax_std = 1\n"); }) ==
        "estimator.toml:1:1: estimator.parameters.body_mas: unknown key; did you mean \"body_mass\"?");
}
