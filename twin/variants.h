// The twin's beamline variants, by name.
#pragma once

#include <string>
#include <vector>

namespace alignd::twin {

std::vector<std::string> variant_names();

}  // namespace alignd::twin
