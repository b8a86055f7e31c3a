#include "urbanflight/control/gain_identification.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace urbanflight {

Status GainIdentifierParams::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("learning_rate_per_s", learning_rate_per_s));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("novelty", novelty));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("min_regressor", min_regressor));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("min_interval_s", min_interval_s));
  if (!(rank_threshold > 0.0 && rank_threshold < 1.0))
    return Status::invalid("rank_threshold", rank_threshold, "must be in (0, 1)");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("min_scale", min_scale));
  if (!(std::isfinite(max_scale) && max_scale > min_scale))
    return Status::invalid("max_scale", max_scale, "must be finite and > min_scale");
  return Status::ok();
}

Status GainIdentifier::configure(const Vec3& nominal_gains, const GainIdentifierParams& params,
                                 double dt_s) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(params.validate());
  for (int i = 0; i < 3; ++i)
    if (!(std::isfinite(nominal_gains(i)) && nominal_gains(i) > 0.0))
      return Status::invalid("nominal_gains", nominal_gains(i), "must be finite and > 0");
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) return Status::invalid("dt_s", dt_s, "must be > 0");
  // Forward Euler of theta' = -gamma (S + eps I)^-1 S theta_tilde: stable while gamma dt < 2
  // (the eigenvalues of (S + eps I)^-1 S are in [0, 1)).
  if (params.learning_rate_per_s * dt_s > 1.0)
    return Status::invalid("learning_rate_per_s", params.learning_rate_per_s, "must be <= 1 / dt_s");
  params_ = params;
  k0_ = nominal_gains;
  dt_s_ = dt_s;
  reset();
  return Status::ok();
}

void GainIdentifier::reset() noexcept {
  theta_ = Vec3::Ones();
  n_ = 0;
  s_.setZero();
  b_.setZero();
  s_min_ = 0.0;
  a_.setZero();
  last_phi_.setZero();
  since_admit_s_ = params_.min_interval_s;
  steps_ = kConfidenceEvery;
  out_ = GainIdentification{};
  out_.gains = k0_;
  out_.gains_std = (params_.max_scale - params_.min_scale) * k0_;
}

double GainIdentifier::min_eigenvalue(const Mat3& s) const noexcept {
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(s, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

void GainIdentifier::record(const Vec3& phi, double y) noexcept {
  since_admit_s_ += dt_s_;
  if (!all_finite(phi) || !std::isfinite(y)) return;
  const Vec3 p = k0_.cwiseProduct(phi);
  const double pn = p.norm();
  if (pn < params_.min_regressor || since_admit_s_ < params_.min_interval_s) return;
  if ((p - last_phi_).norm() < params_.novelty * pn) return;
  if (n_ < kStack) {
    phi_[static_cast<std::size_t>(n_)] = p;
    y_[static_cast<std::size_t>(n_)] = y;
    ++n_;
    s_ += p * p.transpose();
    b_ += p * y;
    s_min_ = min_eigenvalue(s_);
  } else {
    // Replace the pair whose replacement gives the largest lambda_min(S), if it grows.
    int best = -1;
    double best_min = s_min_;
    const Mat3 pp = p * p.transpose();
    for (int j = 0; j < kStack; ++j) {
      const Vec3& q = phi_[static_cast<std::size_t>(j)];
      const double m = min_eigenvalue(s_ - q * q.transpose() + pp);
      if (m > best_min) {
        best_min = m;
        best = j;
      }
    }
    if (best < 0) return;
    const std::size_t j = static_cast<std::size_t>(best);
    s_ += pp - phi_[j] * phi_[j].transpose();
    b_ += p * y - phi_[j] * y_[j];
    phi_[j] = p;
    y_[j] = y;
    // Recomputed from the stack now and then would bound the round-off of the running
    // sums; with kStack terms of similar size it stays at the 1e-15 level over a flight.
    s_min_ = best_min;
  }
  last_phi_ = p;
  since_admit_s_ = 0.0;
  refresh_direction();
}

void GainIdentifier::refresh_confidence() noexcept {
  out_.recorded = n_;
  out_.gains = k0_.cwiseProduct(theta_);
  const Vec3 wide = (params_.max_scale - params_.min_scale) * k0_;
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(s_, Eigen::EigenvaluesOnly);
  const double lmax = es.eigenvalues()(2);
  const double lmin = es.eigenvalues()(0);
  out_.rank_ratio = lmax > 0.0 ? std::max(0.0, lmin / lmax) : 0.0;
  out_.identified = n_ >= 4 && out_.rank_ratio >= params_.rank_threshold;
  out_.residual_rms = 0.0;
  if (!out_.identified) {
    out_.gains_std = wide;
    return;
  }
  const Mat3 s_inv = s_.inverse();
  const Vec3 theta_ls = -(s_inv * b_);
  double r2 = 0.0;
  for (int j = 0; j < n_; ++j) {
    const double r = phi_[static_cast<std::size_t>(j)].dot(theta_) + y_[static_cast<std::size_t>(j)];
    r2 += r * r;
  }
  const double sigma2 = r2 / std::max(1, n_ - 3);
  out_.residual_rms = std::sqrt(r2 / n_);
  for (int i = 0; i < 3; ++i) {
    const double d = theta_(i) - theta_ls(i);
    const double var = sigma2 * std::max(0.0, s_inv(i, i)) + d * d;
    out_.gains_std(i) = std::min(wide(i), k0_(i) * std::sqrt(var));
  }
}

void GainIdentifier::refresh_direction() noexcept {
  // (S + eps I)^-1, eps = 1e-9 tr S: the least-squares (Newton) direction of the stack's
  // cost, regularised where S is (nearly) singular.
  const double tr = s_.trace();
  a_ = tr > 0.0 ? Mat3((s_ + 1e-9 * tr * Mat3::Identity()).inverse()) : Mat3::Zero();
}

const GainIdentification& GainIdentifier::update() noexcept {
  if (n_ > 0) {
    const Vec3 g = -params_.learning_rate_per_s * (a_ * (s_ * theta_ + b_));
    for (int i = 0; i < 3; ++i)
      theta_(i) = std::clamp(theta_(i) + dt_s_ * g(i), params_.min_scale, params_.max_scale);
  }
  // The confidence (an eigen-decomposition, an inverse and the stack's residuals) every
  // kConfidenceEvery steps; the gains every step.
  out_.gains = k0_.cwiseProduct(theta_);
  if (++steps_ >= kConfidenceEvery) {
    steps_ = 0;
    refresh_confidence();
  }
  return out_;
}

}  // namespace urbanflight
