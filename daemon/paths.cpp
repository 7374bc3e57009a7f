#include "daemon/paths.h"

#include <cstdlib>

namespace alignd::daemon {

std::filesystem::path data_dir(const std::optional<std::string>& option) {
    if (option && !option->empty()) return *option;
    if (const char* s = std::getenv("STATE_DIRECTORY"); s && *s) {
        // systemd passes a colon-separated list when several StateDirectory= are set.
        const std::string all = s;
        return all.substr(0, all.find(':'));
    }
    if (const char* s = std::getenv("ALIGND_DATA"); s && *s) return s;
    return "/var/lib/alignd";
}

}  // namespace alignd::daemon
