#include "amc/model/robot_file.hpp"

#include "amc/config/field_reader.hpp"

namespace amc::model {

namespace {

using amc::config::Bound;
using amc::config::FieldReader;
using amc::config::TableReader;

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
  // Optional (0: the CoM on the body axis). A real body's CoM is a few mm off
  // its axis; 5 cm is far beyond that, and beyond it the equilibrium lean
  // (~0.25 rad at Rezero's l) leaves little of the torque for balancing.
  const auto offset = amc::config::in_range(-kMaxBodyComOffset_m, kMaxBodyComOffset_m);
  p.body_com_offset_x = f.optional_number("body_com_offset_x", 0.0, offset);
  p.body_com_offset_y = f.optional_number("body_com_offset_y", 0.0, offset);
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

void leave_plant_tables(TableReader& root) {
  for (const std::string_view table : kPlantTables) root.leave_to_others(table);
}

BallbotParameters load_ballbot_parameters(const std::filesystem::path& file) {
  return amc::config::load_file(file, [](TableReader& root) {
    leave_plant_tables(root);
    TableReader table = root.table("ballbot");
    return read_ballbot_parameters(table);
  });
}

CartPoleParameters load_cartpole_parameters(const std::filesystem::path& file) {
  return amc::config::load_file(file, [](TableReader& root) {
    leave_plant_tables(root);
    TableReader table = root.table("cartpole");
    return read_cartpole_parameters(table);
  });
}

}  // namespace amc::model
