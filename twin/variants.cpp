#include "twin/variants.h"

namespace alignd::twin {

std::vector<std::string> variant_names() { return {"kb4", "tes8"}; }

}  // namespace alignd::twin
