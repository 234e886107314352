#pragma once

// The MuJoCo plant: a robot's MJCF model (the file its robot file names in
// [mujoco] model) stepped by MuJoCo behind the Simulator's PlantEngine, so
// that amc-sim --engine mujoco and amc-experiment --plant mujoco put the
// controllers in front of physics that is not their own equations: contact
// compliance, friction and slip, and whatever else the MJCF has that the
// model leaves out. What the state means is the robot's MujocoBinding
// (components/robots/.../mujoco_binding.hpp).
//
// MuJoCo steps at the MJCF's timestep, a whole number of times per
// simulator step (2 kHz for Rezero: two per 1 ms step); the input and the
// force push are held over the simulator step. A step in which MuJoCo finds
// a bad number (its warnings BADQPOS, BADQVEL, BADQACC, after which it resets
// its state, and BADCTRL, after which it zeroes the controls) leaves a
// non-finite state, as the robot's model would: the processes report it as
// divergence.

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

#include "amc/robots/mujoco_binding.hpp"
#include "amc/robots/robot.hpp"
#include "amc/sim/plant.hpp"
#include "amc/sim/simulator.hpp"

namespace amc::sim {

// The MJCF file a robot file names ([mujoco] model, relative to the robot
// file). Throws config::ConfigError when it names none, or names one that does
// not exist.
std::filesystem::path mujoco_model_file(const std::filesystem::path& robot_file);

// An MJCF model loaded, with its data: owns mjModel and mjData.
class MujocoModel {
 public:
  // Throws std::invalid_argument "FILE: MuJoCo: what it says" when MuJoCo refuses the file.
  explicit MujocoModel(const std::filesystem::path& file);
  ~MujocoModel();
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  mjModel* model() const { return model_; }
  mjData* data() const { return data_; }
  const std::filesystem::path& file() const { return file_; }
  // Whether MuJoCo has met a bad number since the last call (and reset its state).
  bool take_bad_numbers();

 private:
  std::filesystem::path file_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  int bad_seen_ = 0;
};

// "MuJoCo 2.2.2".
std::string mujoco_version();

template <robots::Robot R>
  requires robots::HasMujocoBinding<R>
class MujocoPlant final : public PlantEngine<typename R::Model> {
 public:
  using State = typename R::Model::State;
  using Input = typename R::Model::Input;

  // Throws std::invalid_argument (MujocoModel) for a file MuJoCo refuses, and
  // std::invalid_argument naming the file for a model that is not this
  // robot's (the binding's checks) or whose timestep does not divide step_s.
  MujocoPlant(const R& robot, const std::filesystem::path& mjcf_file, double step_s)
      : mujoco_(mjcf_file), binding_(make_binding(robot, mjcf_file)) {
    const double dt = mujoco_.model()->opt.timestep;
    substeps_ = static_cast<int>(std::lround(step_s / dt));
    if (substeps_ < 1 || std::abs(substeps_ * dt - step_s) > 1e-9 * step_s) {
      throw std::invalid_argument(mjcf_file.string() + ": MuJoCo's timestep " + std::to_string(dt) +
                                  " s does not divide the simulator's step of " + std::to_string(step_s) + " s");
    }
    mj_forward(mujoco_.model(), mujoco_.data());
  }

  void set_state(const State& x) override {
    binding_.set_state(x, mujoco_.model(), mujoco_.data());
    mj_forward(mujoco_.model(), mujoco_.data());
    last_ = x;
  }

  void step(const Input& u, const Eigen::Vector2d& f, State& x) override {
    mjModel* m = mujoco_.model();
    mjData* d = mujoco_.data();
    binding_.set_input(u, d);
    binding_.set_force(f, m, d);
    for (int i = 0; i < substeps_; ++i) mj_step(m, d);
    if (mujoco_.take_bad_numbers()) {
      x.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    binding_.get_state(m, d, last_);
    x = last_;
  }

  std::string describe() const override {
    return mujoco_version() + ", " + mujoco_.file().string() + ", " +
           std::to_string(std::lround(1.0 / mujoco_.model()->opt.timestep)) + " Hz";
  }

  // For tests and tools that look inside.
  const MujocoModel& mujoco() const { return mujoco_; }
  const robots::MujocoBinding<R>& binding() const { return binding_; }

 private:
  robots::MujocoBinding<R> make_binding(const R& robot, const std::filesystem::path& file) const {
    try {
      return robots::MujocoBinding<R>(robot, mujoco_.model());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(file.string() + ": " + e.what() + " (a " + std::string(R::kind) + " needs it)");
    }
  }

  MujocoModel mujoco_;
  robots::MujocoBinding<R> binding_;
  int substeps_ = 1;
  State last_ = State::Zero();
};

// The engine of a plant for the Simulator: none for PlantEngineKind::model
// (the robot's model integrates it), else MuJoCo on the MJCF model that
// plant_robot_file's [mujoco] names, bound to plant_robot (the plant file's
// robot). Throws as mujoco_model_file and MujocoPlant, and
// std::invalid_argument for a robot that has no MuJoCo binding.
template <robots::Robot R>
std::unique_ptr<PlantEngine<typename R::Model>> make_plant_engine(PlantEngineKind kind, const R& plant_robot,
                                                                  const std::filesystem::path& plant_robot_file,
                                                                  double step_s) {
  if (kind == PlantEngineKind::model) return nullptr;
  if constexpr (robots::HasMujocoBinding<R>) {
    return std::make_unique<MujocoPlant<R>>(plant_robot, mujoco_model_file(plant_robot_file), step_s);
  } else {
    throw std::invalid_argument(std::string("the ") + std::string(R::kind) + " has no MuJoCo binding");
  }
}

}  // namespace amc::sim
