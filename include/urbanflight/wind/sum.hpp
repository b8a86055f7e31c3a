// Superposition of up to kCapacity wind fields (e.g. urban mean flow + Dryden
// gusts + a constant). Non-owning: the fields must outlive the sum. Velocity,
// its rate and the air angular velocity all add (curl is linear).
// Thread safety: as its fields (advance() advances each; sample() is const).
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
  // Bounds of a tree of sums (a sum may hold sums): nesting depth (a sum of plain fields
  // has depth 1) and the number of plain fields reached, counting repeats. Evaluation
  // recurses once per level and visits every leaf, so both bound the cost of a sample
  // and the stack; add() refuses a field that would exceed either.
  static constexpr int kMaxDepth = 8;
  static constexpr std::size_t kMaxLeaves = 64;

  SumWind() = default;
  // Invalid input if field is null, the sum is full, or the tree would exceed
  // kMaxDepth / kMaxLeaves.
  Status add(WindField* field) noexcept;
  void clear() noexcept {
    count_ = 0;
    depth_ = 1;
    leaves_ = 0;
  }
  int depth() const noexcept { return depth_; }
  std::size_t leaf_count() const noexcept { return leaves_; }
  std::size_t size() const noexcept { return count_; }
  WindField* field(std::size_t i) const noexcept { return i < count_ ? fields_[i] : nullptr; }

  WindSample sample(double t_s, const Vec3& position_m) const noexcept override;
  void advance(double t_s, const Vec3& position_m, const Vec3& observer_velocity_mps) noexcept override;
  void reset() noexcept override;
  int sum_depth() const noexcept override { return depth_; }
  std::size_t sum_leaves() const noexcept override { return leaves_; }

 private:
  std::array<WindField*, kCapacity> fields_{};
  std::size_t count_ = 0;
  int depth_ = 1;
  std::size_t leaves_ = 0;
};

}  // namespace urbanflight
