#include "urbanflight/dynamics/multirotor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "urbanflight/core/rotation.hpp"

namespace urbanflight {
namespace {

inline Vec3 signed_square(const Vec3& x) noexcept { return x.cwiseProduct(x.cwiseAbs()); }

Quat quat_from_vec(const Vec4& v) noexcept { return Quat(v(0), v(1), v(2), v(3)); }

}  // namespace

Vec3 MultirotorState::euler() const noexcept { return euler_from_quaternion(attitude); }

Status Multirotor::configure(const VehicleParams& vehicle, double dt_s, WindField* wind) noexcept {
  configured_ = false;
  URBANFLIGHT_RETURN_IF_ERROR(vehicle.validate());
  if (!std::isfinite(dt_s) || dt_s < kMinTimeStep_s || dt_s > kMaxTimeStep_s)
    return Status::make(StatusCode::kInvalidInput, "dt_s = %.9g: must be in [%g, %g] s", dt_s, kMinTimeStep_s,
                        kMaxTimeStep_s);
  // RK4 is stable for the motor lag only while dt < 2.78 tau_m; keep a margin.
  if (dt_s > vehicle.motor_time_constant_s)
    return Status::make(StatusCode::kInvalidInput,
                        "dt_s = %.9g: must not exceed motor_time_constant_s = %.9g (RK4 stability)", dt_s,
                        vehicle.motor_time_constant_s);
  vehicle_ = vehicle;
  inertia_inv_ = vehicle.inertia_kgm2.inverse();
  allocation_ = allocation_matrix(vehicle);
  URBANFLIGHT_RETURN_IF_ERROR(hover_rotor_thrust(vehicle, &hover_thrust_));
  dt_s_ = dt_s;
  wind_ = wind;
  configured_ = true;
  return reset(Vec3::Zero());
}

Status Multirotor::reset(const Vec3& position_m, const Vec3& velocity_mps, const Vec3& euler_rad,
                         const Vec3& body_rate_radps, const RotorVector* rotor_thrust_n) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "multirotor: not configured");
  if (!all_finite(position_m)) return Status::make(StatusCode::kInvalidInput, "position: must be finite");
  if (!all_finite(velocity_mps)) return Status::make(StatusCode::kInvalidInput, "velocity: must be finite");
  if (!all_finite(euler_rad)) return Status::make(StatusCode::kInvalidInput, "euler: must be finite");
  if (!all_finite(body_rate_radps))
    return Status::make(StatusCode::kInvalidInput, "body_rate: must be finite");
  if (position_m.z() < ground_z_m_)
    return Status::make(StatusCode::kInvalidInput,
                        "position.z = %g: must not be below the ground height %g m", position_m.z(),
                        ground_z_m_);
  RotorVector thrust = hover_thrust_;
  if (rotor_thrust_n != nullptr) {
    if (rotor_thrust_n->size() != vehicle_.rotor_count)
      return Status::make(StatusCode::kInvalidInput, "rotor_thrust_n: has %d entries, expected %d",
                          int(rotor_thrust_n->size()), vehicle_.rotor_count);
    for (int i = 0; i < vehicle_.rotor_count; ++i) {
      const double f = (*rotor_thrust_n)(i);
      if (!std::isfinite(f) || f < vehicle_.rotor_thrust_min_n || f > vehicle_.rotor_thrust_max_n)
        return Status::make(StatusCode::kInvalidInput,
                            "rotor_thrust_n[%d] = %.9g: must be finite and in [%g, %g] N", i, f,
                            vehicle_.rotor_thrust_min_n, vehicle_.rotor_thrust_max_n);
    }
    thrust = *rotor_thrust_n;
  }
  state_ = MultirotorState{};
  state_.position_m = position_m;
  state_.velocity_mps = velocity_mps;
  state_.attitude = quaternion_from_euler(euler_rad);
  state_.body_rate_radps = body_rate_radps;
  state_.rotor_thrust_n = thrust;
  state_.on_ground = position_m.z() <= ground_z_m_;
  outputs_ = MultirotorOutputs{};
  if (wind_ != nullptr) wind_->reset();
  return Status::ok();
}

