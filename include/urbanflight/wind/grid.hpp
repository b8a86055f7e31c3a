// Steady wind given on a rectilinear grid (e.g. exported from a CFD run).
//
// Nodes x (nx), y (ny), z (nz), strictly increasing, not necessarily uniform.
// u, v, w hold the ENU components at node (i, j, k) at index (i * ny + j) * nz + k
// (C order of a numpy (nx, ny, nz) array). Velocity: trilinear interpolation.
// Air angular velocity: curl by central differences on the nodes (one-sided
// at the faces), interpolated trilinearly, halved; exact for linear fields.
// Outside the box the query point is clamped to it (the boundary values
// extend as constants). velocity_rate is zero.
#pragma once

#include <vector>

#include "urbanflight/core/status.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight {

class GridWind final : public WindField {
 public:
  GridWind() = default;  // empty: zero wind everywhere
  // Validates (names the field: x, y, z, u, v, w) and builds the curl nodes.
  static Status create(std::vector<double> x, std::vector<double> y, std::vector<double> z,
                       std::vector<double> u, std::vector<double> v, std::vector<double> w, GridWind* out);

  WindSample sample(double t_s, const Vec3& position_m) const noexcept override;

  std::size_t nx() const noexcept { return x_.size(); }
  std::size_t ny() const noexcept { return y_.size(); }
  std::size_t nz() const noexcept { return z_.size(); }

 private:
  std::size_t index(std::size_t i, std::size_t j, std::size_t k) const noexcept {
    return (i * y_.size() + j) * z_.size() + k;
  }
  std::vector<double> x_, y_, z_;
  std::vector<double> u_, v_, w_;     // velocity at nodes
  std::vector<double> cx_, cy_, cz_;  // curl / 2 at nodes
};

}  // namespace urbanflight
