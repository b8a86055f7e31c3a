// ClosedLoopLog -> dict of numpy arrays (one row per logged step) and the tracking
// metrics into a dict, shared by urbanflight.track (bindings/control.cpp) and the
// mission loop (bindings/mission.cpp).
#pragma once

#include "common.hpp"
#include "urbanflight/sim/closed_loop.hpp"

namespace urbanflight::bindings {

py::dict closed_loop_log_dict(const ClosedLoopLog& log);

// The tracking metrics both results report (errors, tilt, saturation), added to d.
void add_tracking_metrics(const ClosedLoopMetrics& met, py::dict& d);

}  // namespace urbanflight::bindings
