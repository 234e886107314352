// The MuJoCo models (config/robots/*.xml) against AMC's models: where both
// describe the same physics, their state derivatives agree.
//
// The ballbot: MuJoCo's ball touches the floor through a soft contact with
// friction; AMC's model rolls without slip and without the ball spinning
// about the vertical. The test puts MuJoCo's model under exactly those
// constraints -- the ball's contact point at rest and its spin rate zero, as
// hard constraints (a KKT system over MuJoCo's mass matrix, bias forces,
// actuator forces and the contact point's Jacobian, MuJoCo's contact solver
// off) -- and compares the accelerations it gives with the model's, in the
// model's coordinates. What is left out on purpose: the contact's compliance
// and its friction limits (the plant has them, the model not), and the
// ball's spin (the plant lets the ball turn about the vertical against
// torsional friction; the model holds it at zero).
//
// The cart-pole and the planar quadrotor have no contacts: MuJoCo's own
// forward dynamics are compared directly.
//
// The tolerance, 1e-6 rad/s^2 (m/s^2), is the central difference's error
// with room; a 5 % change of the ballbot's body mass or centre-of-mass
// height in the MuJoCo model moves the accelerations by 1e-3 and more, and
// is shown to fail it.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "amc/model/robot_file.hpp"
#include "amc/robots/mujoco_binding.hpp"
#include "amc/robots/registry.hpp"
#include "amc/sim/mujoco_plant.hpp"

namespace {

using amc::robots::BallbotRobot;
using amc::robots::CartPoleRobot;
using amc::robots::MujocoBinding;
using amc::robots::QuadrotorRobot;
using amc::sim::MujocoModel;

constexpr double kTolerance = 1e-6;  // rad/s^2 (m/s^2 for the positions of the cart and the quadrotor)

std::string shipped(const std::string& name) { return std::string(AMC_SOURCE_DIR) + "/config/robots/" + name; }

using MatrixX = Eigen::MatrixXd;
using VectorX = Eigen::VectorXd;

// The ballbot's accelerations under rolling without slip and without spin,
// by MuJoCo's model minus by AMC's, in AMC's order of the rates
// (dth_x, dth_y, dth_z, dphi_x, dphi_y) -> their derivatives.
struct BallbotComparison {
  Eigen::Matrix<double, 5, 1> difference;  // rad/s^2
  double off_rolling = 0;                  // the part of MuJoCo's difference outside the rolling motions (1/s^2)
};

class BallbotConsistency {
 public:
  // The robot of a robot file against the MJCF model it names.
  explicit BallbotConsistency(const std::string& robot_file)
      : robot_(amc::robots::load_robot<BallbotRobot>(robot_file)),
        mujoco_(amc::sim::mujoco_model_file(robot_file)),
        binding_(robot_, mujoco_.model()) {
    mujoco_.model()->opt.disableflags |= mjDSBL_CONTACT;  // the constraints are the test's own
  }
  mjModel* model() { return mujoco_.model(); }
  const BallbotRobot& robot() const { return robot_; }

