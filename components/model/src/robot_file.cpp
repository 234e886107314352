#include "amc/model/robot_file.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace amc::model {

namespace {

using amc::config::Bound;
using amc::config::TableReader;

// positive() passes +inf (the reader keeps infinities for "no limit"); no
// mass, length or limit of a model means anything by it.
const auto finite = amc::config::satisfies([](double v) { return std::isfinite(v); }, "must be finite");

// Reads the keys of one parameter table in three steps, so that a misspelt
// key is reported as such ("ballbot.body_mas: unknown key; did you mean
// "body_mass"?") rather than as the key it displaces being missing:
//   1. every key is declared and, when present, read and checked;
//   2. finish() refuses keys no field asked for (this table and below only,
//      so the table can still sit inside a larger file);
//   3. the first field the table lacks is refused as missing.
class FieldReader {
 public:
  explicit FieldReader(TableReader& table) : table_(table) {}

  // A physical quantity: finite and strictly positive.
  double positive_quantity(std::string_view key) {
    return value_or_missing(key, table_.maybe<double>(key, amc::config::positive(), finite));
  }

  template <class... Checks>
  double number(std::string_view key, const Checks&... checks) {
    return value_or_missing(key, table_.maybe<double>(key, checks...));
  }

  void finish() const {
    table_.finish();
    if (!missing_.empty()) table_.fail(missing_.front(), "missing required key");
  }

 private:
  double value_or_missing(std::string_view key, std::optional<double> value) {
    if (value) return *value;
    missing_.push_back(key);
    return 0.0;  // never returned to a caller: finish() refuses the table
  }

  TableReader& table_;
  std::vector<std::string_view> missing_;  // keys are the string literals below
};

// The key is the field's name by construction (#field), so the loader cannot
// drift from the struct; the shipped files use exactly these names.
#define AMC_READ_POSITIVE(params, fields, field) (params).field = (fields).positive_quantity(#field)

}  // namespace

BallbotParameters read_ballbot_parameters(TableReader& t) {
  BallbotParameters p;
  FieldReader f(t);
  AMC_READ_POSITIVE(p, f, ball_radius);
  AMC_READ_POSITIVE(p, f, ball_mass);
  AMC_READ_POSITIVE(p, f, ball_inertia);
  AMC_READ_POSITIVE(p, f, body_mass);
  // l > 0: the body's centre of mass above the ball centre, the inverted
  // pendulum the model and its controllers are written for.
  AMC_READ_POSITIVE(p, f, body_com_height);
  AMC_READ_POSITIVE(p, f, body_inertia_x);
  AMC_READ_POSITIVE(p, f, body_inertia_y);
  AMC_READ_POSITIVE(p, f, body_inertia_z);
  AMC_READ_POSITIVE(p, f, wheel_radius);
  // Open range: at 0 deg the wheel axes are horizontal (no torque about the
  // body z axis), at 90 deg they are all vertical (only yaw); both make the
  // map from the three motor torques to the body singular.
  p.wheel_zenith_angle_deg = f.number(
      "wheel_zenith_angle_deg", amc::config::in_range(0.0, 90.0, Bound::exclusive, Bound::exclusive));
  AMC_READ_POSITIVE(p, f, gravity);
  AMC_READ_POSITIVE(p, f, max_motor_torque);
  f.finish();
  return p;
}

CartPoleParameters read_cartpole_parameters(TableReader& t) {
  CartPoleParameters p;
  FieldReader f(t);
  AMC_READ_POSITIVE(p, f, cart_mass);
  AMC_READ_POSITIVE(p, f, pole_mass);
  AMC_READ_POSITIVE(p, f, pole_length);
  AMC_READ_POSITIVE(p, f, gravity);
  AMC_READ_POSITIVE(p, f, max_force);
  f.finish();
  return p;
}

#undef AMC_READ_POSITIVE

BallbotParameters load_ballbot_parameters(const std::filesystem::path& file) {
  return amc::config::load_file(file, [](TableReader& root) {
    TableReader table = root.table("ballbot");
    return read_ballbot_parameters(table);
  });
}

CartPoleParameters load_cartpole_parameters(const std::filesystem::path& file) {
  return amc::config::load_file(file, [](TableReader& root) {
    TableReader table = root.table("cartpole");
    return read_cartpole_parameters(table);
  });
}

}  // namespace amc::model
