// Multirotor dynamics (eqs. (1)-(2), Section III.B): equilibria, closed forms,
// conservation laws, motor lag, bad input and the no-allocation step.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

std::vector<double> as_vector(const RotorVector& f) {
  return std::vector<double>(f.data(), f.data() + f.size());
}

// A vehicle with no aerodynamic drag, for conservation tests.
VehicleParams dragless(VehicleParams p) {
  p.drag_coeff_n_per_mps2.setZero();
  p.rot_drag_coeff_nm_per_radps2.setZero();
  return p;
}

}  // namespace

TEST(Multirotor, HoverEquilibriumHoldsForTenSeconds) {
  for (const VehicleParams& p : {s1000(), hexacopter(), quadrotor()}) {
    Multirotor sim;
    ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
    ASSERT_TRUE(sim.reset(Vec3(1.0, -2.0, 30.0)).is_ok());
    const std::vector<double> hover = as_vector(sim.hover_thrust_n());
    ASSERT_TRUE(sim.step(hover.data(), p.rotor_count, 10000).is_ok());
    EXPECT_NEAR(sim.state().time_s, 10.0, 1e-9);
    EXPECT_LT((sim.state().position_m - Vec3(1.0, -2.0, 30.0)).norm(), 1e-9);
    EXPECT_LT(sim.state().velocity_mps.norm(), 1e-9);
    EXPECT_LT(sim.state().body_rate_radps.norm(), 1e-9);
  }
}

TEST(Multirotor, FreeFallWithDragReachesTerminalSpeed) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  RotorVector zero = RotorVector::Zero(p.rotor_count);
  ASSERT_TRUE(sim.reset(Vec3(0, 0, 1000), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &zero).is_ok());
  const std::vector<double> off(p.rotor_count, 0.0);
  ASSERT_TRUE(sim.step(off.data(), p.rotor_count, 20000).is_ok());
  const double terminal = std::sqrt(p.mass_kg * kGravity / p.drag_coeff_n_per_mps2.z());
  EXPECT_NEAR(-sim.state().velocity_mps.z(), terminal, 0.005 * terminal);
  // Closed form v(t) = -v_t tanh(g t / v_t) at an intermediate time, as a stronger check.
  ASSERT_TRUE(sim.reset(Vec3(0, 0, 1000), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &zero).is_ok());
  ASSERT_TRUE(sim.step(off.data(), p.rotor_count, 1000).is_ok());
  EXPECT_NEAR(sim.state().velocity_mps.z(), -terminal * std::tanh(kGravity * 1.0 / terminal), 1e-9);
}

TEST(Multirotor, TorqueFreeSpinConservesAngularMomentumAndEnergy) {
  VehicleParams p = dragless(s1000());
  Mat3 j;
  j << 0.30, 0.02, -0.01, 0.02, 0.35, 0.015, -0.01, 0.015, 0.55;
  p.inertia_kgm2 = j;
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  RotorVector zero = RotorVector::Zero(p.rotor_count);
  const Vec3 w0(1.2, -2.0, 0.7);  // includes the unstable intermediate axis
  ASSERT_TRUE(sim.reset(Vec3::Zero(), Vec3::Zero(), Vec3(0.1, -0.2, 0.3), w0, &zero).is_ok());
  auto momentum = [&] { return Vec3(sim.state().world_R_body() * j * sim.state().body_rate_radps); };
  auto energy = [&] { return 0.5 * sim.state().body_rate_radps.dot(j * sim.state().body_rate_radps); };
  const Vec3 l0 = momentum();
  const double e0 = energy();
  const std::vector<double> off(p.rotor_count, 0.0);
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(sim.step(off.data(), p.rotor_count, 1000).is_ok());
    EXPECT_LT((momentum() - l0).norm() / l0.norm(), 1e-8) << "t = " << sim.state().time_s;
    EXPECT_LT(std::abs(energy() - e0) / e0, 1e-8) << "t = " << sim.state().time_s;
  }
  // The attitude stays a rotation.
  const Mat3 r = sim.state().world_R_body();
  EXPECT_LT((r * r.transpose() - Mat3::Identity()).norm(), 1e-12);
}

