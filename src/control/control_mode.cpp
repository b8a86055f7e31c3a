#include "urbanflight/control/control_mode.hpp"

#include <cstring>

namespace urbanflight {

Status parse_control_mode(const char* field, const char* name, ControlMode* mode) noexcept {
  if (name != nullptr && std::strcmp(name, "adaptive") == 0) {
    *mode = ControlMode::kAdaptive;
    return Status::ok();
  }
  if (name != nullptr && std::strcmp(name, "baseline") == 0) {
    *mode = ControlMode::kBaseline;
    return Status::ok();
  }
  return Status::make(StatusCode::kInvalidInput, "%s = '%.60s': must be 'adaptive' or 'baseline'", field,
                      name != nullptr ? name : "");
}

const char* to_string(ControlMode mode) noexcept {
  return mode == ControlMode::kBaseline ? "baseline" : "adaptive";
}

Status tracking_params_for(const VehicleParams& vehicle, const char* controller, double baseline_gain_scale,
                           TrackingControllerParams* out) noexcept {
  ControlMode mode = ControlMode::kAdaptive;
  URBANFLIGHT_RETURN_IF_ERROR(parse_control_mode("controller", controller, &mode));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("baseline_gain_scale", baseline_gain_scale));
  *out = default_tracking_params(vehicle, mode, baseline_gain_scale);
  return Status::ok();
}

}  // namespace urbanflight
