#pragma once

// Rollouts and simulation with Boost.Odeint: the classic runge_kutta4 stepper
// on Eigen fixed-size vectors (vector_space_algebra), the input held constant
// over each step. The stepper object keeps its stage buffers as fixed-size
// members, so stepping does not allocate; keep one integrator per thread.

#include <cstddef>
#include <span>
#include <stdexcept>

#include <boost/numeric/odeint/algebra/vector_space_algebra.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>

#include "amc/model/model.hpp"

namespace amc::model {

template <DynamicsModel Model>
class OdeintRk4Integrator {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Stepper = boost::numeric::odeint::runge_kutta4<State, double, State, double,
                                                       boost::numeric::odeint::vector_space_algebra>;

  explicit OdeintRk4Integrator(const Model& model) : model_(model) {}

  const Model& model() const { return model_; }

  // x <- x(t + dt) under constant input u, one RK4 step.
  void step(State& x, const Input& u, double dt) {
    stepper_.do_step(System{&model_, &u}, x, 0.0, dt);
  }

  // Integrates over `duration` with steps of at most max_step (e.g. 1 ms for a
  // 1 kHz simulator) under constant input u; the last step is shortened so the
  // end time is hit exactly.
  void advance(State& x, const Input& u, double duration, double max_step) {
    if (!(max_step > 0.0)) throw std::invalid_argument("OdeintRk4Integrator: max_step must be positive");
    const long n = static_cast<long>(duration / max_step + 1.0 - 1e-9);
    if (n <= 0) return;
    const double dt = duration / static_cast<double>(n);
    for (long i = 0; i < n; ++i) step(x, u, dt);
  }

  // states[0] = x0, states[k+1] = one RK4 step of length dt from states[k] under inputs[k];
  // states.size() must be inputs.size() + 1.
  void rollout(const State& x0, std::span<const Input> inputs, double dt, std::span<State> states) {
    if (states.size() != inputs.size() + 1)
      throw std::invalid_argument("OdeintRk4Integrator::rollout: need inputs.size() + 1 states");
    states[0] = x0;
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      states[k + 1] = states[k];
      step(states[k + 1], inputs[k], dt);
    }
  }

 private:
  // The odeint system functor: the model's f under a fixed input.
  struct System {
    const Model* model;
    const Input* u;
    void operator()(const State& x, State& xdot, double /*t*/) const { model->dynamics(x, *u, xdot); }
  };

  Model model_;
  Stepper stepper_;
};

}  // namespace amc::model