TEST(Multirotor, ConstantRateRotationMatchesAnalyticAttitude) {
  // With a spherical inertia every body rate is torque-free and constant:
  // R(t) = R0 exp(hat(omega) t).
  VehicleParams p = dragless(hexacopter());
  p.inertia_kgm2 = Mat3::Identity() * 0.03;
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  RotorVector zero = RotorVector::Zero(p.rotor_count);
  const Vec3 e0(0.2, 0.1, -0.5), w(0.4, -0.9, 1.3);
  ASSERT_TRUE(sim.reset(Vec3::Zero(), Vec3::Zero(), e0, w, &zero).is_ok());
  const std::vector<double> off(p.rotor_count, 0.0);
  ASSERT_TRUE(sim.step(off.data(), p.rotor_count, 5000).is_ok());
  const double t = sim.state().time_s;
  const Mat3 expected =
      rotation_from_euler(e0) * Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix();
  EXPECT_LT((sim.state().world_R_body() - expected).norm(), 1e-10);
  EXPECT_LT((sim.state().body_rate_radps - w).norm(), 1e-12);
}

TEST(Multirotor, MotorLagMatchesTimeConstant) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  const double f0 = sim.hover_thrust_n()(0);
  const double fc = f0 + 3.0;
  const std::vector<double> cmd(p.rotor_count, fc);
  const double tau = p.motor_time_constant_s;
  for (int k = 1; k <= 4; ++k) {
    ASSERT_TRUE(sim.step(cmd.data(), p.rotor_count, 25).is_ok());
    const double t = sim.state().time_s;
    const double expected = fc + (f0 - fc) * std::exp(-t / tau);
    for (int i = 0; i < p.rotor_count; ++i)
      EXPECT_NEAR(sim.state().rotor_thrust_n(i), expected, 1e-9 * fc);  // RK4 error O((dt/tau)^4)
  }
  // After one time constant 1 - 1/e of the step is reached.
  Multirotor s2;
  ASSERT_TRUE(s2.configure(p, 0.001).is_ok());
  ASSERT_TRUE(s2.step(cmd.data(), p.rotor_count, int(std::lround(tau / 0.001))).is_ok());
  EXPECT_NEAR((s2.state().rotor_thrust_n(0) - f0) / (fc - f0), 1.0 - std::exp(-1.0), 1e-8);
}

TEST(Multirotor, CommandsAreSaturatedToTheRotorRange) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  const std::vector<double> cmd(p.rotor_count, 1e6);
  ASSERT_TRUE(sim.step(cmd.data(), p.rotor_count, 2000).is_ok());
  for (int i = 0; i < p.rotor_count; ++i)
    EXPECT_LE(sim.state().rotor_thrust_n(i), p.rotor_thrust_max_n + 1e-12);
  EXPECT_NEAR(sim.state().rotor_thrust_n(0), p.rotor_thrust_max_n, 1e-6);
}

TEST(Multirotor, DifferentialThrustGivesTheLayoutTorque) {
  // Initial angular acceleration = J^-1 sum r_i x f_i e3 (no drag, no gyro at rest).
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.0001).is_ok());
  RotorVector f = sim.hover_thrust_n();
  for (int i = 0; i < p.rotor_count; ++i) f(i) += (p.rotors[i].position_m.y() > 0 ? 1.0 : -1.0);
  ASSERT_TRUE(sim.reset(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &f).is_ok());
  const std::vector<double> cmd = as_vector(f);
  ASSERT_TRUE(sim.step(cmd.data(), p.rotor_count, 1).is_ok());
  Vec3 tau = Vec3::Zero();
  for (int i = 0; i < p.rotor_count; ++i) tau += p.rotors[i].position_m.cross(Vec3(0, 0, f(i)));
  const Vec3 expected_rate = p.inertia_kgm2.inverse() * tau * 0.0001;
  EXPECT_GT(tau.x(), 0.0);  // more thrust on the left rolls right-side up: positive roll
  EXPECT_LT((sim.state().body_rate_radps - expected_rate).norm(), 1e-6 * expected_rate.norm());
  EXPECT_LT((sim.outputs().rotor_torque_nm - tau).norm(), 1e-12);
}

