// The tracking controller chosen by name, as configuration files and the Python API give
// it: one parser and one check of the baseline gain scale (require_positive), so that every entry point
// (urbanflight.track, the mission's ClosedLoop, BaselineController) rejects a bad value
// with the same message. Thread safety: free functions without state, safe from any thread.
#pragma once

#include "urbanflight/control/tracking_controller.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

// "adaptive" or "baseline" (null or anything else: kInvalidInput naming `field`).
Status parse_control_mode(const char* field, const char* name, ControlMode* mode) noexcept;
const char* to_string(ControlMode mode) noexcept;

// default_tracking_params(vehicle, mode by name, baseline_gain_scale) after checking both
// (the scale, true gains / nominal, must be finite and > 0); `out` is untouched on error.
Status tracking_params_for(const VehicleParams& vehicle, const char* controller, double baseline_gain_scale,
                           TrackingControllerParams* out) noexcept;

}  // namespace urbanflight
