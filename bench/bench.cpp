#include "bench/bench.h"

#include "daemon/journal/json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace alignd::bench {

static std::string number(double v) {
    if (!std::isfinite(v)) return "null";  // JSON has no NaN or infinity
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

JsonLine::JsonLine(std::string_view suite, std::string_view case_name) {
    body_ = "\"suite\":" + daemon::json_string(suite) + ",\"case\":" + daemon::json_string(case_name);
}

JsonLine& JsonLine::add(std::string_view key, double value) {
    return add_raw(key, number(value));
}
JsonLine& JsonLine::add(std::string_view key, std::int64_t value) {
    return add_raw(key, std::to_string(value));
}
JsonLine& JsonLine::add(std::string_view key, bool value) {
    return add_raw(key, value ? "true" : "false");
}
JsonLine& JsonLine::add(std::string_view key, std::string_view value) {
    return add_raw(key, daemon::json_string(value));
}
JsonLine& JsonLine::add(std::string_view key, const std::vector<double>& values) {
    std::string a = "[";
    for (std::size_t i = 0; i < values.size(); ++i) a += (i ? "," : "") + number(values[i]);
    return add_raw(key, a + "]");
}
JsonLine& JsonLine::add_raw(std::string_view key, std::string_view json) {
    body_ += "," + daemon::json_string(key) + ":";
    body_ += json;
    return *this;
}
std::string JsonLine::str() const {
    return "{" + body_ + "}";
}
void JsonLine::print() const {
    std::cout << str() << std::endl;
}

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
