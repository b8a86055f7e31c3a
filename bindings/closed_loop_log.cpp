#include "closed_loop_log.hpp"

#include <algorithm>
#include <vector>

namespace urbanflight::bindings {
namespace {

std::vector<py::ssize_t> shape(int n, int cols) {
  return cols == 1 ? std::vector<py::ssize_t>{n} : std::vector<py::ssize_t>{n, cols};
}

py::array_t<double> rows(const std::vector<double>& v, int n, int cols) {
  py::array_t<double> a(shape(n, cols));
  if (n > 0) std::copy(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n) * cols, a.mutable_data());
  return a;
}

py::array_t<bool> flags(const std::vector<unsigned char>& v, int n, int cols) {
  py::array_t<bool> a(shape(n, cols));
  bool* d = a.mutable_data();
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n) * cols; ++i)
    d[i] = v[static_cast<size_t>(i)] != 0;
  return a;
}

}  // namespace

py::dict closed_loop_log_dict(const ClosedLoopLog& log) {
  const int k = log.samples;
  py::dict d;
  d["time"] = rows(log.time_s, k, 1);
  d["position"] = rows(log.position_m, k, 3);
  d["reference_position"] = rows(log.reference_position_m, k, 3);
  d["velocity"] = rows(log.velocity_mps, k, 3);
  d["euler"] = rows(log.euler_rad, k, 3);
  d["euler_command"] = rows(log.euler_com_rad, k, 3);
  d["thrust_n"] = rows(log.thrust_n, k, 1);
  d["rotor_thrust_n"] = rows(log.rotor_thrust_n, k, log.rotor_count);
  d["drag_force_true_n"] = rows(log.drag_force_true_n, k, 3);
  d["drag_force_hat_n"] = rows(log.drag_force_hat_n, k, 3);
  d["drag_torque_true_nm"] = rows(log.drag_torque_true_nm, k, 3);
  d["drag_torque_hat_nm"] = rows(log.drag_torque_hat_nm, k, 3);
  d["wind_true"] = rows(log.wind_true_mps, k, 3);
  d["wind_hat"] = rows(log.wind_hat_mps, k, 3);
  d["air_angular_velocity_true"] = rows(log.air_angular_velocity_true_radps, k, 3);
  d["air_angular_velocity_hat"] = rows(log.air_angular_velocity_hat_radps, k, 3);
  d["altitude_gains"] = rows(log.altitude_gains, k, 3);
  d["attitude_kp"] = rows(log.attitude_kp, k, 3);
  d["attitude_ki"] = rows(log.attitude_ki, k, 3);
  d["attitude_kd"] = rows(log.attitude_kd, k, 3);
  d["altitude_gains_std"] = rows(log.altitude_gains_std, k, 3);
  d["attitude_kp_std"] = rows(log.attitude_kp_std, k, 3);
  d["attitude_ki_std"] = rows(log.attitude_ki_std, k, 3);
  d["attitude_kd_std"] = rows(log.attitude_kd_std, k, 3);
  d["gains_identified"] = flags(log.gains_identified, k, 4);
  d["saturated"] = flags(log.saturated, k, 1);
  d["wind_observable"] = flags(log.wind_observable, k, 3);
  d["air_rate_observable"] = flags(log.air_rate_observable, k, 3);
  return d;
}

void add_tracking_metrics(const ClosedLoopMetrics& met, py::dict& d) {
  d["rms_position_error_m"] = met.rms_position_error_m;
  d["max_position_error_m"] = met.max_position_error_m;
  d["max_tilt_rad"] = met.max_tilt_rad;
  d["rms_euler_error_rad"] = met.rms_euler_error_rad;
  d["saturated_fraction"] = met.saturated_fraction;
}

}  // namespace urbanflight::bindings
