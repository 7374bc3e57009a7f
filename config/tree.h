// The YAML document as the validator sees it: every node knows its file, line and column, even
// after `include:` has merged several files, and every scalar has its macros expanded.
// Internal to config/.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config/source.h"

namespace alignd::config::detail {

struct Node {
    enum class Kind { null, scalar, sequence, map };
    Kind kind = Kind::null;
    std::string text;  // a scalar's text, macros expanded
    bool quoted = false;
    Location where;
    std::vector<Node> items;                     // a sequence's elements
    std::vector<std::pair<Node, Node>> entries;  // a mapping's (key, value) pairs in file order

    bool is_map() const { return kind == Kind::map; }
    bool is_sequence() const { return kind == Kind::sequence; }
    bool is_scalar() const { return kind == Kind::scalar; }
    bool is_null() const { return kind == Kind::null; }
    const Node* find(std::string_view key) const;
    // A short rendering for messages: the scalar in quotes, "a list", "a mapping", "nothing".
    std::string describe() const;
};

// Where macro values come from, in order: the command line, the environment, the file's own
// `macros:` section, then an inline default `${NAME=default}`.
struct MacroSource {
    std::map<std::string, std::string> command_line;
    std::function<std::optional<std::string>(const std::string&)> environment;
};

// Reads `path` (or `text`, named `file` in messages), resolves `include:` recursively, merges
// the included documents and expands macros in every scalar. Problems go to `diagnostics`; empty
// when a file could not be read or parsed at all (a syntax error, a missing or cyclic include),
// since checking the schema of a partial document would only add noise. `sources` receives every
// file read, the given one first, then each include: in the order read (a file included twice
// appears twice).
std::optional<Node> load_tree_file(const std::string& path, const MacroSource& macros,
                                   std::vector<Diagnostic>& diagnostics, std::vector<SourceFile>& sources);
std::optional<Node> load_tree_text(const std::string& text, const std::string& file,
                                   const MacroSource& macros, std::vector<Diagnostic>& diagnostics,
                                   std::vector<SourceFile>& sources);

// Expands ${NAME}, ${NAME=default} and $(NAME) in `text`; `lookup` answers a macro's value.
// Unknown macros are reported at `where` (the column moved to the macro) and left unexpanded.
std::string expand_macros(const std::string& text, Location where, bool quoted,
                          const std::function<std::optional<std::string>(const std::string&)>& lookup,
                          std::vector<Diagnostic>& diagnostics);

}  // namespace alignd::config::detail
