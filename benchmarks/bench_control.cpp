// One full control step: estimator, position loop, baseline + augmentation, allocation (S1000).
#include "bench_common.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;

int main() {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive);
  ControlStack stack;
  if (!stack.configure(c).is_ok()) return 1;
  EstimatorMeasurement meas;
  meas.thrust_n = c.vehicle.weight_n();
  meas.velocity_mps = Vec3(3.0, 1.0, 0.1);
  meas.attitude = Quat(Eigen::AngleAxisd(0.1, Vec3(0.3, 1.0, 0.2).normalized()));
  meas.body_rate_radps = Vec3(0.1, -0.05, 0.2);
  meas.rotor_speed_sum_radps = 10.0;
  ReferenceSample ref;
  ref.position_m = Vec3(0.2, -0.1, 20.0);
  ref.velocity_mps = Vec3(3.0, 0.8, 0.0);
  ref.acceleration_mps2 = Vec3(0.5, -0.2, 0.0);
  ref.yaw_rad = 0.3;
  double t = 0.0;
  const bench::Stats ns = bench::sample_ns(
      [&] {
        t += 1e-3;
        ref.position_m.x() = 0.2 + 1e-3 * std::sin(t);
        (void)stack.step(meas, Vec3(0.0, 0.0, 20.0), ref);
        bench::do_not_optimize(stack.allocation.rotor_thrust_n(0));
      },
      20000);
  bench::report_row(
      "control_step_s1000", ns, 1000.0,
      "estimator + position loop + augmentation + allocation; p99 over 101 batches of 20 000 steps");
  return 0;
}
