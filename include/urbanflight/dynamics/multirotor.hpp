// 6-DOF rigid-body multirotor dynamics (paper eqs. (1)-(2), Section III.B).
//
//   r' = v
//   m v' = R e3 f_T + R f_D^B + m g                        eq. (1)
//   R' = R hat(omega)                                      eq. (2), as a unit quaternion
//   J omega' = -omega x J omega + J_m omega_m wbar + tau + tau_D
//   f_i' = (sat(f_i,cmd) - f_i) / tau_m                    first-order motor lag
//
// with f_D^B = -c_D o v_a^B o |v_a^B|, v_a^B = R^T (v - w), tau_D = -c_tau o
// omega_a o |omega_a|, omega_a = omega - R^T omega_c, wbar = [-q p 0],
// omega_m = sum_i spin_i Omega_i and Omega_i = sqrt(f_i / k_t).
//
// Fixed-step classical RK4. The wind is sampled once per step at its start and
// held over the four stages (a 1 kHz zero-order hold, like a flight
// simulator's environment update). The quaternion is renormalised after every
// step, which keeps the attitude matrix orthonormal. step() allocates nothing
// and never throws.
//
// Ground contact: flat ground (terrain) at ground_height_m(), z = 0 by default (the
// City's ground; roofs are not modelled as contact surfaces: flying into a building is
// the planner's clearance and the mission's min_clearance_m). After a step that ends
// below it the vehicle is put back on it with the downward velocity removed (a plastic
// impact: the arrival speed is recorded in the state), and while it stays there Coulomb
// friction (kGroundFriction times the weight) slows its horizontal velocity. Thrust can
// lift it off again.
#pragma once

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight {

struct MultirotorState {
  double time_s = 0.0;
  Vec3 position_m = Vec3::Zero();       // ENU
  Vec3 velocity_mps = Vec3::Zero();     // ENU, inertial
  Quat attitude = Quat::Identity();     // world_q_body
  Vec3 body_rate_radps = Vec3::Zero();  // omega in FLU
  RotorVector rotor_thrust_n;           // actual (lagged) rotor thrusts
  // Ground contact (Multirotor::ground_height_m(); docs/dynamics.md "Ground contact").
  bool on_ground = false;               // at the ground at the end of the last step
  int touchdowns = 0;                   // arrivals at the ground since reset (a start on it is none)
  double first_touchdown_time_s = 0.0;  // when the first arrival happened (touchdowns > 0)
  double impact_speed_mps = 0.0;        // largest speed at an arrival (0 without one)

  Mat3 world_R_body() const noexcept { return attitude.toRotationMatrix(); }
  Vec3 euler() const noexcept;  // [roll pitch yaw], rad
};

// Truth at the start of the most recent step, for estimators, tests and logs.
struct MultirotorOutputs {
  WindSample wind;                        // at the vehicle
  Vec3 acceleration_mps2 = Vec3::Zero();  // ENU, at the start of the step
  Vec3 drag_force_n = Vec3::Zero();       // f_D in ENU
  Vec3 drag_torque_nm = Vec3::Zero();     // tau_D in FLU
  Vec3 rotor_torque_nm = Vec3::Zero();    // tau from the rotors (thrust moments + reactions), FLU
  Vec3 gyro_torque_nm = Vec3::Zero();     // J_m omega_m wbar, FLU
  double total_thrust_n = 0.0;
  double rotor_speed_sum_radps = 0.0;  // omega_m
};

// Thread safety: not safe to share; step() and reset() change the state, and reading the
// state while another thread steps is a data race. One simulator per thread, or a lock
// around every call (the Python binding holds a per-object lock).
class Multirotor {
 public:
  static constexpr double kMaxTimeStep_s = 0.05;
  static constexpr double kMinTimeStep_s = 1e-6;

  Multirotor() = default;

  // Validates the vehicle and the step. wind may be null (still air); it is
  // not owned and must outlive this object.
  Status configure(const VehicleParams& vehicle, double dt_s, WindField* wind = nullptr) noexcept;

  // Places the vehicle; rotor thrusts start at the hover solution unless given.
  Status reset(const Vec3& position_m, const Vec3& velocity_mps = Vec3::Zero(),
               const Vec3& euler_rad = Vec3::Zero(), const Vec3& body_rate_radps = Vec3::Zero(),
               const RotorVector* rotor_thrust_n = nullptr) noexcept;

  // Advances `steps` steps with the rotor thrust commands held. Commands
  // outside the rotor range are saturated; a non-finite command or a wrong
  // count is rejected with the state left unchanged.
  Status step(const double* rotor_thrust_cmd_n, int count, int steps = 1) noexcept;

  const MultirotorState& state() const noexcept { return state_; }
  const MultirotorOutputs& outputs() const noexcept { return outputs_; }
  const VehicleParams& vehicle() const noexcept { return vehicle_; }
  double dt_s() const noexcept { return dt_s_; }
  bool configured() const noexcept { return configured_; }
  WindField* wind() const noexcept { return wind_; }
  void set_wind(WindField* wind) noexcept { wind_ = wind; }

  // Rotor thrusts that hold hover for this vehicle.
  const RotorVector& hover_thrust_n() const noexcept { return hover_thrust_; }

  // Coulomb friction coefficient of the ground (deceleration kGroundFriction g while on it).
  static constexpr double kGroundFriction = 0.5;
  // The ground height [m], finite or -infinity (no ground); kept across configure/reset.
  Status set_ground_height_m(double z_m) noexcept;
  double ground_height_m() const noexcept { return ground_z_m_; }

 private:
  struct Derivative {
    Vec3 position;
    Vec3 velocity;
    Vec4 attitude;  // [w x y z]
    Vec3 body_rate;
    RotorVector rotor_thrust;
  };
  struct Integrand {
    Vec3 position;
    Vec3 velocity;
    Vec4 attitude;
    Vec3 body_rate;
    RotorVector rotor_thrust;
  };

  void derivative(const Integrand& x, const RotorVector& cmd, const WindSample& wind, Derivative* dx,
                  MultirotorOutputs* out) const noexcept;
  void single_step(const RotorVector& cmd) noexcept;
  void ground_contact(double z_before_m) noexcept;

  VehicleParams vehicle_{};
  Mat3 inertia_inv_ = Mat3::Identity();
  AllocationMatrix allocation_;
  RotorVector hover_thrust_;
  double dt_s_ = 0.001;
  WindField* wind_ = nullptr;
  double ground_z_m_ = 0.0;
  bool configured_ = false;
  MultirotorState state_{};
  MultirotorOutputs outputs_{};
};

}  // namespace urbanflight
