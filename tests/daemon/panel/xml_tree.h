// A strict little XML reader for the panel tests: elements, attributes, text, comments and the
// declaration; throws std::runtime_error (with the byte offset) on anything not well-formed.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace alignd::test {

struct XmlNode {
    std::string tag;
    std::vector<std::pair<std::string, std::string>> attributes;
    std::string text;  // concatenated character data, entities decoded
    std::vector<std::unique_ptr<XmlNode>> children;

    const std::string* attribute(const std::string& name) const {
        for (const auto& [k, v] : attributes)
            if (k == name) return &v;
        return nullptr;
    }
    template <class F>
    void visit(F&& f) const {
        f(*this);
        for (const auto& c : children) c->visit(f);
    }
};

class XmlReader {
public:
    explicit XmlReader(std::string text) : s_(std::move(text)) {}

    std::unique_ptr<XmlNode> parse() {
        skip_misc();
        auto root = element();
        skip_misc();
        if (i_ != s_.size()) fail("content after the root element");
        return root;
    }

private:
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error("XML not well-formed at byte " + std::to_string(i_) + ": " + what);
    }
    bool starts(const char* p) const { return s_.compare(i_, std::char_traits<char>::length(p), p) == 0; }
    void skip_ws() {
        while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    void skip_until(const char* end) {
        const auto at = s_.find(end, i_);
        if (at == std::string::npos) fail(std::string("missing ") + end);
        i_ = at + std::char_traits<char>::length(end);
    }
    void skip_misc() {
        for (;;) {
            skip_ws();
            if (starts("<?"))
                skip_until("?>");
            else if (starts("<!--"))
                skip_until("-->");
            else
                return;
        }
    }
    std::string name() {
        const std::size_t b = i_;
        while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' ||
                                  s_[i_] == '-' || s_[i_] == '.' || s_[i_] == ':'))
            ++i_;
        if (i_ == b) fail("expected a name");
        return s_.substr(b, i_ - b);
    }
    std::string decode(const std::string& raw) {
        std::string out;
        for (std::size_t k = 0; k < raw.size(); ++k) {
            if (raw[k] == '<') fail("'<' in character data");
            if (raw[k] != '&') {
                out += raw[k];
                continue;
            }
            const auto semi = raw.find(';', k);
            if (semi == std::string::npos) fail("unterminated entity");
            const std::string e = raw.substr(k + 1, semi - k - 1);
            if (e == "lt")
                out += '<';
            else if (e == "gt")
                out += '>';
            else if (e == "amp")
                out += '&';
            else if (e == "quot")
                out += '"';
            else if (e == "apos")
                out += '\'';
            else if (!e.empty() && e[0] == '#')
                out += '?';
            else
                fail("unknown entity &" + e + ";");
            k = semi;
        }
        return out;
    }
    std::unique_ptr<XmlNode> element() {
        if (i_ >= s_.size() || s_[i_] != '<') fail("expected '<'");
        ++i_;
        auto node = std::make_unique<XmlNode>();
        node->tag = name();
        for (;;) {
            skip_ws();
            if (starts("/>")) {
                i_ += 2;
                return node;
            }
            if (starts(">")) {
                ++i_;
                break;
            }
            std::string key = name();
            skip_ws();
            if (i_ >= s_.size() || s_[i_] != '=') fail("expected '=' after attribute " + key);
            ++i_;
            skip_ws();
            if (i_ >= s_.size() || (s_[i_] != '"' && s_[i_] != '\'')) fail("unquoted attribute " + key);
            const char q = s_[i_++];
            const auto end = s_.find(q, i_);
            if (end == std::string::npos) fail("unterminated attribute " + key);
            for (const auto& [k, v] : node->attributes)
                if (k == key) fail("duplicate attribute " + key);
            node->attributes.emplace_back(key, decode(s_.substr(i_, end - i_)));
            i_ = end + 1;
        }
        for (;;) {
            if (i_ >= s_.size()) fail("unclosed <" + node->tag + ">");
            if (starts("<!--")) {
                skip_until("-->");
            } else if (starts("</")) {
                i_ += 2;
                if (name() != node->tag) fail("mismatched </...> for <" + node->tag + ">");
                skip_ws();
                if (i_ >= s_.size() || s_[i_] != '>') fail("expected '>'");
                ++i_;
                return node;
            } else if (s_[i_] == '<') {
                node->children.push_back(element());
            } else {
                const auto lt = s_.find('<', i_);
                if (lt == std::string::npos) fail("unclosed <" + node->tag + ">");
                node->text += decode(s_.substr(i_, lt - i_));
                i_ = lt;
            }
        }
    }

    std::string s_;
    std::size_t i_ = 0;
};

}  // namespace alignd::test
