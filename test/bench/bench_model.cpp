// amc-bench-model: time the model layer. Prints, per model, the median time
// per call (ns) of f, f + A + B, one RK4 step, and one RK4 step with exact
// discrete Jacobians. Each figure is the median over batches of back-to-back
// calls on a ring of random states; results pass through an optimization
// barrier so the compiler cannot drop the work.
//
// Usage: amc-bench-model [batches (default 301)] [calls per batch (default 2000)]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"
#include "amc/model/rk4_discretization.hpp"

namespace {

// The compiler must assume the value is read and the memory written.
template <class T>
inline void keep(T& value) {
  asm volatile("" : : "r"(&value) : "memory");
}

struct Settings {
  int batches = 301;
  int calls = 2000;
};

struct Timing {
  double median;  // the reported figure
  double best;    // fastest batch: a floor, less sensitive to other load on the machine
};

template <class Body>
Timing time_per_call(const Settings& s, Body&& body) {
  std::vector<double> per_call(static_cast<std::size_t>(s.batches));
  for (int i = 0; i < 20; ++i) body(i);  // warm caches and branch predictors
  for (int b = 0; b < s.batches; ++b) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < s.calls; ++i) body(i);
    const auto stop = std::chrono::steady_clock::now();
    per_call[static_cast<std::size_t>(b)] =
        std::chrono::duration<double, std::nano>(stop - start).count() / s.calls;
  }
  std::sort(per_call.begin(), per_call.end());
  return Timing{per_call[static_cast<std::size_t>(s.batches / 2)], per_call.front()};
}

template <class Model, class RandomState, class RandomInput>
void bench_model(const char* name, const Model& model, const Settings& s, RandomState random_state,
                RandomInput random_input) {
  using State = typename Model::State;
  using Input = typename Model::Input;
  constexpr int ring = 64;  // varying inputs defeat caching of results across calls
  std::mt19937 rng(42);
  std::vector<State> xs(ring);
  std::vector<Input> us(ring);
  for (int i = 0; i < ring; ++i) {
    xs[static_cast<std::size_t>(i)] = random_state(rng);
    us[static_cast<std::size_t>(i)] = random_input(rng);
  }
  const amc::model::Rk4Discretization<Model> rk4(model, 0.02);
  amc::model::Rk4Workspace<Model> ws;
  State out;
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  auto at = [](int i) { return static_cast<std::size_t>(i % ring); };

  const Timing t_f = time_per_call(s, [&](int i) {
    model.dynamics(xs[at(i)], us[at(i)], out);
    keep(out);
  });
  const Timing t_fab = time_per_call(s, [&](int i) {
    model.jacobians(xs[at(i)], us[at(i)], out, A, B);
    keep(out);
    keep(A);
    keep(B);
  });
  const Timing t_step = time_per_call(s, [&](int i) {
    rk4.step(xs[at(i)], us[at(i)], out);
    keep(out);
  });
  const Timing t_step_jac = time_per_call(s, [&](int i) {
    rk4.step_with_jacobians(xs[at(i)], us[at(i)], out, A, B, ws);
    keep(out);
    keep(A);
    keep(B);
  });
  std::printf("| %-9s | %3d | %2d | %7.1f (%6.1f) | %7.1f (%6.1f) | %7.1f (%6.1f) | %7.1f (%6.1f)        |\n", name,
              Model::nx, Model::nu, t_f.median, t_f.best, t_fab.median, t_fab.best, t_step.median, t_step.best,
              t_step_jac.median, t_step_jac.best);
}

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  if (argc > 1) s.batches = std::max(1, std::atoi(argv[1]));
  if (argc > 2) s.calls = std::max(1, std::atoi(argv[2]));
  std::printf("amc-bench-model: ns per call, median (best) over %d batches of %d calls; RK4 step length 0.02 s\n\n",
              s.batches, s.calls);
  std::printf("| model     |  nx | nu | f                | f + A + B        | RK4 step         | RK4 step + dF/dx, dF/du |\n");
  std::printf("|-----------|-----|----|------------------|------------------|------------------|-------------------------|\n");
  using amc::model::BallbotModel;
  using amc::model::CartPoleModel;
  bench_model(
      "ballbot", BallbotModel{}, s,
      [](std::mt19937& r) {
        BallbotModel::State x;
        for (int i = 0; i < 10; ++i) x(i) = uniform(r, -0.5, 0.5);
        return x;
      },
      [](std::mt19937& r) { return BallbotModel::Input(uniform(r, -5, 5), uniform(r, -5, 5), uniform(r, -5, 5)); });
  bench_model(
      "cart-pole", CartPoleModel{}, s,
      [](std::mt19937& r) {
        return CartPoleModel::State(uniform(r, -1, 1), uniform(r, -1, 1), uniform(r, -3, 3), uniform(r, -2, 2));
      },
      [](std::mt19937& r) { return CartPoleModel::Input(uniform(r, -10, 10)); });
  std::printf("\ntargets (ballbot, median): f <= 300 ns, f + A + B <= 1000 ns, RK4 step + Jacobians <= 3000 ns\n");
  std::printf("f and f + A + B are throughput (independent calls overlap); an RK4 step chains four evaluations.\n");
  return 0;
}
