#include "urbanflight/vehicle/vehicle_params.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>
#include <cstdio>
#include <limits>

namespace urbanflight {
namespace {

// The four singular values of the 4 x n allocation matrix, largest first (0 for the missing
// ones when n < 4). Padded with zeros to a square kMaxRotors x kMaxRotors matrix, B keeps its
// singular values (the padding adds zeros, sorted last), and a square matrix needs no QR
// preconditioner. JacobiSVD<AllocationMatrix> itself (dynamic columns) instantiates Eigen's
// column-pivoting QR preconditioners, most of this unit's compile time before (scripts/tu_times.sh,
// docs/build.md "Build time").
Eigen::Vector4d allocation_singular_values(const AllocationMatrix& b) noexcept {
  using Square = Eigen::Matrix<double, kMaxRotors, kMaxRotors>;
  Square s = Square::Zero();
  s.topLeftCorner(4, b.cols()) = b;
  const Eigen::JacobiSVD<Square, Eigen::NoQRPreconditioner> svd(s);
  // compute() leaves the singular values unset for a non-finite matrix (validate() has checked
  // every entry before); returning zeros then also keeps GCC from warning of their use.
  if (svd.info() != Eigen::Success) return Eigen::Vector4d::Zero();
  return svd.singularValues().head<4>();
}

}  // namespace

Status VehicleParams::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("mass_kg", mass_kg));
  if (!all_finite(inertia_kgm2))
    return Status::make(StatusCode::kInvalidInput, "inertia_kgm2: must be finite");
  if ((inertia_kgm2 - inertia_kgm2.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * inertia_kgm2.cwiseAbs().maxCoeff())
    return Status::make(StatusCode::kInvalidInput, "inertia_kgm2: must be symmetric");
  {
    Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia_kgm2, Eigen::EigenvaluesOnly);
    const Vec3 ev = eig.eigenvalues();
    if (ev.minCoeff() <= 0.0)
      return Status::make(StatusCode::kInvalidInput,
                          "inertia_kgm2: must be positive definite (smallest eigenvalue %.6g)",
                          ev.minCoeff());
    // Triangle inequality of principal moments: a rigid body satisfies I1 + I2 >= I3.
    // 2 % slack admits measured data (RotorPy's Crazyflie is 1 % short of it).
    if (ev(0) + ev(1) < ev(2) * (1.0 - 0.02))
      return Status::make(StatusCode::kInvalidInput,
                          "inertia_kgm2: principal moments %.6g, %.6g, %.6g violate the triangle "
                          "inequality of a rigid body",
                          ev(0), ev(1), ev(2));
  }
  if (rotor_count < 3 || rotor_count > kMaxRotors)
    return Status::make(StatusCode::kInvalidInput, "rotor_count = %d: must be in [3, %d]", rotor_count,
                        kMaxRotors);
  for (int i = 0; i < rotor_count; ++i) {
    const Rotor& r = rotors[i];
    if (!all_finite(r.position_m))
      return Status::make(StatusCode::kInvalidInput, "rotors[%d].position_m: must be finite", i);
    if (r.spin != 1 && r.spin != -1)
      return Status::make(StatusCode::kInvalidInput, "rotors[%d].spin = %d: must be +1 or -1", i, r.spin);
    if (!std::isfinite(r.radius_m) || r.radius_m <= 0.0)
      return Status::make(StatusCode::kInvalidInput, "rotors[%d].radius_m = %.6g: must be finite and > 0", i,
                          r.radius_m);
    for (int j = 0; j < i; ++j) {
      const double d = (r.position_m - rotors[j].position_m).norm();
      if (d < 1e-6)
        return Status::make(StatusCode::kInvalidInput,
                            "rotors[%d].position_m: coincides with rotors[%d] (distance %.3g m)", i, j, d);
    }
  }
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("thrust_coeff_n_per_radps2", thrust_coeff_n_per_radps2));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("torque_coeff_nm_per_radps2", torque_coeff_nm_per_radps2));
  // Both coefficients may be finite and positive while their ratio (the yaw row of the
  // allocation matrix) overflows, e.g. a subnormal thrust coefficient.
  // (Tested without dividing: the overflow itself would raise FE_OVERFLOW under FP traps.)
  if (thrust_coeff_n_per_radps2 < 1.0 &&
      torque_coeff_nm_per_radps2 > thrust_coeff_n_per_radps2 * std::numeric_limits<double>::max())
    return Status::make(StatusCode::kInvalidInput,
                        "torque_coeff_nm_per_radps2 / thrust_coeff_n_per_radps2 = %.6g / %.6g: the "
                        "ratio must be finite",
                        torque_coeff_nm_per_radps2, thrust_coeff_n_per_radps2);
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("motor_time_constant_s", motor_time_constant_s));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("rotor_thrust_min_n", rotor_thrust_min_n));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("rotor_thrust_max_n", rotor_thrust_max_n));
  if (rotor_thrust_max_n <= rotor_thrust_min_n)
    return Status::invalid("rotor_thrust_max_n", rotor_thrust_max_n, "must exceed rotor_thrust_min_n");
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("rotor_inertia_kgm2", rotor_inertia_kgm2));
  for (int k = 0; k < 3; ++k) {
    static const char* kDrag[3] = {"drag_coeff_n_per_mps2[0]", "drag_coeff_n_per_mps2[1]",
                                   "drag_coeff_n_per_mps2[2]"};
    static const char* kRot[3] = {"rot_drag_coeff_nm_per_radps2[0]", "rot_drag_coeff_nm_per_radps2[1]",
                                  "rot_drag_coeff_nm_per_radps2[2]"};
    URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative(kDrag[k], drag_coeff_n_per_mps2(k)));
    URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative(kRot[k], rot_drag_coeff_nm_per_radps2(k)));
  }
  if (!std::isfinite(max_tilt_rad) || max_tilt_rad <= 0.0 || max_tilt_rad >= 0.5 * kPi)
    return Status::invalid("max_tilt_rad", max_tilt_rad, "must be in (0, pi/2)");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("max_body_rate_radps", max_body_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("max_angular_accel_radps2", max_angular_accel_radps2));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("max_yaw_rate_radps", max_yaw_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("max_yaw_accel_radps2", max_yaw_accel_radps2));

  // The layout must command thrust, roll, pitch and yaw independently.
  const AllocationMatrix b = allocation_matrix(*this);
  const Eigen::Vector4d sv = allocation_singular_values(b);
  const double tol = 1e-9 * sv(0);
  if (sv(3) <= tol) {
    const bool no_yaw =
        b.row(3).cwiseAbs().maxCoeff() < 1e-12 || std::abs(b.row(3).sum()) == b.row(3).cwiseAbs().sum();
    if (no_yaw)
      return Status::make(StatusCode::kInvalidInput,
                          "rotors[].spin: the layout cannot produce yaw torque (all rotors spin the "
                          "same way)");
    return Status::make(StatusCode::kInvalidInput,
                        "rotors: the layout cannot produce thrust, roll, pitch and yaw torque "
                        "independently (allocation matrix rank < 4, singular value %.3g)",
                        sv(3));
  }
  if (total_thrust_max_n() <= weight_n())
    return Status::make(StatusCode::kInvalidInput,
                        "rotor_thrust_max_n = %.6g: %d rotors give %.6g N, not above the weight "
                        "%.6g N",
                        rotor_thrust_max_n, rotor_count, total_thrust_max_n(), weight_n());
  return Status::ok();
}

