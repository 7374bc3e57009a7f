#include <catch2/catch.hpp>

#include <chrono>
#include <sstream>
#include <string>

#include "tests/support/subprocess.h"

using namespace std::chrono_literals;

TEST_CASE("alignd-bench prints one JSON object per line with suite and case") {
    const std::string log = alignd::test::scratch_dir("bench") + "/out.log";
    alignd::test::Subprocess p({alignd::test::binary("bench/alignd-bench"), "memory", "--quick"}, {}, log);
    REQUIRE(p.wait(60s) == 0);
    std::istringstream lines(p.log());
    int n = 0;
    for (std::string line; std::getline(lines, line);) {
        if (line.empty()) continue;
        ++n;
        CHECK(line.front() == '{');
        CHECK(line.back() == '}');
        CHECK_THAT(line, Catch::Contains("\"suite\":\"memory\"") && Catch::Contains("\"case\":"));
    }
    CHECK(n >= 2);
}

TEST_CASE("alignd-bench rejects an unknown suite with status 2") {
    const std::string log = alignd::test::scratch_dir("bench") + "/out.log";
    alignd::test::Subprocess p({alignd::test::binary("bench/alignd-bench"), "no-such-suite"}, {}, log);
    CHECK(p.wait(10s) == 2);
    CHECK_THAT(p.log(), Catch::Contains("unknown suite"));
}