void Multirotor::derivative(const Integrand& x, const RotorVector& cmd, const WindSample& wind,
                            Derivative* dx, MultirotorOutputs* out) const noexcept {
  const VehicleParams& p = vehicle_;
  const int n = p.rotor_count;
  const Quat q = quat_from_vec(x.attitude);
  const Mat3 r = q.normalized().toRotationMatrix();

  // Rotor wrench: [f_T, tau]^T = B f.
  const Vec4 wrench = allocation_ * x.rotor_thrust;
  const double thrust_total = wrench(0);
  const Vec3 rotor_torque = wrench.tail<3>();

  // Section III.B drag on air-relative velocity and rate, in the body frame.
  const Vec3 v_air_body = r.transpose() * (x.velocity - wind.velocity_mps);
  const Vec3 drag_body = -p.drag_coeff_n_per_mps2.cwiseProduct(signed_square(v_air_body));
  const Vec3 omega_air = x.body_rate - r.transpose() * wind.angular_velocity_radps;
  const Vec3 drag_torque = -p.rot_drag_coeff_nm_per_radps2.cwiseProduct(signed_square(omega_air));

  // Rotor gyroscopic term J_m omega_m wbar, wbar = [-q p 0].
  double omega_m = 0.0;
  if (p.rotor_inertia_kgm2 > 0.0) {
    const double inv_kt = 1.0 / p.thrust_coeff_n_per_radps2;
    for (int i = 0; i < n; ++i)
      omega_m += p.rotors[i].spin * std::sqrt(std::max(x.rotor_thrust(i), 0.0) * inv_kt);
  }
  const Vec3& w = x.body_rate;
  const Vec3 gyro = p.rotor_inertia_kgm2 * omega_m * Vec3(-w.y(), w.x(), 0.0);

  dx->position = x.velocity;
  const Vec3 force_world = r * (Vec3(0.0, 0.0, thrust_total) + drag_body);
  dx->velocity = force_world / p.mass_kg + gravity_enu();  // eq. (1)
  // q' = 1/2 q (x) [0, omega]
  const Quat qdot = q * Quat(0.0, w.x(), w.y(), w.z());
  dx->attitude = 0.5 * Vec4(qdot.w(), qdot.x(), qdot.y(), qdot.z());
  const Vec3 jw = p.inertia_kgm2 * w;
  dx->body_rate = inertia_inv_ * (-w.cross(jw) + gyro + rotor_torque + drag_torque);  // eq. (2)
  const double inv_tau = 1.0 / p.motor_time_constant_s;
  dx->rotor_thrust = (cmd - x.rotor_thrust) * inv_tau;

  if (out != nullptr) {
    out->wind = wind;
    out->acceleration_mps2 = dx->velocity;
    out->drag_force_n = r * drag_body;
    out->drag_torque_nm = drag_torque;
    out->rotor_torque_nm = rotor_torque;
    out->gyro_torque_nm = gyro;
    out->total_thrust_n = thrust_total;
    out->rotor_speed_sum_radps = omega_m;
  }
}

void Multirotor::single_step(const RotorVector& cmd) noexcept {
  WindSample wind;
  if (wind_ != nullptr) {
    wind_->advance(state_.time_s, state_.position_m, state_.velocity_mps);
    wind = wind_->sample(state_.time_s, state_.position_m);
  }
  const double h = dt_s_;
  Integrand x0{state_.position_m, state_.velocity_mps,
               Vec4(state_.attitude.w(), state_.attitude.x(), state_.attitude.y(), state_.attitude.z()),
               state_.body_rate_radps, state_.rotor_thrust_n};
  Derivative k1, k2, k3, k4;
  auto advance = [](const Integrand& x, const Derivative& k, double s) {
    return Integrand{x.position + s * k.position, x.velocity + s * k.velocity, x.attitude + s * k.attitude,
                     x.body_rate + s * k.body_rate, x.rotor_thrust + s * k.rotor_thrust};
  };
  derivative(x0, cmd, wind, &k1, &outputs_);
  derivative(advance(x0, k1, 0.5 * h), cmd, wind, &k2, nullptr);
  derivative(advance(x0, k2, 0.5 * h), cmd, wind, &k3, nullptr);
  derivative(advance(x0, k3, h), cmd, wind, &k4, nullptr);
  const double c = h / 6.0;
  state_.position_m += c * (k1.position + 2.0 * k2.position + 2.0 * k3.position + k4.position);
  state_.velocity_mps += c * (k1.velocity + 2.0 * k2.velocity + 2.0 * k3.velocity + k4.velocity);
  Vec4 qv = x0.attitude + c * (k1.attitude + 2.0 * k2.attitude + 2.0 * k3.attitude + k4.attitude);
  qv.normalize();
  if (qv(0) < 0.0) qv = -qv;
  state_.attitude = quat_from_vec(qv);
  state_.body_rate_radps += c * (k1.body_rate + 2.0 * k2.body_rate + 2.0 * k3.body_rate + k4.body_rate);
  state_.rotor_thrust_n +=
      c * (k1.rotor_thrust + 2.0 * k2.rotor_thrust + 2.0 * k3.rotor_thrust + k4.rotor_thrust);
  state_.time_s += h;
  ground_contact(x0.position.z());
}

