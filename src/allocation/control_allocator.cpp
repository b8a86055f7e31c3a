#include "urbanflight/allocation/control_allocator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanflight {
namespace {

// The SVDs of the rank checks and of the 3-axis pseudo-inverse, of the (rows x n) allocation
// matrix padded with zeros to a square kMaxRotors x kMaxRotors matrix: the padding adds zero
// singular values (sorted last) and leaves the pseudo-inverse's top-left n x rows block equal to
// that of the unpadded matrix, and a square matrix needs no QR preconditioner. The two
// JacobiSVDs of dynamic shapes this replaces instantiated Eigen's column-pivoting QR
// preconditioners, most of this unit's compile time before (scripts/tu_times.sh, docs/build.md
// "Build time"); both uses now share one fixed-size instantiation, which never allocates.
using PaddedMatrix = Eigen::Matrix<double, kMaxRotors, kMaxRotors>;
using PaddedSvd = Eigen::JacobiSVD<PaddedMatrix, Eigen::NoQRPreconditioner>;

template <class Block>
PaddedMatrix padded(const Block& b) noexcept {
  PaddedMatrix s = PaddedMatrix::Zero();
  s.topLeftCorner(b.rows(), b.cols()) = b;
  return s;
}

}  // namespace

Status ControlAllocator::configure(const VehicleParams& vehicle) noexcept {
  configured_ = false;
  URBANFLIGHT_RETURN_IF_ERROR(vehicle.validate());
  vehicle_ = vehicle;
  b_ = allocation_matrix(vehicle);
  {
    // What the rotors can produce at most, per priority group (see allocate()).
    const double total = vehicle.rotor_count * vehicle.rotor_thrust_max_n;
    double arm = 0.0;
    for (int i = 0; i < vehicle.rotor_count; ++i)
      arm = std::max(arm, vehicle.rotors[i].position_m.head<2>().norm());
    auto cap = [](double x) { return std::isfinite(x) ? std::clamp(x, 1e-300, 1e150) : 1e150; };
    command_bound_[0] = cap(1e3 * total);
    command_bound_[1] = cap(1e3 * total * arm);
    command_bound_[2] = cap(1e3 * total * std::abs(vehicle.torque_to_thrust_ratio_m()));
  }
  failed_.fill(false);
  rebuild();
  last_ = AllocationResult{};
  last_.rotor_thrust_n = RotorVector::Zero(vehicle.rotor_count);
  configured_ = true;
  return Status::ok();
}

int ControlAllocator::active_rotor_count() const noexcept {
  int n = 0;
  for (int i = 0; i < vehicle_.rotor_count; ++i) n += failed_[i] ? 0 : 1;
  return n;
}

double ControlAllocator::max_balanced_thrust_n() const noexcept {
  if (!configured_) return 0.0;
  double t = std::numeric_limits<double>::infinity();
  for (int i = 0; i < vehicle_.rotor_count; ++i)
    if (!failed_[i] && pinv_(i, 0) > 1e-12) t = std::min(t, vehicle_.rotor_thrust_max_n / pinv_(i, 0));
  return std::isfinite(t) ? t : 0.0;
}

void ControlAllocator::rebuild() noexcept {
  const int n = vehicle_.rotor_count;
  AllocationMatrix ba = b_;
  for (int i = 0; i < n; ++i)
    if (failed_[i]) ba.col(i).setZero();
  // Rank check on the active columns: drop yaw first if four axes are not available.
  const PaddedSvd svd(padded(ba));
  const auto sv = svd.singularValues();
  yaw_controllable_ = sv(3) > 1e-9 * sv(0);
  roll_pitch_controllable_ = true;
  pinv_.setZero(n, 4);
  if (yaw_controllable_) {
    const Eigen::Matrix4d g = ba * ba.transpose();
    pinv_ = ba.transpose() * g.inverse();
  } else {
    // Thrust, roll and pitch only. With too few active rotors even these three are not
    // independent (e.g. two rotors left): the Gram matrix is singular and its inverse
    // would give NaN thrusts. The SVD's minimum-norm least-squares solve is the
    // pseudo-inverse for any rank (0 when no rotor is left).
    PaddedSvd svd3(padded(ba.topRows<3>()), Eigen::ComputeFullU | Eigen::ComputeFullV);
    svd3.setThreshold(1e-9);
    roll_pitch_controllable_ = svd3.rank() == 3;
    const Eigen::Matrix<double, kMaxRotors, 3> unit = PaddedMatrix::Identity().leftCols<3>();
    pinv_.leftCols<3>() = svd3.solve(unit).topRows(n);
  }
}

Status ControlAllocator::set_rotor_failed(int rotor, bool failed) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "allocator: not configured");
  if (rotor < 0 || rotor >= vehicle_.rotor_count)
    return Status::make(StatusCode::kInvalidInput, "rotor = %d: must be in [0, %d)", rotor,
                        vehicle_.rotor_count);
  failed_[rotor] = failed;
  rebuild();
  if (!roll_pitch_controllable_)
    return Status::make(StatusCode::kInfeasible,
                        "rotor %d failed: the %d remaining rotors cannot produce thrust, roll and "
                        "pitch torque independently; allocating the least-squares part",
                        rotor, active_rotor_count());
  if (!yaw_controllable_)
    return Status::make(StatusCode::kInfeasible,
                        "rotor %d failed: the %d remaining rotors cannot produce yaw torque; yaw is "
                        "given up",
                        rotor, active_rotor_count());
  return Status::ok();
}

