// JSON strings (RFC 8259 section 7) for every JSON the daemon and its benchmark write: the
// journal's export, the benchmark's result lines.
#pragma once

#include <string>
#include <string_view>

namespace alignd::daemon {

// `s` quoted, with '"', '\\' and every control character escaped (bytes >= 0x80 pass through:
// UTF-8 stays UTF-8).
std::string json_string(std::string_view s);

}  // namespace alignd::daemon
