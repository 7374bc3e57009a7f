// alignd-bench: shared pieces for benchmark suites. Each suite prints JSON lines, one object per
// measured case, each with at least "suite" and "case".
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace alignd::bench {

struct Args {
    bool quick = false;             // reduced run, under a minute
    std::vector<std::string> rest;  // suite-specific options
};

using SuiteFn = void (*)(const Args&);
struct Suite {
    std::string_view name;
    SuiteFn run;
};

// The table generated from bench/suites/*.cpp by CMake.
const std::vector<Suite>& suites();

// One JSON object printed on one line. Values keep insertion order.
class JsonLine {
public:
    JsonLine(std::string_view suite, std::string_view case_name);
    JsonLine& add(std::string_view key, double value);
    JsonLine& add(std::string_view key, std::int64_t value);
    JsonLine& add(std::string_view key, int value) { return add(key, static_cast<std::int64_t>(value)); }
    JsonLine& add(std::string_view key, bool value);
    JsonLine& add(std::string_view key, std::string_view value);
    JsonLine& add(std::string_view key, const char* value) { return add(key, std::string_view(value)); }
    JsonLine& add(std::string_view key, const std::vector<double>& values);
    // Adds a pre-rendered JSON value (object or array) verbatim.
    JsonLine& add_raw(std::string_view key, std::string_view json);
    std::string str() const;
    void print() const;  // to stdout, flushed

private:
    std::string body_;
};

// Wall-clock seconds of fn(), the median over `repeats` runs.
double median_seconds(const std::function<void()>& fn, int repeats);

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace alignd::bench