TEST(Multirotor, YawReactionOpposesSpin) {
  // Speeding up the counter-clockwise rotors yaws the body clockwise (negative yaw torque).
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  RotorVector f = sim.hover_thrust_n();
  for (int i = 0; i < p.rotor_count; ++i) f(i) += p.rotors[i].spin > 0 ? 0.5 : -0.5;
  ASSERT_TRUE(sim.reset(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &f).is_ok());
  const std::vector<double> cmd = as_vector(f);
  ASSERT_TRUE(sim.step(cmd.data(), p.rotor_count, 1).is_ok());
  const double expected = -p.rotor_count * 0.5 * p.torque_to_thrust_ratio_m();
  EXPECT_NEAR(sim.outputs().rotor_torque_nm.z(), expected, 1e-12);
  EXPECT_LT(sim.state().body_rate_radps.z(), 0.0);
}

TEST(Multirotor, RotorGyroscopicTermConservesAngularMomentum) {
  // Oracle: the angular momentum balance of body + rotors, by numerical differentiation.
  // The rotors spin at constant speed relative to the body, so their momentum is
  // h = J_m omega_m e3 (FLU) and the world-frame total L = R (J omega + h) changes only by
  // the external torques: dL/dt = R (tau_rotor + tau_drag). A gyroscopic term of the
  // wrong sign or size (eq. (2)) breaks the balance by about 2 |J_m omega_m wbar|.
  const VehicleParams p = s1000();
  const double dt = 1e-4;
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, dt).is_ok());
  RotorVector f = sim.hover_thrust_n();
  for (int i = 0; i < p.rotor_count; ++i) f(i) *= p.rotors[i].spin > 0 ? 1.2 : 0.8;
  ASSERT_TRUE(
      sim.reset(Vec3(0.0, 0.0, 50.0), Vec3::Zero(), Vec3(0.1, -0.05, 0.3), Vec3(0.3, -0.2, 0.1), &f).is_ok());
  const std::vector<double> cmd = as_vector(f);  // held: the rotor speeds stay constant
  auto momentum = [&]() {
    const MultirotorState& x = sim.state();
    const Vec3 h = p.rotor_inertia_kgm2 * sim.outputs().rotor_speed_sum_radps * Vec3::UnitZ();
    return Vec3(x.world_R_body() * (p.inertia_kgm2 * x.body_rate_radps + h));
  };
  ASSERT_TRUE(sim.step(cmd.data(), p.rotor_count, 1).is_ok());  // outputs of the start state
  for (int k = 0; k < 5; ++k) {
    const Vec3 l0 = momentum();
    ASSERT_TRUE(sim.step(cmd.data(), p.rotor_count, 1).is_ok());
    const Mat3 r1 = sim.state().world_R_body();
    ASSERT_TRUE(sim.step(cmd.data(), p.rotor_count, 1).is_ok());
    // Outputs of this step are those of its start state, the midpoint of l0 .. l2.
    const Vec3 torque_world = r1 * (sim.outputs().rotor_torque_nm + sim.outputs().drag_torque_nm);
    const Vec3 gyro = sim.outputs().gyro_torque_nm;
    const Vec3 l2 = momentum();
    const Vec3 dl_dt = (l2 - l0) / (2.0 * dt);
    ASSERT_GT(gyro.norm(), 1e-3);  // the term under test is not negligible here
    EXPECT_LT((dl_dt - torque_world).norm(), 1e-2 * gyro.norm()) << "step " << k;
  }
}

TEST(Multirotor, SteadyWindDragPushesAlongTheWind) {
  // Level, at rest in a wind w: f_D = c_D o w o |w| in the body (= world) frame.
  const VehicleParams p = s1000();
  ConstantWind wind(Vec3(4.0, -3.0, 1.0));
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001, &wind).is_ok());
  const std::vector<double> hover = as_vector(sim.hover_thrust_n());
  ASSERT_TRUE(sim.step(hover.data(), p.rotor_count, 1).is_ok());
  const Vec3 w = wind.velocity();
  const Vec3 expected = p.drag_coeff_n_per_mps2.cwiseProduct(w.cwiseProduct(w.cwiseAbs()));
  EXPECT_LT((sim.outputs().drag_force_n - expected).norm(), 1e-12);
  EXPECT_LT((sim.outputs().acceleration_mps2 - expected / p.mass_kg).norm(), 1e-12);
}

