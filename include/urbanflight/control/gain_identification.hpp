// Identification of one PID loop of the baseline autopilot by concurrent learning on
// recorded data (docs/control.md, section 3, "Gain identification").
//
// The autopilot's part of the actuator output is measurable: the rotors report what
// they produce (thrust and torque from rotor speeds, as ESC telemetry gives them), the
// augmentation knows its own command and the feedforward, so through the same actuator
// lag on both sides (lag() of adaptive_augmentation.hpp)
//   y = lag(applied) - lag(u_ff + u_a) = lag(u_bl) = -k . lag(phi),   phi = [e, e_i, e_v].
// With theta = k / k0 (gains relative to nominal) and the scaled regressor
// phi_bar = k0 o lag(phi) (each entry the nominal loop's contribution to the command):
//   y = -theta . phi_bar.
// A history stack of kStack recorded pairs (phi_bar_j, y_j) is kept with the rank-
// maximising rule of Chowdhary and Johnson (2011): a new pair is admitted when it differs
// enough from the last admitted one; once the stack is full it replaces the stored pair
// whose replacement gives the largest minimum eigenvalue of S = sum_j phi_bar_j phi_bar_j^T,
// and only when that is larger than the current one. The update, a gradient of the
// stack's squared residuals preconditioned by (S + eps I)^-1 (eps = 1e-9 tr S, the
// least-squares direction),
//   theta_hat' = -gamma (S + eps I)^-1 sum_j phi_bar_j (phi_bar_j . theta_hat + y_j)
//              = -gamma (S + eps I)^-1 S (theta_hat - theta)
// makes V = |theta_hat - theta|^2 / 2 decrease as V' <= -2 gamma lambda_min / (lambda_min
// + eps) V: exponential convergence at nearly the rate gamma as soon as the recorded data
// has rank 3, however poorly conditioned, whether or not the current data is exciting (no
// persistent excitation needed); directions the data does not span do not move.
// Confidence: the residual variance of the stack s^2 = sum_j r_j^2 / (N - 3) and the
// least-squares covariance s^2 S^-1, plus the distance of theta_hat from the stack's least-squares solution (the
// part not yet converged), as a standard deviation per gain; `identified` once
// lambda_min / lambda_max of S reaches rank_threshold.
#pragma once

#include <array>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight {

struct GainIdentifierParams {
  double learning_rate_per_s = 2.0;  // gamma [1/s]: the convergence rate on rank-3 data
  double novelty = 0.2;              // admit when |phi_bar - phi_bar_last| >= novelty |phi_bar|
  double min_regressor = 1e-3;       // |phi_bar| floor, in the loop's command units
  double min_interval_s = 0.02;      // at most one admission per interval
  double rank_threshold = 1e-6;      // lambda_min / lambda_max of S for `identified`
  double min_scale = 0.1;            // projection of theta_hat onto [min_scale, max_scale]
  double max_scale = 5.0;

  Status validate() const noexcept;
};

struct GainIdentification {
  Vec3 gains = Vec3::Zero();      // k_hat = k0 o theta_hat
  Vec3 gains_std = Vec3::Zero();  // one standard deviation per gain (same units); the
                                  // projection width (max - min) x k0 while not identified
  bool identified = false;        // rank condition met on the recorded data
  int recorded = 0;               // pairs in the stack
  double rank_ratio = 0.0;        // lambda_min / lambda_max of S
  double residual_rms = 0.0;      // of the stack's pairs at theta_hat (command units)
};

// Thread safety: not safe to share; record() and update() change the stack and the
// estimate. One instance per identified loop. Allocation-free after construction.
class GainIdentifier {
 public:
  static constexpr int kStack = 20;

  Status configure(const Vec3& nominal_gains, const GainIdentifierParams& params, double dt_s) noexcept;
  // theta_hat = 1 (nominal), empty stack.
  void reset() noexcept;
  // A measured pair: the lagged regressor lag(phi) (unscaled) and y = lag(u_bl).
  // Non-finite input is ignored.
  void record(const Vec3& phi, double y) noexcept;
  // One concurrent-learning step of dt_s; returns the estimate and its confidence.
  const GainIdentification& update() noexcept;
  const GainIdentification& last() const noexcept { return out_; }

 private:
  double min_eigenvalue(const Mat3& s) const noexcept;
  void refresh_confidence() noexcept;
  void refresh_direction() noexcept;

  GainIdentifierParams params_{};
  Vec3 k0_ = Vec3::Ones();
  double dt_s_ = 0.001;
  Vec3 theta_ = Vec3::Ones();
  std::array<Vec3, kStack> phi_{};
  std::array<double, kStack> y_{};
  int n_ = 0;
  Mat3 s_ = Mat3::Zero();  // sum phi phi^T
  Vec3 b_ = Vec3::Zero();  // sum phi y
  Mat3 a_ = Mat3::Zero();  // (S + eps I)^-1
  double s_min_ = 0.0;     // lambda_min(S)
  Vec3 last_phi_ = Vec3::Zero();
  double since_admit_s_ = 0.0;
  static constexpr int kConfidenceEvery = 20;
  int steps_ = 0;
  GainIdentification out_{};
};

}  // namespace urbanflight
