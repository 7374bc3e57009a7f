#include "config/source.h"

#include <yaml-cpp/yaml.h>

namespace alignd::config {

std::string Location::str() const {
    std::string s = file.empty() ? "<input>" : file;
    if (line > 0) s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
    return s;
}

ConfigError::ConfigError(Location where, const std::string& message)
    : Error(where.str() + ": " + message), where_(std::move(where)) {}

std::vector<std::string> top_level_keys(const std::string& text, const std::string& file) {
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
        throw ConfigError({file, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
    }
    if (!root.IsMap()) throw ConfigError({file, 1, 1}, "the file must be a YAML mapping of sections");
    std::vector<std::string> keys;
    for (const auto& kv : root) keys.push_back(kv.first.as<std::string>());
    return keys;
}

}  // namespace alignd::config
