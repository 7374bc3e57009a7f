#include "config/tree.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace alignd::config::detail {
namespace fs = std::filesystem;
namespace {

Location at(const std::string& file, const YAML::Mark& mark, const Location& fallback) {
    if (mark.line < 0) return fallback;
    return {file, mark.line + 1, mark.column + 1};
}

// yaml-cpp keeps every pair of a mapping, duplicates included; we report the second one and
// keep the first, which is what yaml-cpp's own lookup would return.
Node convert(const YAML::Node& y, const std::string& file, const Location& fallback,
             std::vector<Diagnostic>& diagnostics) {
    Node n;
    n.where = at(file, y.Mark(), fallback);
    switch (y.Type()) {
        case YAML::NodeType::Scalar:
            n.kind = Node::Kind::scalar;
            n.text = y.Scalar();
            n.quoted = y.Tag() == "!";
            break;
        case YAML::NodeType::Sequence:
            n.kind = Node::Kind::sequence;
            for (const auto& item : y) n.items.push_back(convert(item, file, n.where, diagnostics));
            break;
        case YAML::NodeType::Map:
            n.kind = Node::Kind::map;
            for (const auto& kv : y) {
                Node key = convert(kv.first, file, n.where, diagnostics);
                if (!key.is_scalar()) {
                    diagnostics.push_back({key.where, "a key must be a plain name, not " + key.describe() +
                                                          "; write `name: value`"});
                    continue;
                }
                if (const Node* first = n.find(key.text)) {
                    diagnostics.push_back(
                        {key.where, "key '" + key.text + "' appears twice in this mapping (first at line " +
                                        std::to_string(first->where.line) + "); keep only one of them"});
                    continue;
                }
                Node value = convert(kv.second, file, key.where, diagnostics);
                n.entries.emplace_back(std::move(key), std::move(value));
            }
            break;
        default:
            n.kind = Node::Kind::null;
            break;
    }
    return n;
}

std::optional<Node> parse_text(const std::string& text, const std::string& file,
                               std::vector<Diagnostic>& diagnostics) {
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
        diagnostics.push_back({{file, e.mark.line + 1, e.mark.column + 1},
                               "YAML syntax error: " + e.msg + "; fix the syntax at this position"});
        return std::nullopt;
    }
    Node tree = convert(root, file, {file, 1, 1}, diagnostics);
    if (tree.is_null()) {
        tree.kind = Node::Kind::map;  // an empty file is an empty configuration
    } else if (!tree.is_map()) {
        diagnostics.push_back(
            {tree.where,
             "the file must be a YAML mapping of sections (beamline:, dofs:, ...), not " + tree.describe()});
        return std::nullopt;
    }
    return tree;
}

// Included documents are merged below the including one: mappings merge key by key (the
// including file wins), lists concatenate (included items first), anything else is replaced.
void merge_into(Node& base, Node over) {
    for (auto& [key, value] : over.entries) {
        auto it = std::find_if(base.entries.begin(), base.entries.end(),
                               [&](const auto& e) { return e.first.text == key.text; });
        if (it == base.entries.end()) {
            base.entries.emplace_back(std::move(key), std::move(value));
        } else if (it->second.is_map() && value.is_map()) {
            merge_into(it->second, std::move(value));
        } else if (it->second.is_sequence() && value.is_sequence()) {
            for (auto& item : value.items) it->second.items.push_back(std::move(item));
        } else {
            it->second = std::move(value);
        }
    }
}

struct Loader {
    const MacroSource& macros;
    std::vector<Diagnostic>& diagnostics;
    std::vector<SourceFile>& sources;
    std::vector<std::string> chain;  // canonical paths of the files being read, for cycles
    bool unreadable = false;         // a file could not be read or parsed at all

    std::optional<std::string> outer_macro(const std::string& name) const {
        if (auto it = macros.command_line.find(name); it != macros.command_line.end()) return it->second;
        if (macros.environment) return macros.environment(name);
        return std::nullopt;
    }

