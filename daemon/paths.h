// Where the daemon keeps its data: the journal and, per run, the report folder beside it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace alignd::daemon {

// --data when given, else systemd's $STATE_DIRECTORY (StateDirectory=alignd), else $ALIGND_DATA,
// else /var/lib/alignd.
std::filesystem::path data_dir(const std::optional<std::string>& option);
inline std::filesystem::path journal_path(const std::filesystem::path& data) {
    return data / "journal.sqlite";
}
inline std::filesystem::path run_dir(const std::filesystem::path& data, std::int64_t run) {
    return data / "runs" / std::to_string(run);
}

}  // namespace alignd::daemon