AllocationMatrix allocation_matrix(const VehicleParams& p) noexcept {
  AllocationMatrix b(4, p.rotor_count);
  const double kappa = p.torque_to_thrust_ratio_m();
  for (int i = 0; i < p.rotor_count; ++i) {
    const Vec3& r = p.rotors[i].position_m;
    // tau = r x (f e3) = f [r_y, -r_x, 0]
    b(0, i) = 1.0;
    b(1, i) = r.y();
    b(2, i) = -r.x();
    b(3, i) = -p.rotors[i].spin * kappa;  // reaction torque on the body opposes the spin
  }
  return b;
}

Status hover_rotor_thrust(const VehicleParams& p, RotorVector* thrust_n) noexcept {
  const AllocationMatrix b = allocation_matrix(p);
  const Vec4 wrench(p.weight_n(), 0.0, 0.0, 0.0);
  // Minimum-norm solution f = B^T (B B^T)^-1 w.
  const Eigen::Matrix4d bbt = b * b.transpose();
  Eigen::LDLT<Eigen::Matrix4d> ldlt(bbt);
  if (ldlt.info() != Eigen::Success)
    return Status::make(StatusCode::kNumerical, "allocation matrix is singular");
  *thrust_n = b.transpose() * ldlt.solve(wrench);
  for (int i = 0; i < p.rotor_count; ++i) {
    const double f = (*thrust_n)(i);
    if (f < p.rotor_thrust_min_n || f > p.rotor_thrust_max_n)
      return Status::make(StatusCode::kInfeasible,
                          "hover thrust of rotor %d is %.6g N, outside [%.6g, %.6g] N", i, f,
                          p.rotor_thrust_min_n, p.rotor_thrust_max_n);
  }
  return Status::ok();
}

}  // namespace urbanflight
