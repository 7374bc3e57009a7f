// Where a piece of configuration came from, and errors that name it.
#pragma once

#include <string>
#include <vector>

#include "core/error.h"

namespace alignd::config {

struct Location {
    std::string file;
    int line = 0;             // 1-based; 0 when unknown
    int column = 0;           // 1-based; 0 when unknown
    std::string str() const;  // "file:line:column"
};

// One file a configuration was built from, byte for byte.
struct SourceFile {
    std::string path;  // as opened: the path given, or an include: resolved against its including file
    std::string text;
};

// One finding of validation: where, what is wrong, and what to do about it (one sentence each).
struct Diagnostic {
    Location where;
    std::string message;
    std::string str() const;  // "file:line:column: message"
};

// Every problem found in a configuration, reported at once. what() is one line per diagnostic.
class ConfigError : public Error {
public:
    explicit ConfigError(std::vector<Diagnostic> diagnostics);
    ConfigError(Location where, const std::string& message);
    const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
    const Location& where() const { return diagnostics_.front().where; }

private:
    std::vector<Diagnostic> diagnostics_;
};

}  // namespace alignd::config