Status ControlAllocator::allocate(double thrust_n, const Vec3& torque_nm, AllocationResult* out) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "allocator: not configured");
  if (!std::isfinite(thrust_n) || !all_finite(torque_nm)) {
    if (out != nullptr) *out = last_;
    return Status::make(StatusCode::kInvalidInput,
                        "allocation input: thrust_n = %g, torque_nm = [%g %g %g] must be finite; "
                        "holding the last output",
                        thrust_n, torque_nm.x(), torque_nm.y(), torque_nm.z());
  }
  const int n = vehicle_.rotor_count;
  const double lo = vehicle_.rotor_thrust_min_n, hi = vehicle_.rotor_thrust_max_n;
  const Vec4 w(thrust_n, torque_nm.x(), torque_nm.y(), torque_nm.z());
  // The command the allocation works on: each priority group limited to 1e3 times what
  // the rotors can produce (the result saturates the same way), so that a huge but finite
  // command (e.g. 1e307 N m) cannot overflow pinv * w into inf - inf = NaN thrusts.
  // The report (unallocated) is against the real command w.
  Vec4 wc = w;
  if (std::abs(wc(0)) > command_bound_[0]) wc(0) = std::copysign(command_bound_[0], wc(0));
  const double rp = std::hypot(wc(1), wc(2));
  if (rp > command_bound_[1]) wc.segment<2>(1) *= command_bound_[1] / rp;
  if (std::abs(wc(3)) > command_bound_[2]) wc(3) = std::copysign(command_bound_[2], wc(3));
  AllocationResult r;
  r.yaw_controllable = yaw_controllable_;

  // Unit-thrust, roll/pitch and yaw directions over the active rotors.
  const RotorVector u = pinv_.col(0);
  const RotorVector a = pinv_.col(1) * wc(1) + pinv_.col(2) * wc(2);
  const RotorVector y = pinv_.col(3) * wc(3);

  RotorVector f = u * wc(0) + a + y;
  bool inside = true;
  for (int i = 0; i < n; ++i)
    if (!failed_[i] && (f(i) < lo - 1e-12 || f(i) > hi + 1e-12)) inside = false;

  if (!inside) {
    r.saturated = true;
    // Step 1: largest s with a collective c such that lo <= c u_i + s a_i <= hi
    // for all active i. Each pair (i, j) gives (lo - s a_i)/u_i <= (hi - s a_j)/u_j,
    // linear in s. Rotors with u_i <= 0 cannot be helped by the collective.
    double s_max = 1.0;
    for (int i = 0; i < n; ++i) {
      if (failed_[i]) continue;
      if (u(i) <= 1e-12) {
        // lo <= s a_i <= hi must hold on its own
        if (a(i) > 0) s_max = std::min(s_max, hi / a(i));
        if (a(i) < 0) s_max = std::min(s_max, lo / a(i));
        continue;
      }
      for (int j = 0; j < n; ++j) {
        if (failed_[j] || u(j) <= 1e-12) continue;
        // lo/u_i - hi/u_j <= s (a_i/u_i - a_j/u_j)
        const double lhs = lo / u(i) - hi / u(j);
        const double coef = a(i) / u(i) - a(j) / u(j);
        if (coef < -1e-15) s_max = std::min(s_max, lhs / coef);
        // coef >= 0: lhs <= 0 always holds since lo < hi and u > 0
      }
    }
    s_max = std::clamp(s_max, 0.0, 1.0);
    // Step 2: collective closest to the command within the interval left.
    double c_lo = -std::numeric_limits<double>::infinity();
    double c_hi = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (failed_[i] || u(i) <= 1e-12) continue;
      c_lo = std::max(c_lo, (lo - s_max * a(i)) / u(i));
      c_hi = std::min(c_hi, (hi - s_max * a(i)) / u(i));
    }
    const double c = c_lo <= c_hi ? std::clamp(wc(0), c_lo, c_hi) : 0.5 * (c_lo + c_hi);
    const RotorVector f0 = u * c + a * s_max;
    // Step 3: yaw with what range is left.
    double k = 1.0;
    for (int i = 0; i < n; ++i) {
      if (failed_[i]) continue;
      if (y(i) > 1e-15) k = std::min(k, (hi - f0(i)) / y(i));
      if (y(i) < -1e-15) k = std::min(k, (lo - f0(i)) / y(i));
    }
    k = std::clamp(k, 0.0, 1.0);
    f = f0 + k * y;
    r.roll_pitch_scale = s_max;
    r.yaw_scale = k;
  }
  for (int i = 0; i < n; ++i) f(i) = failed_[i] ? 0.0 : std::clamp(f(i), lo, hi);
  r.rotor_thrust_n = f;
  r.allocated = b_ * f;
  r.unallocated = w - r.allocated;
  if (!yaw_controllable_) r.yaw_scale = 0.0;
  last_ = r;
  if (out != nullptr) *out = r;
  return Status::ok();
}

}  // namespace urbanflight
