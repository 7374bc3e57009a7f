#include "config/source.h"

namespace alignd::config {
namespace {

std::string join(const std::vector<Diagnostic>& diagnostics) {
    std::string s;
    for (const auto& d : diagnostics) {
        if (!s.empty()) s += "\n";
        s += d.str();
    }
    return s;
}

}  // namespace

std::string Location::str() const {
    std::string s = file.empty() ? "<input>" : file;
    if (line > 0) s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
    return s;
}

std::string Diagnostic::str() const {
    return where.str() + ": " + message;
}

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : Error(join(diagnostics)), diagnostics_(std::move(diagnostics)) {}

ConfigError::ConfigError(Location where, const std::string& message)
    : ConfigError(std::vector<Diagnostic>{{std::move(where), message}}) {}

}  // namespace alignd::config
