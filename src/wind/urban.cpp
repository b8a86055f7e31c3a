#include "urbanflight/wind/urban.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanflight {
namespace {

constexpr double kInv2Pi = 1.0 / (2.0 * kPi);

struct Box {
  Vec2 lo, hi;
};

bool positive_finite(double x) noexcept { return x > 0.0 && std::isfinite(x); }
bool nonnegative_finite(double x) noexcept { return x >= 0.0 && std::isfinite(x); }

}  // namespace

Status UrbanWindParams::validate() const noexcept {
  if (!std::isfinite(wind_direction_rad))
    return Status::invalid("wind_direction_rad", wind_direction_rad, "must be finite");
  if (!nonnegative_finite(reference_speed_mps))
    return Status::invalid("reference_speed_mps", reference_speed_mps, "must be finite and >= 0");
  if (!positive_finite(reference_height_m))
    return Status::invalid("reference_height_m", reference_height_m, "must be finite and > 0");
  if (!positive_finite(roughness_length_m))
    return Status::invalid("roughness_length_m", roughness_length_m, "must be finite and > 0");
  if (!(speed_modulation >= 0.0 && speed_modulation < 1.0))
    return Status::invalid("speed_modulation", speed_modulation, "must be in [0, 1)");
  if (!positive_finite(speed_period_s))
    return Status::invalid("speed_period_s", speed_period_s, "must be finite and > 0");
  if (!nonnegative_finite(wake_deficit))
    return Status::invalid("wake_deficit", wake_deficit, "must be finite and >= 0");
  if (!positive_finite(wake_length_per_height))
    return Status::invalid("wake_length_per_height", wake_length_per_height, "must be finite and > 0");
  if (!nonnegative_finite(channel_speedup))
    return Status::invalid("channel_speedup", channel_speedup, "must be finite and >= 0");
  if (!positive_finite(channel_width_m))
    return Status::invalid("channel_width_m", channel_width_m, "must be finite and > 0");
  if (!std::isfinite(updraft_fraction))
    return Status::invalid("updraft_fraction", updraft_fraction, "must be finite");
  if (!nonnegative_finite(vortex_min_height_m))
    return Status::invalid("vortex_min_height_m", vortex_min_height_m, "must be finite and >= 0");
  if (!nonnegative_finite(vortex_circulation_m2ps))
    return Status::invalid("vortex_circulation_m2ps", vortex_circulation_m2ps, "must be finite and >= 0");
  if (!positive_finite(vortex_core_radius_m))
    return Status::invalid("vortex_core_radius_m", vortex_core_radius_m, "must be finite and > 0");
  if (!(vortex_radius_m > vortex_core_radius_m) || !std::isfinite(vortex_radius_m))
    return Status::invalid("vortex_radius_m", vortex_radius_m, "must be finite and > vortex_core_radius_m");
  if (!(circulation_modulation >= 0.0 && circulation_modulation <= 1.0))
    return Status::invalid("circulation_modulation", circulation_modulation, "must be in [0, 1]");
  if (!positive_finite(vortex_period_s))
    return Status::invalid("vortex_period_s", vortex_period_s, "must be finite and > 0");
  if (!(cell_size_m >= 1.0) || !std::isfinite(cell_size_m))
    return Status::invalid("cell_size_m", cell_size_m, "must be finite and >= 1");
  return Status::ok();
}

UrbanWind::UrbanWind() { (void)configure(City::default_city(), UrbanWindParams{}); }

Status UrbanWind::configure(const City& city, const UrbanWindParams& params) {
  URBANFLIGHT_RETURN_IF_ERROR(params.validate());
  city_ = city;
  params_ = params;
  d_ = Vec2(std::cos(params.wind_direction_rad), std::sin(params.wind_direction_rad));
  n_ = Vec2(-d_.y(), d_.x());
  inv_log_ref_ = 1.0 / std::log1p(params.reference_height_m / params.roughness_length_m);
  lobes_.clear();
  vortices_.clear();
  for (const Building& b : city_.buildings()) add_features(b);
  // Too fine a grid for the extent of the city would need too much memory.
  build_grid();
  if (cell_start_.empty())
    return Status::invalid("cell_size_m", params.cell_size_m,
                           "too small for the extent of this city (> 4M cells)");
  return Status::ok();
}

