// Dryden turbulence, MIL-F-8785C low-altitude model (docs/wind.md, REFERENCE_DATA.md).
//
// Gust only: add the mean wind with SumWind + ConstantWind. Frozen turbulence
// is sampled along the flight path at airspeed V = max(|v_obs - mean|, floor),
// with v_obs the observer velocity given to advance(). The three components
// are exact discretisations of the Dryden shaping filters on the fixed grid
// t_k = k dt_s, so the variance and PSD are right at any dt; sample(t)
// interpolates linearly between the two grid samples bracketing t.
//
// Axes: u along the horizontal mean wind (east if the mean wind is vertical or
// zero), v cross-wind horizontal (z x u), w up. Rotary gusts (MIL p, q, r) are
// not modelled: the air angular velocity is zero.
//
// Thread safety: stateful (advance() moves the gust history), so one DrydenWind must
// not be advanced from two threads at once; sample() is const. The Python binding
// serialises every call on one field with a per-object mutex.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "urbanflight/core/random.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight {

struct DrydenParams {
  double altitude_m = 30.0;             // h for L and sigma; clamped to [10 ft, 1000 ft]
  double wind_speed_20ft_mps = 7.7167;  // W20; 15 kt = "light"
  std::optional<Vec3> sigma_mps;        // overrides the MIL sigma (u, v, w) if set
  std::optional<Vec3> length_scale_m;   // overrides the MIL L (u, v, w) if set
  Vec3 mean_wind_mps = Vec3::Zero();    // defines the u axis and the airspeed
  double airspeed_floor_mps = 1.0;      // V >= floor: the model is not valid in hover
  std::uint64_t seed = 0;
  double dt_s = 0.001;  // grid interval

  Status validate() const noexcept;
};

// MIL-F-8785C low altitude: sigma (u, v, w) [m/s] and L (u, v, w) [m].
Vec3 dryden_sigma_mps(double altitude_m, double wind_speed_20ft_mps) noexcept;
Vec3 dryden_length_scale_m(double altitude_m) noexcept;

// Not final: the Python binding adds a per-object lock (bindings/object_lock.hpp).
class DrydenWind : public WindField {
 public:
  // Samples kept for interpolation; a query older than this replays from t = 0.
  static constexpr std::size_t kHistory = 2048;
  // advance() steps at most this many samples per call; beyond it restarts
  // stationary just before the query time (the process has forgotten its past).
  static constexpr std::int64_t kMaxCatchUpSteps = std::int64_t(1) << 20;

  DrydenWind();  // default params
  Status configure(const DrydenParams& params);

  WindSample sample(double t_s, const Vec3& position_m) const noexcept override;
  void advance(double t_s, const Vec3& position_m, const Vec3& observer_velocity_mps) noexcept override;
  void reset() noexcept override;

  const DrydenParams& params() const noexcept { return params_; }
  const Vec3& sigma_mps() const noexcept { return sigma_; }
  const Vec3& length_scale_m() const noexcept { return length_; }
  // Airspeed used for the most recent grid step [m/s].
  double airspeed_mps() const noexcept { return airspeed_; }
  // Index of the newest grid sample.
  std::int64_t latest_index() const noexcept { return latest_; }

 private:
  void step() noexcept;  // one grid step at airspeed_
  void update_discretisation() noexcept;
  Vec3 gust_from_state() const noexcept;
  const Vec3& at(std::int64_t k) const noexcept { return history_[static_cast<std::size_t>(k) % kHistory]; }

  DrydenParams params_;
  Vec3 sigma_ = Vec3::Zero();
  Vec3 length_ = Vec3::Ones();
  Vec3 e_u_ = Vec3::UnitX(), e_v_ = Vec3::UnitY();

  // Normalised states (unit stationary covariance, docs/wind.md):
  // z_u for u; (z1, z2) for v and w.
  double z_u_ = 0.0;
  double z_v_[2] = {0.0, 0.0};
  double z_w_[2] = {0.0, 0.0};

  // Discretisation for the current airspeed.
  double airspeed_ = 1.0;
  double disc_airspeed_ = -1.0;  // airspeed the coefficients below are for
  double phi_u_ = 0.0, q_u_ = 0.0;
  double m_v_[4] = {}, l_v_[3] = {};  // M row-major; Cholesky (l11, l21, l22)
  double m_w_[4] = {}, l_w_[3] = {};

  Rng rng_;
  std::vector<Vec3> history_;
  std::int64_t latest_ = 0;
};

}  // namespace urbanflight