TEST(Multirotor, RotationalDragUsesAirRelativeRate) {
  // Hovering without rotation inside air that rotates at omega_c feels
  // tau_D = -c_tau o (-omega_c) o |omega_c|.
  const VehicleParams p = s1000();
  ConstantWind wind(Vec3::Zero(), Vec3(0.0, 0.0, 1.5));
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001, &wind).is_ok());
  const std::vector<double> hover = as_vector(sim.hover_thrust_n());
  ASSERT_TRUE(sim.step(hover.data(), p.rotor_count, 1).is_ok());
  EXPECT_NEAR(sim.outputs().drag_torque_nm.z(), p.rot_drag_coeff_nm_per_radps2.z() * 1.5 * 1.5, 1e-12);
}

TEST(Multirotor, StepAllocatesNothing) {
  const VehicleParams p = s1000();
  ConstantWind wind(Vec3(3.0, 1.0, 0.0), Vec3(0.1, 0.0, 0.4));
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001, &wind).is_ok());
  const std::vector<double> hover = as_vector(sim.hover_thrust_n());
  const std::vector<double> bad(p.rotor_count, std::numeric_limits<double>::quiet_NaN());
  testing::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(sim.step(hover.data(), p.rotor_count).is_ok());
  EXPECT_FALSE(sim.step(bad.data(), p.rotor_count).is_ok());
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(MultirotorInput, RejectsBadTimeStep) {
  const VehicleParams p = s1000();
  for (double dt : {0.0, -0.001, 1.0, std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::infinity(), 1e-9}) {
    Multirotor sim;
    const Status s = sim.configure(p, dt);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << dt;
    EXPECT_NE(std::string(s.message()).find("dt_s"), std::string::npos) << s.message();
  }
  // Longer than the motor time constant: RK4 would be unstable on the lag.
  Multirotor sim;
  EXPECT_FALSE(sim.configure(quadrotor(), 0.08).is_ok());
}

TEST(MultirotorInput, RejectsInvalidVehicle) {
  VehicleParams p = s1000();
  p.mass_kg = std::numeric_limits<double>::quiet_NaN();
  Multirotor sim;
  const Status s = sim.configure(p, 0.001);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("mass_kg"), std::string::npos);
}

TEST(MultirotorInput, RejectsNonFiniteCommandsAndKeepsState) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  std::vector<double> cmd = as_vector(sim.hover_thrust_n());
  cmd[4] = std::numeric_limits<double>::quiet_NaN();
  const MultirotorState before = sim.state();
  const Status s = sim.step(cmd.data(), p.rotor_count);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("rotor_thrust_cmd_n[4]"), std::string::npos) << s.message();
  EXPECT_EQ(sim.state().time_s, before.time_s);
  EXPECT_EQ(sim.state().position_m, before.position_m);
  cmd[4] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(sim.step(cmd.data(), p.rotor_count).is_ok());
}

TEST(MultirotorInput, RejectsWrongCommandCount) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  const std::vector<double> cmd(4, 10.0);
  EXPECT_EQ(sim.step(cmd.data(), 4).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(sim.step(nullptr, 8).code(), StatusCode::kInvalidInput);
}

TEST(MultirotorInput, RejectsNonFiniteResetState) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(sim.reset(Vec3(nan, 0, 0)).is_ok());
  EXPECT_FALSE(sim.reset(Vec3::Zero(), Vec3(0, nan, 0)).is_ok());
  EXPECT_FALSE(sim.reset(Vec3::Zero(), Vec3::Zero(), Vec3(0, 0, nan)).is_ok());
  Multirotor unconfigured;
  EXPECT_FALSE(unconfigured.reset(Vec3::Zero()).is_ok());
}

}  // namespace urbanflight