Status Multirotor::set_ground_height_m(double z_m) noexcept {
  if (std::isnan(z_m) || z_m == std::numeric_limits<double>::infinity())
    return Status::make(StatusCode::kInvalidInput, "ground_height_m = %g: must be finite or -inf", z_m);
  ground_z_m_ = z_m;
  return Status::ok();
}

void Multirotor::ground_contact(double z_before_m) noexcept {
  MultirotorState& s = state_;
  const double g0 = ground_z_m_;
  if (!(s.position_m.z() < g0)) {
    if (s.position_m.z() > g0) s.on_ground = false;
    return;
  }
  if (!s.on_ground) {
    // Arrival: the time by linear interpolation of the altitude over the step, the speed
    // at the end of the step (within g dt of the crossing's).
    const double dz = z_before_m - s.position_m.z();
    const double frac = dz > 0.0 ? std::clamp((z_before_m - g0) / dz, 0.0, 1.0) : 1.0;
    ++s.touchdowns;
    if (s.touchdowns == 1) s.first_touchdown_time_s = s.time_s - (1.0 - frac) * dt_s_;
    s.impact_speed_mps = std::max(s.impact_speed_mps, s.velocity_mps.norm());
  }
  s.on_ground = true;
  s.position_m.z() = g0;
  s.velocity_mps.z() = std::max(0.0, s.velocity_mps.z());
  // Coulomb friction on the horizontal velocity, at most stopping it in this step.
  const double vh = std::hypot(s.velocity_mps.x(), s.velocity_mps.y());
  if (vh > 0.0) {
    const double keep = std::max(0.0, 1.0 - kGroundFriction * kGravity * dt_s_ / vh);
    s.velocity_mps.x() *= keep;
    s.velocity_mps.y() *= keep;
  }
}

Status Multirotor::step(const double* rotor_thrust_cmd_n, int count, int steps) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "multirotor: not configured");
  if (rotor_thrust_cmd_n == nullptr || count != vehicle_.rotor_count)
    return Status::make(StatusCode::kInvalidInput, "rotor_thrust_cmd_n: has %d entries, expected %d", count,
                        vehicle_.rotor_count);
  if (steps < 1 || steps > 100000000)
    return Status::make(StatusCode::kInvalidInput, "steps = %d: must be in [1, 1e8]", steps);
  RotorVector cmd(count);
  for (int i = 0; i < count; ++i) {
    const double f = rotor_thrust_cmd_n[i];
    if (!std::isfinite(f))
      return Status::make(StatusCode::kInvalidInput, "rotor_thrust_cmd_n[%d] = %g: must be finite", i, f);
    cmd(i) = std::clamp(f, vehicle_.rotor_thrust_min_n, vehicle_.rotor_thrust_max_n);
  }
  for (int k = 0; k < steps; ++k) single_step(cmd);
  if (!all_finite(state_.position_m) || !all_finite(state_.velocity_mps) ||
      !all_finite(state_.body_rate_radps))
    return Status::make(StatusCode::kNumerical, "multirotor: state became non-finite at t = %.6g s",
                        state_.time_s);
  return Status::ok();
}

}  // namespace urbanflight
