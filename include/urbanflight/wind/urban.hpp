// Analytic, differentiable, time-varying urban wind over a City (docs/wind.md).
//
//   w(x, t) = U(z, t) [F(x) d + G(x) e_z] + sum_k vortex_k(x, t)
//
// d: horizontal unit vector the wind blows toward. U(z, t): logarithmic
// boundary layer U_ref(t) ln(1 + z/z0) / ln(1 + z_ref/z0), z clamped at 0.
// F = 1 + sum A_k B(r_k^2): wake deficits behind buildings (A < 0) and
// channelling beside them (A > 0); G = sum A_k B(r_k^2): updrafts at the
// upwind faces; r_k^2 a scaled ellipsoidal distance; B(u) = (1 - u)^3 on
// u < 1, a compact C2 bump. Vertical-axis vortices behind tall buildings:
// E(z) q(rho) (-dy, dx, 0), q = Gamma(t) / (2 pi) / (rho + rc^2) B(rho / R^2).
// U_ref(t) and Gamma(t) vary sinusoidally, so velocity_rate is non-zero.
//
// Everything is closed form: angular_velocity = curl/2 and velocity_rate are
// analytic. Features are listed per cell of a uniform hash grid at
// construction; sample() visits only the query's cell and never allocates.
// Inside buildings and below ground the formula is evaluated as is (finite,
// not physical): callers keep out of buildings with City::contains.
#pragma once

#include <cstdint>
#include <vector>

#include "urbanflight/core/status.hpp"
#include "urbanflight/environment/city.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight {

struct UrbanWindParams {
  double wind_direction_rad = 20.0 * kPi / 180.0;  // d = (cos, sin, 0): where the wind blows to
  double reference_speed_mps = 4.7;                // U_ref at reference_height_m
  double reference_height_m = 50.0;
  double roughness_length_m = 1.0;  // z0, dense urban (docs/wind.md)
  double speed_modulation = 0.15;   // U_ref(t) = U (1 + m sin(2 pi t / T))
  double speed_period_s = 90.0;
  double wake_deficit = 0.6;               // -A of the wake lobes
  double wake_length_per_height = 1.5;     // wake length / building height
  double channel_speedup = 0.4;            // A of the channelling lobes
  double channel_width_m = 14.0;           // lateral half-width of a channelling lobe
  double updraft_fraction = 0.3;           // A of the updraft lobes (vertical)
  double vortex_min_height_m = 30.0;       // buildings at least this tall shed vortices
  double vortex_circulation_m2ps = 130.0;  // Gamma_0
  double vortex_core_radius_m = 3.0;       // rc
  double vortex_radius_m = 20.0;           // R: support radius
  double circulation_modulation = 0.3;     // Gamma(t) = Gamma_0 (1 + m sin(2 pi t / T + phase))
  double vortex_period_s = 20.0;
  double cell_size_m = 40.0;  // hash grid cell

  Status validate() const noexcept;
};

class UrbanWind final : public WindField {
 public:
  // The default city with default parameters (calibrated: docs/wind.md).
  UrbanWind();
  static UrbanWind default_city_field() { return UrbanWind(); }
  Status configure(const City& city, const UrbanWindParams& params);

  WindSample sample(double t_s, const Vec3& position_m) const noexcept override;

  const City& city() const noexcept { return city_; }
  const UrbanWindParams& params() const noexcept { return params_; }
  std::size_t lobe_count() const noexcept { return lobes_.size(); }
  std::size_t vortex_count() const noexcept { return vortices_.size(); }
  // Largest number of features listed in one hash cell.
  std::size_t max_features_per_cell() const noexcept;

 private:
  struct Lobe {
    Vec2 centre_xy;
    double inv_ld2, inv_ln2;  // 1 / half-length^2 along d and along n
    double zc, inv_lz2;
    double amplitude;
    bool vertical;  // contributes to G (updraft) instead of F
  };
  struct Vortex {
    Vec2 centre_xy;
    double gamma_sign;
    double cos_phase, sin_phase;  // shedding phase offset
    double zc, inv_hz2;           // vertical envelope E(z) = B((z - zc)^2 / hz^2)
  };
  void add_features(const Building& b);
  void build_grid();

  City city_;
  UrbanWindParams params_;
  Vec2 d_ = Vec2::UnitX(), n_ = Vec2::UnitY();  // along-wind, cross-wind (z x d)
  double inv_log_ref_ = 1.0;                    // 1 / ln(1 + z_ref / z0)
  std::vector<Lobe> lobes_;
  std::vector<Vortex> vortices_;
  // Hash grid in CSR form: items of cell c are cell_items_[cell_start_[c] .. cell_start_[c+1]);
  // an item i < lobes_.size() is a lobe, otherwise vortex i - lobes_.size().
  Vec2 grid_origin_ = Vec2::Zero();
  int grid_nx_ = 0, grid_ny_ = 0;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_items_;
};

}  // namespace urbanflight
