#include "urbanflight/wind/sum.hpp"

namespace urbanflight {

Status SumWind::add(WindField* field) noexcept {
  if (field == nullptr) return Status::make(StatusCode::kInvalidInput, "field: must not be null");
  if (field == this) return Status::make(StatusCode::kInvalidInput, "field: a sum cannot contain itself");
  if (count_ == kCapacity)
    return Status::make(StatusCode::kInvalidInput, "fields: at most %zu fields per sum", kCapacity);
  // A plain field: depth 0, one leaf; a sum: its own depth and leaves (virtual, no RTTI).
  const int depth = field->sum_depth() + 1;
  const std::size_t leaves = leaves_ + field->sum_leaves();
  if (depth > kMaxDepth)
    return Status::make(StatusCode::kInvalidInput, "field: nesting depth %d: sums nest at most %d deep",
                        depth, kMaxDepth);
  if (leaves > kMaxLeaves)
    return Status::make(StatusCode::kInvalidInput, "fields: %zu fields in the tree of sums: at most %zu",
                        leaves, kMaxLeaves);
  fields_[count_++] = field;
  depth_ = depth > depth_ ? depth : depth_;
  leaves_ = leaves;
  return Status::ok();
}

WindSample SumWind::sample(double t_s, const Vec3& position_m) const noexcept {
  WindSample total;
  for (std::size_t i = 0; i < count_; ++i) {
    const WindSample s = fields_[i]->sample(t_s, position_m);
    total.velocity_mps += s.velocity_mps;
    total.velocity_rate_mps2 += s.velocity_rate_mps2;
    total.angular_velocity_radps += s.angular_velocity_radps;
  }
  return total;
}

void SumWind::advance(double t_s, const Vec3& position_m, const Vec3& observer_velocity_mps) noexcept {
  for (std::size_t i = 0; i < count_; ++i) fields_[i]->advance(t_s, position_m, observer_velocity_mps);
}

void SumWind::reset() noexcept {
  for (std::size_t i = 0; i < count_; ++i) fields_[i]->reset();
}

}  // namespace urbanflight
