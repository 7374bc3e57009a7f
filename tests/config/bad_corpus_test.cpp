// The corpus of broken configurations under tests/config/bad/: each file states, in comment lines
// at its end, every error it must produce ("# expect: LINE:COLUMN: message", matched as a
// substring of "<file>:LINE:COLUMN: message"), optionally "# mode: ask-tell" and
// "# macro: NAME=VALUE". The number of errors must equal the number of expectations: all errors
// are reported at once, and nothing else is.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "config/beamline.h"
#include "tests/support/subprocess.h"

namespace fs = std::filesystem;
using namespace alignd::config;

namespace {

struct Case {
    fs::path path;
    std::vector<std::string> expect;
    LoadOptions options;
};

Case read_case(const fs::path& path) {
    Case c{path, {}, {}};
    c.options.environment = [](const std::string& name) -> std::optional<std::string> {
        if (name == "ALIGND_TEST_ENV_PREFIX") return std::string("ENV:");
        return std::nullopt;
    };
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("# expect: ", 0) == 0) {
            std::string e = line.substr(10);
            // A bare LINE:COLUMN refers to this file.
            if (std::regex_search(e, std::regex("^[0-9]+:[0-9]+: "))) e = path.filename().string() + ":" + e;
            c.expect.push_back(e);
        } else if (line == "# mode: ask-tell") {
            c.options.mode = LoadOptions::Mode::ask_tell;
        } else if (line.rfind("# macro: ", 0) == 0) {
            parse_macro_argument(line.substr(9), c.options.macros);
        }
    }
    return c;
}

std::vector<fs::path> corpus() {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(alignd::test::source("tests/config/bad")))
        if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

// Diagnostics with directories stripped, so expectations need only file names.
std::vector<std::string> diagnostics_of(const ConfigError& e) {
    std::vector<std::string> out;
    const std::string dir = alignd::test::source("tests/config/bad");
    for (auto d : e.diagnostics()) {
        std::string s = d.str();
        for (const std::string& prefix : {dir + "/include/", dir + "/"})
            for (std::size_t at; (at = s.find(prefix)) != std::string::npos;) s.erase(at, prefix.size());
        out.push_back(s);
    }
    return out;
}

}  // namespace

TEST_CASE("The corpus of bad configurations holds at least 40 files, each stating its errors") {
    const auto files = corpus();
    CHECK(files.size() >= 40);
    for (const auto& f : files) {
        INFO(f.filename().string());
        CHECK_FALSE(read_case(f).expect.empty());
    }
}

TEST_CASE("Every bad configuration fails with exactly its expected errors, each at file:line:column") {
    for (const auto& file : corpus()) {
        const Case c = read_case(file);
        INFO("file: " << file.filename().string());
        try {
            load_file(file.string(), c.options);
            FAIL_CHECK("loaded without error: " << file.filename().string());
        } catch (const ConfigError& e) {
            const auto got = diagnostics_of(e);
            std::string all;
            for (const auto& g : got) all += "\n  " + g;
            INFO("errors:" << all);
            CHECK(got.size() == c.expect.size());
            for (const auto& want : c.expect) {
                INFO("expected: " << want);
                CHECK(std::any_of(got.begin(), got.end(),
                                  [&](const std::string& g) { return g.find(want) != std::string::npos; }));
            }
        }
    }
}
