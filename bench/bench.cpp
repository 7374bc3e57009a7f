#include "bench/bench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace alignd::bench {

std::string json_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size() + 2);
    for (char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\t': out += "\\t"; break;
            default:
                if (static_cast<unsigned char>(c) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += c;
                }
        }
    }
    return out;
}

static std::string number(double v) {
    if (!std::isfinite(v)) return "null";  // JSON has no NaN or infinity
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

JsonLine::JsonLine(std::string_view suite, std::string_view case_name) {
    body_ = "\"suite\":\"" + json_escape(suite) + "\",\"case\":\"" + json_escape(case_name) + "\"";
}

JsonLine& JsonLine::add(std::string_view key, double value) {
    return add_raw(key, number(value));
}
JsonLine& JsonLine::add(std::string_view key, std::int64_t value) {
    return add_raw(key, std::to_string(value));
}
JsonLine& JsonLine::add(std::string_view key, bool value) { return add_raw(key, value ? "true" : "false"); }
JsonLine& JsonLine::add(std::string_view key, std::string_view value) {
    return add_raw(key, "\"" + json_escape(value) + "\"");
}
JsonLine& JsonLine::add(std::string_view key, const std::vector<double>& values) {
    std::string a = "[";
    for (std::size_t i = 0; i < values.size(); ++i) a += (i ? "," : "") + number(values[i]);
    return add_raw(key, a + "]");
}
JsonLine& JsonLine::add_raw(std::string_view key, std::string_view json) {
    body_ += ",\"" + json_escape(key) + "\":";
    body_ += json;
    return *this;
}
std::string JsonLine::str() const { return "{" + body_ + "}"; }
void JsonLine::print() const { std::cout << str() << std::endl; }

double median_seconds(const std::function<void()>& fn, int repeats) {
    std::vector<double> t;
    t.reserve(static_cast<std::size_t>(std::max(repeats, 1)));
    for (int i = 0; i < std::max(repeats, 1); ++i) {
        auto t0 = Clock::now();
        fn();
        t.push_back(seconds_since(t0));
    }
    std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
    return t[t.size() / 2];
}

}  // namespace alignd::bench