void UrbanWind::add_features(const Building& b) {
  const UrbanWindParams& p = params_;
  const double h = b.height_m;
  // Half extents of the footprint along and across the wind, and its centre:
  // a box's projection, or for a polygon the bounding box of its outer ring in
  // the wind-aligned frame (d, n), which is the same for a box (docs/wind.md).
  double e_d = b.half_size_xy_m.x() * std::abs(d_.x()) + b.half_size_xy_m.y() * std::abs(d_.y());
  double e_n = b.half_size_xy_m.x() * std::abs(n_.x()) + b.half_size_xy_m.y() * std::abs(n_.y());
  Vec2 c = b.centre_xy_m;
  if (b.is_polygon()) {
    double dlo = std::numeric_limits<double>::infinity(), dhi = -dlo, nlo = dlo, nhi = -dlo;
    for (const Vec2& v : b.outer_xy_m) {
      const double sd = v.dot(d_), sn = v.dot(n_);
      dlo = std::min(dlo, sd);
      dhi = std::max(dhi, sd);
      nlo = std::min(nlo, sn);
      nhi = std::max(nhi, sn);
    }
    e_d = 0.5 * (dhi - dlo);
    e_n = 0.5 * (nhi - nlo);
    c = 0.5 * (dlo + dhi) * d_ + 0.5 * (nlo + nhi) * n_;
  }
  auto lobe = [&](const Vec2& centre, double ld, double ln, double zc, double lz, double amplitude,
                  bool vertical) {
    if (amplitude != 0.0)
      lobes_.push_back({centre, 1.0 / (ld * ld), 1.0 / (ln * ln), zc, 1.0 / (lz * lz), amplitude, vertical});
  };
  // Wake: from the upwind face to wake_length downstream, as tall as 1.3 h.
  const double wake = p.wake_length_per_height * h;
  lobe(c + 0.5 * wake * d_, e_d + 0.5 * wake, e_n + 4.0, 0.0, 1.3 * h, -p.wake_deficit, false);
  // Channelling: speed-up in the street beside each side face.
  for (int s = -1; s <= 1; s += 2)
    lobe(c + s * (e_n + 0.5 * p.channel_width_m) * n_, e_d + 5.0, p.channel_width_m, 0.0, 1.2 * h,
         p.channel_speedup, false);
  // Updraft in front of the upwind face, strongest near 0.7 h.
  lobe(c - (e_d + 2.0) * d_, 8.0, e_n, 0.7 * h, 0.6 * h, p.updraft_fraction, true);
  // Shed vortices at the two downstream corners; the sign is that of the
  // shear layer (clockwise on the +n side) and shedding alternates (phase pi).
  if (h >= p.vortex_min_height_m && p.vortex_circulation_m2ps > 0.0) {
    for (int s = -1; s <= 1; s += 2) {
      const Vec2 centre = c + (e_d + 8.0) * d_ + s * (e_n + 2.0) * n_;
      vortices_.push_back(
          {centre, s > 0 ? -1.0 : 1.0, s > 0 ? 1.0 : -1.0, 0.0, 0.5 * h, 1.0 / (0.36 * h * h)});
    }
  }
}

