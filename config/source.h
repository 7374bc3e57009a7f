// Where a piece of configuration came from, and errors that name it.
#pragma once

#include <string>
#include <vector>

#include "core/error.h"

namespace alignd::config {

struct Location {
    std::string file;
    int line = 0;    // 1-based; 0 when unknown
    int column = 0;  // 1-based; 0 when unknown
    std::string str() const;  // "file:line:column"
};

class ConfigError : public Error {
public:
    ConfigError(Location where, const std::string& message);
    const Location& where() const { return where_; }

private:
    Location where_;
};

// Parses YAML text and returns the keys of its top-level mapping in file order. A syntax error
// becomes a ConfigError at the offending line and column.
std::vector<std::string> top_level_keys(const std::string& text, const std::string& file);

}  // namespace alignd::config
