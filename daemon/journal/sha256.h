// SHA-256 (FIPS 180-4), so that a journal names the exact configuration text a run used.
#pragma once

#include <string>
#include <string_view>

namespace alignd::daemon {

// Lower-case hex digest of `data`.
std::string sha256_hex(std::string_view data);

}  // namespace alignd::daemon