  BallbotComparison compare(const BallbotRobot::State& x, const BallbotRobot::Input& u, const double ball_quat[4]) {
    const mjModel* m = mujoco_.model();
    mjData* d = mujoco_.data();
    const int nv = m->nv;
    // The ball at the floor, in some orientation of its own (the model does not know it), not spinning.
    mj_resetData(m, d);
    const int ball_qpos = m->jnt_qposadr[0];
    for (int k = 0; k < 4; ++k) d->qpos[ball_qpos + 3 + k] = ball_quat[k];
    d->qpos[ball_qpos + 2] = robot_.parameters().ball_radius;

    // AMC's accelerations as MuJoCo's qacc: d/dt of qvel along the model's
    // motion, by central differences (the ball's orientation held: its
    // angular velocity's local coordinates then change as R^T alpha, which is
    // what qacc holds for a free joint).
    BallbotRobot::State xdot;
    robot_.model().dynamics(x, u, xdot);
    const double h = 1e-5;
    const VectorX v_plus = qvel_at(x + h * xdot), v_minus = qvel_at(x - h * xdot);
    const VectorX qacc_model = (v_plus - v_minus) / (2 * h);
    // The rolling motions: qvel per unit rate of the model, at x's positions.
    Eigen::Matrix<double, Eigen::Dynamic, 5> G(nv, 5);
    static constexpr int rates[5] = {1, 3, 5, 7, 9};
    for (int k = 0; k < 5; ++k) {
      BallbotRobot::State unit = x;
      for (const int r : rates) unit[r] = 0.0;
      unit[rates[k]] = 1.0;
      G.col(k) = qvel_at(unit);
    }

    binding_.set_state(x, m, d);
    binding_.set_input(u, d);
    mj_forward(m, d);
    MatrixX M(nv, nv);
    mj_fullM(m, M.data(), d->qM);  // symmetric: row- or column-major alike
    const Eigen::Map<const VectorX> bias(d->qfrc_bias, nv), actuator(d->qfrc_actuator, nv);
    // The constraints: the ball's contact point at rest (3) and its spin about world z (1).
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp(3, nv), jacr(3, nv);
    const Eigen::Vector3d point = binding_.contact_point(d);
    mj_jac(m, d, jacp.data(), jacr.data(), point.data(), binding_.ball_body());
    MatrixX J(4, nv);
    J.topRows(3) = jacp;
    J.row(3) = jacr.row(2);
    // M a + c = tau + J^T lambda, J a = J a_model: e = a - a_model solves
    // [M -J^T; J 0] [e; lambda] = [tau - c - M a_model; 0].
    MatrixX K = MatrixX::Zero(nv + 4, nv + 4);
    K.topLeftCorner(nv, nv) = M;
    K.topRightCorner(nv, 4) = -J.transpose();
    K.bottomLeftCorner(4, nv) = J;
    VectorX rhs = VectorX::Zero(nv + 4);
    rhs.head(nv) = actuator - bias - M * qacc_model;
    const VectorX e = K.fullPivLu().solve(rhs).head(nv);
    BallbotComparison c;
    const Eigen::Matrix<double, 5, 1> in_rates = G.colPivHouseholderQr().solve(e);
    c.off_rolling = (G * in_rates - e).norm();
    c.difference = in_rates;
    return c;
  }

 private:
  VectorX qvel_at(const BallbotRobot::State& x) {
    binding_.set_state(x, mujoco_.model(), mujoco_.data());
    return Eigen::Map<const VectorX>(mujoco_.data()->qvel, mujoco_.model()->nv);
  }

  BallbotRobot robot_;
  MujocoModel mujoco_;
  MujocoBinding<BallbotRobot> binding_;
};

// The largest |difference| over sampled states and torques (tilts to 0.35
// rad, rates to 1.5 rad/s, any yaw and ball orientation, torques to 5 N m).
double worst_ballbot_difference(BallbotConsistency& test, double* off_rolling = nullptr) {
  const BallbotRobot& robot = test.robot();
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> tilt(-0.35, 0.35), rate(-1.5, 1.5), yaw(-3.0, 3.0), torque(-5.0, 5.0),
      unit(-1.0, 1.0);
  double worst = 0, worst_off = 0;
  for (int sample = 0; sample < 40; ++sample) {
    BallbotRobot::State x = robot.goal_state(amc::robots::TaskPoint::Zero(2));
    x[0] = tilt(rng), x[2] = tilt(rng), x[4] = yaw(rng), x[6] = 3 * unit(rng), x[8] = 3 * unit(rng);
    for (const int r : {1, 3, 5, 7, 9}) x[r] = rate(rng);
    const BallbotRobot::Input u(torque(rng), torque(rng), torque(rng));
    Eigen::Vector4d q(unit(rng), unit(rng), unit(rng), unit(rng));
    q.normalize();
    const BallbotComparison c = test.compare(x, u, q.data());
    worst = std::max(worst, c.difference.cwiseAbs().maxCoeff());
    worst_off = std::max(worst_off, c.off_rolling);
  }
  if (off_rolling) *off_rolling = worst_off;
  return worst;
}

}  // namespace

TEST_CASE("MuJoCo's Rezero rolling without slip has the accelerations of AMC's ballbot model", "[mujoco]") {
  // Rezero, and the plant with its body's centre of mass 8 mm off the axis.
  const std::string file = GENERATE(shipped("rezero.toml"), shipped("rezero_com_8mm.toml"));
  BallbotConsistency test(file);
  double off_rolling = 0;
  const double worst = worst_ballbot_difference(test, &off_rolling);
  INFO(file << ": largest difference " << worst << " rad/s^2");
  CHECK(worst < kTolerance);
  CHECK(off_rolling < kTolerance);

  SECTION("a 5 % heavier body in the MuJoCo model fails it") {
    const int body = mj_name2id(test.model(), mjOBJ_BODY, "body");
    test.model()->body_mass[body] *= 1.05;
    const double changed = worst_ballbot_difference(test);
    INFO("with the body mass 5 % up: " << changed << " rad/s^2");
    CHECK(changed > 1000 * kTolerance);
  }
  SECTION("a 5 % higher centre of mass in the MuJoCo model fails it") {
    const int body = mj_name2id(test.model(), mjOBJ_BODY, "body");
    test.model()->body_ipos[3 * body + 2] *= 1.05;
    const double changed = worst_ballbot_difference(test);
    INFO("with the COM height 5 % up: " << changed << " rad/s^2");
    CHECK(changed > 1000 * kTolerance);
  }
}

