#include "common.hpp"

namespace urbanflight::bindings {

// Dryden, Urban, Grid and Sum fields are bound here.
void bind_wind_fields(py::module_& w) { (void)w; }

}  // namespace urbanflight::bindings
