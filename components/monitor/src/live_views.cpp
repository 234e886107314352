#include "amc/monitor/live_views.hpp"

#include <span>
#include <string_view>
#include <utility>

#include "amc/monitor/json.hpp"

namespace amc::monitor {

namespace {

Json time_of(std::uint64_t ns) {
  return Json{{"sec", ns / 1'000'000'000ull}, {"nsec", ns % 1'000'000'000ull}};
}

Json vector_of(const Eigen::Vector3d& v) { return Json{{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }

Json pose_of(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return Json{{"position", vector_of(p)},
              {"orientation", Json{{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

Json color_of(const std::array<double, 4>& c) { return Json{{"r", c[0]}, {"g", c[1]}, {"b", c[2]}, {"a", c[3]}}; }

// An entity with every primitive list Foxglove's SceneEntity has, empty.
Json entity(std::string_view id, const std::string& frame_id, std::uint64_t time_ns) {
  return Json{{"timestamp", time_of(time_ns)}, {"frame_id", frame_id},  {"id", id},
              {"lifetime", time_of(0)},        {"frame_locked", false}, {"metadata", Json::array()},
              {"arrows", Json::array()},       {"cubes", Json::array()}, {"spheres", Json::array()},
              {"cylinders", Json::array()},    {"lines", Json::array()}, {"triangles", Json::array()},
              {"texts", Json::array()},        {"models", Json::array()}};
}

Json key_value(std::string_view key, const std::string& value) { return Json{{"key", key}, {"value", value}}; }

}  // namespace

LiveViews::LiveViews(std::shared_ptr<const robots::RobotDescription> robot, std::string frame_id)
    : robot_(std::move(robot)), frame_id_(std::move(frame_id)) {}

void LiveViews::on_state(const msg::State& m) {
  if (m.x().size() != static_cast<std::size_t>(robot_->nx())) return;
  state_ = LatestState{m.stamp_ns(), m.seq(), m.x()};
}

void LiveViews::on_applied_input(const msg::AppliedInput& m) {
  if (m.u().size() != static_cast<std::size_t>(robot_->nu())) return;
  input_ = m.u();
  mode_ = static_cast<int>(m.mode());
}

void LiveViews::on_mpc_status(const msg::MpcStatus& m) {
  if (!m.success()) return;  // a failed solve handed over no plan
  horizon_s_ = m.horizon_s();
  solve_time_ms_ = m.solve_time_ms();
  if (m.prediction_for_seq() != 0) prediction_error_ = m.prediction_error();
  if (m.predicted_trajectory().size() % static_cast<std::size_t>(robot_->nx()) == 0) predicted_ = m.predicted_trajectory();
}

void LiveViews::on_mpc_settings(const msg::MpcSettings& m) {
  if (m.goal_state().size() != static_cast<std::size_t>(robot_->nx())) return;
  goal_ = robot_->task_position(m.goal_state());
}

std::string LiveViews::scene_update(std::uint64_t time_ns) const {
  Json entities = Json::array();
  if (state_) {
    Json robot = entity("robot", frame_id_, time_ns);
    robot["metadata"].push_back(key_value("state_stamp_ns", std::to_string(state_->stamp_ns)));
    robot["metadata"].push_back(key_value("state_seq", std::to_string(state_->seq)));
    robot["metadata"].push_back(key_value("robot", std::string(robot_->kind())));
    for (const robots::SceneShape& s : robot_->shapes(state_->x)) {
      Json shape{{"pose", pose_of(s.position, s.orientation)}, {"size", vector_of(s.size)}};
      if (s.kind == robots::SceneShape::Kind::cylinder) {
        shape["bottom_scale"] = 1.0;
        shape["top_scale"] = 1.0;
      }
      shape["color"] = color_of(s.rgba);
      const char* list = s.kind == robots::SceneShape::Kind::sphere   ? "spheres"
                         : s.kind == robots::SceneShape::Kind::cube   ? "cubes"
                                                                      : "cylinders";
      robot[list].push_back(std::move(shape));
    }
    entities.push_back(std::move(robot));
  }
  if (goal_) {
    Json goal = entity("goal", frame_id_, time_ns);
    goal["spheres"].push_back(Json{{"pose", pose_of(robot_->world_point(*goal_), Eigen::Quaterniond::Identity())},
                                   {"size", vector_of(Eigen::Vector3d::Constant(0.06))},
                                   {"color", color_of({0.1, 0.75, 0.3, 1.0})}});
    entities.push_back(std::move(goal));
  }
  if (!predicted_.empty()) {
    const std::size_t nx = static_cast<std::size_t>(robot_->nx());
    Json points = Json::array();
    for (std::size_t k = 0; k + nx <= predicted_.size(); k += nx) {
      const std::span<const double> x(predicted_.data() + k, nx);
      points.push_back(vector_of(robot_->world_point(robot_->task_position(x))));
    }
    Json path = entity("predicted_path", frame_id_, time_ns);
    path["lines"].push_back(Json{{"type", 0},  // LINE_STRIP
                                 {"pose", pose_of(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity())},
                                 {"thickness", 0.015},
                                 {"scale_invariant", false},
                                 {"points", std::move(points)},
                                 {"color", color_of({0.95, 0.8, 0.1, 1.0})},
                                 {"colors", Json::array()},
                                 {"indices", Json::array()}});
    entities.push_back(std::move(path));
  }
  return dump(Json{{"deletions", Json::array()}, {"entities", std::move(entities)}});
}

std::string LiveViews::plot_sample() const {
  Json j;
  j["stamp_ns"] = state_ ? state_->stamp_ns : 0;
  j["tilt_rad"] = state_ ? robot_->tilt(state_->x) : 0.0;
  Json inputs = Json::object();
  for (std::size_t i = 0; i < input_.size(); ++i) inputs[std::string(robot_->input_name(static_cast<int>(i)))] = input_[i];
  j["input"] = std::move(inputs);
  j["mode"] = mode_ < 0 ? "" : enum_name(static_cast<msg::ControlMode>(mode_));
  j["mode_index"] = mode_;
  j["horizon_s"] = horizon_s_;
  j["solve_time_ms"] = solve_time_ms_;
  j["prediction_error"] = prediction_error_;
  j["goal_distance_m"] =
      state_ && goal_ ? robots::distance(robot_->task_position(state_->x), *goal_) : -1.0;
  return dump(j);
}

const std::string& LiveViews::scene_schema() {
  // What the scene carries of foxglove.SceneUpdate (the Foxglove schemas'
  // field names): the viewer knows the type by its name, the schema says
  // which fields this server fills.
  static const std::string schema = dump(Json::parse(R"({
    "title": "foxglove.SceneUpdate",
    "type": "object",
    "$defs": {
      "time": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
      "vector3": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}},
      "quaternion": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"},
                                                      "z": {"type": "number"}, "w": {"type": "number"}}},
      "pose": {"type": "object", "properties": {"position": {"$ref": "#/$defs/vector3"},
                                                "orientation": {"$ref": "#/$defs/quaternion"}}},
      "color": {"type": "object", "properties": {"r": {"type": "number"}, "g": {"type": "number"},
                                                 "b": {"type": "number"}, "a": {"type": "number"}}},
      "solid": {"type": "object", "properties": {"pose": {"$ref": "#/$defs/pose"}, "size": {"$ref": "#/$defs/vector3"},
                                                 "bottom_scale": {"type": "number"}, "top_scale": {"type": "number"},
                                                 "color": {"$ref": "#/$defs/color"}}},
      "line": {"type": "object", "properties": {"type": {"type": "integer"}, "pose": {"$ref": "#/$defs/pose"},
                                                "thickness": {"type": "number"}, "scale_invariant": {"type": "boolean"},
                                                "points": {"type": "array", "items": {"$ref": "#/$defs/vector3"}},
                                                "color": {"$ref": "#/$defs/color"},
                                                "colors": {"type": "array", "items": {"$ref": "#/$defs/color"}},
                                                "indices": {"type": "array", "items": {"type": "integer"}}}}
    },
    "properties": {
      "deletions": {"type": "array"},
      "entities": {"type": "array", "items": {"type": "object", "properties": {
        "timestamp": {"$ref": "#/$defs/time"}, "frame_id": {"type": "string"}, "id": {"type": "string"},
        "lifetime": {"$ref": "#/$defs/time"}, "frame_locked": {"type": "boolean"},
        "metadata": {"type": "array", "items": {"type": "object", "properties": {"key": {"type": "string"},
                                                                                 "value": {"type": "string"}}}},
        "arrows": {"type": "array"}, "cubes": {"type": "array", "items": {"$ref": "#/$defs/solid"}},
        "spheres": {"type": "array", "items": {"$ref": "#/$defs/solid"}},
        "cylinders": {"type": "array", "items": {"$ref": "#/$defs/solid"}},
        "lines": {"type": "array", "items": {"$ref": "#/$defs/line"}},
        "triangles": {"type": "array"}, "texts": {"type": "array"}, "models": {"type": "array"}}}}
    }
  })"));
  return schema;
}

std::string LiveViews::plot_schema() const {
  Json inputs = Json::object();
  for (int i = 0; i < robot_->nu(); ++i) inputs[std::string(robot_->input_name(i))] = Json{{"type", "number"}};
  const Json number{{"type", "number"}};
  return dump(Json{{"title", "amc.Plot"},
                   {"type", "object"},
                   {"properties",
                    Json{{"stamp_ns", Json{{"type", "integer"}, {"description", "the measured state's stamp"}}},
                         {"tilt_rad", Json{{"type", "number"}, {"description", std::string(robot_->tilt_name())}}},
                         {"input", Json{{"type", "object"}, {"properties", std::move(inputs)}}},
                         {"mode", Json{{"type", "string"}}},
                         {"mode_index", Json{{"type", "integer"}, {"description", "0 MPC, 1 LQR, 2 HOLD; -1 none yet"}}},
                         {"horizon_s", number},
                         {"solve_time_ms", number},
                         {"prediction_error", Json{{"type", "number"}, {"description", "-1: none reported yet"}}},
                         {"goal_distance_m", Json{{"type", "number"}, {"description", "-1: no goal seen yet"}}}}}});
}

}  // namespace amc::monitor
