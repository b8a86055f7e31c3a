// ClosedLoopLog -> dict of numpy arrays (one row per logged step), shared by
// urbanflight.track (bindings/control.cpp) and the mission loop (bindings/mission.cpp).
#pragma once

#include "common.hpp"
#include "urbanflight/sim/closed_loop.hpp"

namespace urbanflight::bindings {

py::dict closed_loop_log_dict(const ClosedLoopLog& log);

}  // namespace urbanflight::bindings