void UrbanWind::build_grid() {
  const double cs = params_.cell_size_m;
  std::vector<Box> boxes;
  boxes.reserve(lobes_.size() + vortices_.size());
  for (const Lobe& l : lobes_) {
    const double ld = 1.0 / std::sqrt(l.inv_ld2), ln = 1.0 / std::sqrt(l.inv_ln2);
    // Extent of an ellipse with semi-axes ld (along d) and ln (along n).
    const Vec2 ext(std::hypot(ld * d_.x(), ln * n_.x()), std::hypot(ld * d_.y(), ln * n_.y()));
    boxes.push_back({l.centre_xy - ext, l.centre_xy + ext});
  }
  const Vec2 r = Vec2::Constant(params_.vortex_radius_m);
  for (const Vortex& v : vortices_) boxes.push_back({v.centre_xy - r, v.centre_xy + r});
  cell_start_.clear();
  cell_items_.clear();
  if (boxes.empty()) {
    grid_nx_ = grid_ny_ = 1;
    cell_start_.assign(2, 0);
    return;
  }
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Box& b : boxes) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  const double nxd = std::floor((hi.x() - lo.x()) / cs) + 1.0, nyd = std::floor((hi.y() - lo.y()) / cs) + 1.0;
  if (nxd * nyd > 4.0e6) return;
  grid_origin_ = lo;
  grid_nx_ = static_cast<int>(nxd);
  grid_ny_ = static_cast<int>(nyd);
  const auto ncell = static_cast<std::size_t>(grid_nx_) * static_cast<std::size_t>(grid_ny_);
  auto cell_range = [&](const Box& b, int* i0, int* i1, int* j0, int* j1) {
    *i0 = std::clamp(static_cast<int>(std::floor((b.lo.x() - lo.x()) / cs)), 0, grid_nx_ - 1);
    *i1 = std::clamp(static_cast<int>(std::floor((b.hi.x() - lo.x()) / cs)), 0, grid_nx_ - 1);
    *j0 = std::clamp(static_cast<int>(std::floor((b.lo.y() - lo.y()) / cs)), 0, grid_ny_ - 1);
    *j1 = std::clamp(static_cast<int>(std::floor((b.hi.y() - lo.y()) / cs)), 0, grid_ny_ - 1);
  };
  // Two passes: count per cell, then fill (CSR).
  std::vector<std::uint32_t> count(ncell + 1, 0);
  for (const Box& b : boxes) {
    int i0, i1, j0, j1;
    cell_range(b, &i0, &i1, &j0, &j1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) ++count[static_cast<std::size_t>(i) * grid_ny_ + j + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) count[c + 1] += count[c];
  cell_start_ = count;
  cell_items_.assign(count[ncell], 0);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    int i0, i1, j0, j1;
    cell_range(boxes[k], &i0, &i1, &j0, &j1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j)
        cell_items_[fill[static_cast<std::size_t>(i) * grid_ny_ + j]++] = static_cast<std::uint32_t>(k);
  }
}

std::size_t UrbanWind::max_features_per_cell() const noexcept {
  std::size_t m = 0;
  for (std::size_t c = 0; c + 1 < cell_start_.size(); ++c)
    m = std::max<std::size_t>(m, cell_start_[c + 1] - cell_start_[c]);
  return m;
}