namespace {

// MuJoCo's forward dynamics against the model's for a robot without contacts:
// the largest |difference| of the rates' derivatives over sampled states and inputs.
template <class R>
double worst_forward_difference(const R& robot, const std::string& mjcf, const std::vector<int>& rate_coordinates,
                                const typename R::State& scale, const typename R::Input& input_low,
                                const typename R::Input& input_high) {
  MujocoModel mujoco(shipped(mjcf));
  const MujocoBinding<R> binding(robot, mujoco.model());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  double worst = 0;
  for (int sample = 0; sample < 40; ++sample) {
    typename R::State x;
    for (int i = 0; i < x.size(); ++i) x[i] = scale[i] * unit(rng);
    typename R::Input u;
    for (int i = 0; i < u.size(); ++i) u[i] = input_low[i] + (input_high[i] - input_low[i]) * fraction(rng);
    binding.set_state(x, mujoco.model(), mujoco.data());
    binding.set_input(u, mujoco.data());
    mj_forward(mujoco.model(), mujoco.data());
    // MuJoCo's qacc as the state's derivative: step the velocities by qacc.
    typename R::State after = x;
    const int nv = mujoco.model()->nv;
    for (int k = 0; k < nv; ++k) mujoco.data()->qvel[k] += mujoco.data()->qacc[k];
    binding.get_state(mujoco.model(), mujoco.data(), after);
    typename R::State xdot;
    robot.model().dynamics(x, u, xdot);
    for (const int i : rate_coordinates) worst = std::max(worst, std::abs((after[i] - x[i]) - xdot[i]));
  }
  return worst;
}

}  // namespace

TEST_CASE("MuJoCo's cart-pole and planar quadrotor have the accelerations of AMC's models", "[mujoco]") {
  const CartPoleRobot cartpole = amc::robots::load_robot<CartPoleRobot>(shipped("cartpole.toml"));
  const double cartpole_worst =
      worst_forward_difference(cartpole, "cartpole.xml", {1, 3}, CartPoleRobot::State(2.0, 3.0, 3.2, 6.0),
                               CartPoleRobot::Input(-10.0), CartPoleRobot::Input(10.0));
  INFO("cart-pole: " << cartpole_worst);
  CHECK(cartpole_worst < kTolerance);

  const QuadrotorRobot quadrotor = amc::robots::load_robot<QuadrotorRobot>(shipped("quadrotor.toml"));
  QuadrotorRobot::State scale;
  scale << 2.0, 2.0, 1.2, 3.0, 3.0, 5.0;
  const double quadrotor_worst = worst_forward_difference(quadrotor, "quadrotor.xml", {3, 4, 5}, scale,
                                                          QuadrotorRobot::Input(0.0, 0.0), QuadrotorRobot::Input(5.0, 5.0));
  INFO("quadrotor: " << quadrotor_worst);
  CHECK(quadrotor_worst < kTolerance);
}

TEST_CASE("a robot file names its MuJoCo model, and a model that is not the robot's is refused with what it lacks",
          "[mujoco]") {
  CHECK(amc::sim::mujoco_model_file(shipped("rezero.toml")) == shipped("rezero.xml"));
  CHECK(amc::sim::mujoco_model_file(shipped("cartpole.toml")) == shipped("cartpole.xml"));
  CHECK_THROWS_WITH(amc::sim::mujoco_model_file(shipped("rezero_mismatch.toml")),
                    Catch::Contains("rezero_mismatch.toml") && Catch::Contains("names no MuJoCo model"));
  const BallbotRobot ballbot;
  CHECK_THROWS_WITH(amc::sim::MujocoPlant<BallbotRobot>(ballbot, shipped("cartpole.xml"), 0.001),
                    Catch::Contains("cartpole.xml: the MuJoCo model has no body 'ball'"));
  CHECK_THROWS_WITH(amc::sim::MujocoPlant<BallbotRobot>(ballbot, shipped("rezero.xml"), 0.0012),
                    Catch::Contains("does not divide the simulator's step"));
  CHECK_THROWS_WITH(amc::sim::MujocoModel(shipped("rezero.toml")), Catch::Contains("rezero.toml: MuJoCo: "));
}
