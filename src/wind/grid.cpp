#include "urbanflight/wind/grid.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight {
namespace {

Status check_axis(const std::vector<double>& a, const char* name) {
  if (a.size() < 2)
    return Status::make(StatusCode::kInvalidInput, "%s: has %zu nodes, needs at least 2", name, a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]))
      return Status::make(StatusCode::kInvalidInput, "%s[%zu] = %g: must be finite", name, i, a[i]);
    if (i > 0 && !(a[i] > a[i - 1]))
      return Status::make(StatusCode::kInvalidInput,
                          "%s[%zu] = %g: axis must be strictly increasing (previous %g)", name, i, a[i],
                          a[i - 1]);
  }
  return Status::ok();
}

Status check_values(const std::vector<double>& a, const char* name, std::size_t n) {
  if (a.size() != n)
    return Status::make(StatusCode::kInvalidInput, "%s: has %zu values, must have nx*ny*nz = %zu", name,
                        a.size(), n);
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(a[i]))
      return Status::make(StatusCode::kInvalidInput, "%s[flat %zu] = %g: must be finite", name, i, a[i]);
  return Status::ok();
}

// Cell of q in axis a (clamped into the axis) and the weight of the upper node.
void locate(const std::vector<double>& a, double q, std::size_t* i, double* f) noexcept {
  q = std::clamp(q, a.front(), a.back());
  auto it = std::upper_bound(a.begin(), a.end(), q);
  std::size_t hi = static_cast<std::size_t>(it - a.begin());
  hi = std::clamp<std::size_t>(hi, 1, a.size() - 1);
  *i = hi - 1;
  *f = (q - a[hi - 1]) / (a[hi] - a[hi - 1]);
}

// Node derivative along one axis: central inside, one-sided at the ends.
// `at(n)` returns the value at node n of that axis.
template <class F>
double node_derivative(const std::vector<double>& a, std::size_t n, F at) {
  const std::size_t lo = n == 0 ? 0 : n - 1;
  const std::size_t hi = n + 1 == a.size() ? n : n + 1;
  return (at(hi) - at(lo)) / (a[hi] - a[lo]);
}

}  // namespace

Status GridWind::create(std::vector<double> x, std::vector<double> y, std::vector<double> z,
                        std::vector<double> u, std::vector<double> v, std::vector<double> w, GridWind* out) {
  URBANFLIGHT_RETURN_IF_ERROR(check_axis(x, "x"));
  URBANFLIGHT_RETURN_IF_ERROR(check_axis(y, "y"));
  URBANFLIGHT_RETURN_IF_ERROR(check_axis(z, "z"));
  const std::size_t n = x.size() * y.size() * z.size();
  URBANFLIGHT_RETURN_IF_ERROR(check_values(u, "u", n));
  URBANFLIGHT_RETURN_IF_ERROR(check_values(v, "v", n));
  URBANFLIGHT_RETURN_IF_ERROR(check_values(w, "w", n));
  GridWind g;
  g.x_ = std::move(x);
  g.y_ = std::move(y);
  g.z_ = std::move(z);
  g.u_ = std::move(u);
  g.v_ = std::move(v);
  g.w_ = std::move(w);
  g.cx_.resize(n);
  g.cy_.resize(n);
  g.cz_.resize(n);
  const std::size_t nx = g.nx(), ny = g.ny(), nz = g.nz();
  for (std::size_t i = 0; i < nx; ++i)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t k = 0; k < nz; ++k) {
        auto d_dx = [&](const std::vector<double>& f) {
          return node_derivative(g.x_, i, [&](std::size_t m) { return f[g.index(m, j, k)]; });
        };
        auto d_dy = [&](const std::vector<double>& f) {
          return node_derivative(g.y_, j, [&](std::size_t m) { return f[g.index(i, m, k)]; });
        };
        auto d_dz = [&](const std::vector<double>& f) {
          return node_derivative(g.z_, k, [&](std::size_t m) { return f[g.index(i, j, m)]; });
        };
        const std::size_t id = g.index(i, j, k);
        g.cx_[id] = 0.5 * (d_dy(g.w_) - d_dz(g.v_));
        g.cy_[id] = 0.5 * (d_dz(g.u_) - d_dx(g.w_));
        g.cz_[id] = 0.5 * (d_dx(g.v_) - d_dy(g.u_));
      }
  *out = std::move(g);
  return Status::ok();
}

WindSample GridWind::sample(double, const Vec3& p) const noexcept {
  WindSample s;
  if (x_.empty() || !all_finite(p)) return s;
  std::size_t i, j, k;
  double fx, fy, fz;
  locate(x_, p.x(), &i, &fx);
  locate(y_, p.y(), &j, &fy);
  locate(z_, p.z(), &k, &fz);
  const std::size_t corner[8] = {index(i, j, k),         index(i, j, k + 1),        index(i, j + 1, k),
                                 index(i, j + 1, k + 1), index(i + 1, j, k),        index(i + 1, j, k + 1),
                                 index(i + 1, j + 1, k), index(i + 1, j + 1, k + 1)};
  const double wx[2] = {1.0 - fx, fx}, wy[2] = {1.0 - fy, fy}, wz[2] = {1.0 - fz, fz};
  for (int c = 0; c < 8; ++c) {
    const double wt = wx[(c >> 2) & 1] * wy[(c >> 1) & 1] * wz[c & 1];
    const std::size_t id = corner[c];
    s.velocity_mps += wt * Vec3(u_[id], v_[id], w_[id]);
    s.angular_velocity_radps += wt * Vec3(cx_[id], cy_[id], cz_[id]);
  }
  return s;
}

}  // namespace urbanflight