WindSample UrbanWind::sample(double t_s, const Vec3& p) const noexcept {
  WindSample s;
  if (!std::isfinite(t_s) || !all_finite(p)) return s;
  const UrbanWindParams& prm = params_;
  // Boundary layer U(z, t) and its z and t derivatives (z clamped at the ground).
  const double w_speed = 2.0 * kPi / prm.speed_period_s;
  const double u_ref = prm.reference_speed_mps * (1.0 + prm.speed_modulation * std::sin(w_speed * t_s));
  const double du_ref_dt = prm.reference_speed_mps * prm.speed_modulation * w_speed * std::cos(w_speed * t_s);
  const double zc = std::max(p.z(), 0.0);
  const double profile = std::log1p(zc / prm.roughness_length_m) * inv_log_ref_;
  const double dprofile_dz = p.z() > 0.0 ? inv_log_ref_ / (prm.roughness_length_m + p.z()) : 0.0;

  double f = 1.0, g = 0.0;
  Vec3 grad_f = Vec3::Zero(), grad_g = Vec3::Zero();
  Vec3 vortex_v = Vec3::Zero(), vortex_rate = Vec3::Zero(), vortex_curl = Vec3::Zero();

  const double ci = std::floor((p.x() - grid_origin_.x()) / prm.cell_size_m);
  const double cj = std::floor((p.y() - grid_origin_.y()) / prm.cell_size_m);
  if (ci >= 0.0 && cj >= 0.0 && ci < grid_nx_ && cj < grid_ny_) {
    const std::size_t cell =
        static_cast<std::size_t>(ci) * static_cast<std::size_t>(grid_ny_) + static_cast<std::size_t>(cj);
    const Vec2 pxy(p.x(), p.y());
    const std::size_t nl = lobes_.size();
    const double w_vortex = 2.0 * kPi / prm.vortex_period_s;
    double sin_wt = 0.0, cos_wt = 0.0;
    bool have_trig = false;  // computed at the first vortex in the cell only
    const double inv_r2 = 1.0 / (prm.vortex_radius_m * prm.vortex_radius_m);
    const double rc2 = prm.vortex_core_radius_m * prm.vortex_core_radius_m;
    for (std::uint32_t it = cell_start_[cell]; it < cell_start_[cell + 1]; ++it) {
      const std::uint32_t id = cell_items_[it];
      if (id < nl) {
        const Lobe& l = lobes_[id];
        const Vec2 r = pxy - l.centre_xy;
        const double sd = r.dot(d_), sn = r.dot(n_), sz = p.z() - l.zc;
        const double u = sd * sd * l.inv_ld2 + sn * sn * l.inv_ln2 + sz * sz * l.inv_lz2;
        if (u >= 1.0) continue;
        const double one_minus = 1.0 - u;
        const double b = one_minus * one_minus * one_minus;
        const double db = -3.0 * one_minus * one_minus;  // dB/du
        // grad u = 2 (sd/ld^2 d + sn/ln^2 n + sz/lz^2 e_z)
        const Vec2 gxy = 2.0 * (sd * l.inv_ld2 * d_ + sn * l.inv_ln2 * n_);
        const Vec3 grad_u(gxy.x(), gxy.y(), 2.0 * sz * l.inv_lz2);
        if (l.vertical) {
          g += l.amplitude * b;
          grad_g += (l.amplitude * db) * grad_u;
        } else {
          f += l.amplitude * b;
          grad_f += (l.amplitude * db) * grad_u;
        }
      } else {
        const Vortex& v = vortices_[id - nl];
        const double dx = p.x() - v.centre_xy.x(), dy = p.y() - v.centre_xy.y();
        const double rho = dx * dx + dy * dy;
        const double u = rho * inv_r2;
        const double sz = p.z() - v.zc;
        const double ue = sz * sz * v.inv_hz2;
        if (u >= 1.0 || ue >= 1.0) continue;
        // Vertical envelope E(z) = B(ue) and dE/dz.
        const double om_e = 1.0 - ue;
        const double e = om_e * om_e * om_e;
        const double de_dz = -3.0 * om_e * om_e * 2.0 * sz * v.inv_hz2;
        // q per unit circulation and dq/drho.
        const double om = 1.0 - u;
        const double b = om * om * om, db = -3.0 * om * om;
        const double den = 1.0 / (rho + rc2);
        const double q1 = kInv2Pi * den * b;
        const double dq1 = kInv2Pi * (db * inv_r2 * den - b * den * den);
        if (!have_trig) {
          sin_wt = std::sin(w_vortex * t_s);
          cos_wt = std::cos(w_vortex * t_s);
          have_trig = true;
        }
        // Gamma(t) = sign Gamma_0 (1 + m sin(w t + phase)), expanded with the per-sample sin/cos.
        const double sin_ph = sin_wt * v.cos_phase + cos_wt * v.sin_phase;
        const double cos_ph = cos_wt * v.cos_phase - sin_wt * v.sin_phase;
        const double gamma =
            v.gamma_sign * prm.vortex_circulation_m2ps * (1.0 + prm.circulation_modulation * sin_ph);
        const double dgamma_dt =
            v.gamma_sign * prm.vortex_circulation_m2ps * prm.circulation_modulation * w_vortex * cos_ph;
        const Vec3 swirl(-dy, dx, 0.0);
        const double q = gamma * q1;
        vortex_v += (e * q) * swirl;
        vortex_rate += (e * dgamma_dt * q1) * swirl;
        // curl[E q (-dy, dx, 0)] = (-E' q dx, -E' q dy, E (2 q + 2 rho q'))
        vortex_curl += Vec3(-de_dz * q * dx, -de_dz * q * dy, e * 2.0 * gamma * (q1 + rho * dq1));
      }
    }
  }
  const Vec3 d3(d_.x(), d_.y(), 0.0);
  const double u_z = u_ref * profile;
  s.velocity_mps = u_z * (f * d3 + g * Vec3::UnitZ()) + vortex_v;
  s.velocity_rate_mps2 = (du_ref_dt * profile) * (f * d3 + g * Vec3::UnitZ()) + vortex_rate;
  // curl(phi a) = grad(phi) x a for a constant vector a; phi = U(z) F or U(z) G.
  const Vec3 grad_uf = u_z * grad_f + Vec3(0.0, 0.0, u_ref * dprofile_dz * f);
  const Vec3 grad_ug = u_z * grad_g + Vec3(0.0, 0.0, u_ref * dprofile_dz * g);
  const Vec3 curl = grad_uf.cross(d3) + grad_ug.cross(Vec3::UnitZ()) + vortex_curl;
  s.angular_velocity_radps = 0.5 * curl;
  return s;
}

}  // namespace urbanflight
