// Superposition of up to kCapacity wind fields (e.g. urban mean flow + Dryden
// gusts + a constant). Non-owning: the fields must outlive the sum. Velocity,
// its rate and the air angular velocity all add (curl is linear).
#pragma once

#include <array>
#include <cstddef>

#include "urbanflight/core/status.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight {

// Not final: the Python binding extends it to keep the fields alive.
class SumWind : public WindField {
 public:
  static constexpr std::size_t kCapacity = 8;

  SumWind() = default;
  // Invalid input if field is null or the sum is full.
  Status add(WindField* field) noexcept;
  void clear() noexcept { count_ = 0; }
  std::size_t size() const noexcept { return count_; }
  WindField* field(std::size_t i) const noexcept { return i < count_ ? fields_[i] : nullptr; }

  WindSample sample(double t_s, const Vec3& position_m) const noexcept override;
  void advance(double t_s, const Vec3& position_m, const Vec3& observer_velocity_mps) noexcept override;
  void reset() noexcept override;

 private:
  std::array<WindField*, kCapacity> fields_{};
  std::size_t count_ = 0;
};

}  // namespace urbanflight