    Node document(const std::string& text, const std::string& file, const fs::path& dir) {
        auto parsed = parse_text(text, file, diagnostics);
        if (!parsed) {
            unreadable = true;
            return Node{Node::Kind::map, {}, false, {file, 1, 1}, {}, {}};
        }
        Node self = std::move(*parsed);
        auto inc = std::find_if(self.entries.begin(), self.entries.end(),
                                [](const auto& e) { return e.first.text == "include"; });
        if (inc == self.entries.end()) return self;
        Node includes = std::move(inc->second);
        self.entries.erase(inc);
        std::vector<const Node*> paths;
        if (includes.is_scalar()) {
            paths.push_back(&includes);
        } else if (includes.is_sequence()) {
            for (const auto& p : includes.items) {
                if (p.is_scalar())
                    paths.push_back(&p);
                else
                    diagnostics.push_back(
                        {p.where, "an include: entry must be a file name, not " + p.describe()});
            }
        } else {
            diagnostics.push_back(
                {includes.where,
                 "include: must be a file name or a list of file names, not " + includes.describe()});
        }
        Node merged{Node::Kind::map, {}, false, self.where, {}, {}};
        for (const Node* p : paths) {
            const std::string name = expand_macros(
                p->text, p->where, p->quoted, [&](const std::string& m) { return outer_macro(m); },
                diagnostics);
            merge_into(merged, file_at(dir / name, name, p->where));
        }
        merge_into(merged, std::move(self));
        return merged;
    }

    Node file_at(const fs::path& path, const std::string& shown, const Location& from) {
        std::error_code ec;
        const fs::path canonical = fs::weakly_canonical(path, ec);
        const std::string key = ec ? path.string() : canonical.string();
        if (std::find(chain.begin(), chain.end(), key) != chain.end()) {
            std::string cycle;
            for (const auto& c : chain) cycle += fs::path(c).filename().string() + " -> ";
            diagnostics.push_back({from, "include cycle: " + cycle + fs::path(key).filename().string() +
                                             "; remove one of these include: lines"});
            unreadable = true;
            return Node{Node::Kind::map, {}, false, from, {}, {}};
        }
        std::ifstream in(path);
        if (!in) {
            unreadable = true;
            if (chain.empty()) {
                diagnostics.push_back({from, "cannot read the configuration file " + path.string()});
                return Node{Node::Kind::map, {}, false, from, {}, {}};
            }
            diagnostics.push_back(
                {from, "cannot read '" + shown + "' (looked for " + path.string() +
                           "); fix the path (an include: is relative to the including file)"});
            return Node{Node::Kind::map, {}, false, from, {}, {}};
        }
        std::stringstream ss;
        ss << in.rdbuf();
        sources.push_back({path.string(), ss.str()});
        chain.push_back(key);
        Node n = document(sources.back().text, path.string(), path.parent_path());
        chain.pop_back();
        return n;
    }
};

void expand_all(Node& n, const std::function<std::optional<std::string>(const std::string&)>& lookup,
                std::vector<Diagnostic>& diagnostics) {
    if (n.is_scalar()) n.text = expand_macros(n.text, n.where, n.quoted, lookup, diagnostics);
    for (auto& item : n.items) expand_all(item, lookup, diagnostics);
    for (auto& [key, value] : n.entries) expand_all(value, lookup, diagnostics);
}

Node finish(Node tree, const MacroSource& macros, std::vector<Diagnostic>& diagnostics) {
    std::map<std::string, std::string> defaults;
    if (const Node* section = tree.find("macros")) {
        if (section->is_map()) {
            for (const auto& [key, value] : section->entries) {
                if (value.is_scalar())
                    defaults[key.text] = value.text;
                else
                    diagnostics.push_back({value.where, "the default of macro '" + key.text +
                                                            "' must be a plain value, not " +
                                                            value.describe()});
            }
        } else if (!section->is_null()) {
            diagnostics.push_back({section->where, "macros: must be a mapping of NAME: default value, not " +
                                                       section->describe()});
        }
    }
    auto lookup = [&](const std::string& name) -> std::optional<std::string> {
        if (auto it = macros.command_line.find(name); it != macros.command_line.end()) return it->second;
        if (macros.environment)
            if (auto v = macros.environment(name)) return v;
        if (auto it = defaults.find(name); it != defaults.end()) return it->second;
        return std::nullopt;
    };
    for (auto& [key, value] : tree.entries)
        if (key.text != "macros") expand_all(value, lookup, diagnostics);
    return tree;
}

bool is_name_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

}  // namespace

const Node* Node::find(std::string_view key) const {
    for (const auto& [k, v] : entries)
        if (k.text == key) return &v;
    return nullptr;
}

std::string Node::describe() const {
    switch (kind) {
        case Kind::scalar:
            return "'" + text + "'";
        case Kind::sequence:
            return "a list";
        case Kind::map:
            return "a mapping";
        default:
            return "nothing";
    }
}

std::string expand_macros(const std::string& text, Location where, bool quoted,
                          const std::function<std::optional<std::string>(const std::string&)>& lookup,
                          std::vector<Diagnostic>& diagnostics) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char open = i + 1 < text.size() ? text[i + 1] : '\0';
        if (text[i] != '$' || (open != '{' && open != '(')) {
            out += text[i];
            continue;
        }
        const char close = open == '{' ? '}' : ')';
        const std::size_t end = text.find(close, i + 2);
        Location here = where;
        // The column is exact for a single-line scalar; a quote adds one character.
        if (here.column > 0 && text.find('\n') == std::string::npos)
            here.column += static_cast<int>(i) + (quoted ? 1 : 0);
        if (end == std::string::npos) {
            diagnostics.push_back({here, std::string("macro reference '") + text.substr(i) +
                                             "' has no closing '" + close + "'; write ${NAME}"});
            out += text.substr(i);
            break;
        }
        const std::string body = text.substr(i + 2, end - i - 2);
        const std::size_t eq = body.find('=');
        const std::string name = body.substr(0, eq);
        if (name.empty() || !std::all_of(name.begin(), name.end(), is_name_char)) {
            diagnostics.push_back(
                {here, "'" + text.substr(i, end - i + 1) +
                           "' is not a macro reference; a macro name has letters, digits and _ only"});
            out += text.substr(i, end - i + 1);
        } else if (auto value = lookup(name)) {
            out += *value;
        } else if (eq != std::string::npos) {
            out += body.substr(eq + 1);
        } else {
            diagnostics.push_back({here, "macro '" + name + "' is not defined; pass -m " + name +
                                             "=VALUE, set the environment variable " + name +
                                             ", or give a default under macros:"});
            out += text.substr(i, end - i + 1);
        }
        i = end;
    }
    return out;
}

std::optional<Node> load_tree_file(const std::string& path, const MacroSource& macros,
                                   std::vector<Diagnostic>& diagnostics, std::vector<SourceFile>& sources) {
    Loader loader{macros, diagnostics, sources, {}};
    Node tree = loader.file_at(path, path, {path, 0, 0});
    if (loader.unreadable) return std::nullopt;
    return finish(std::move(tree), macros, diagnostics);
}

std::optional<Node> load_tree_text(const std::string& text, const std::string& file,
                                   const MacroSource& macros, std::vector<Diagnostic>& diagnostics,
                                   std::vector<SourceFile>& sources) {
    Loader loader{macros, diagnostics, sources, {}};
    sources.push_back({file, text});
    Node tree = loader.document(text, file, fs::current_path());
    if (loader.unreadable) return std::nullopt;
    return finish(std::move(tree), macros, diagnostics);
}

}  // namespace alignd::config::detail
