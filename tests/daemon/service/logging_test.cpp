#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "daemon/service/logging.h"
#include "tests/support/subprocess.h"

using namespace alignd::daemon;

TEST_CASE("Under systemd the console pattern has no timestamp, elsewhere it has one") {
    CHECK(console_pattern(true).find("%Y") == std::string::npos);
    CHECK(console_pattern(true).find("%H") == std::string::npos);
    CHECK(console_pattern(false).find("%H:%M:%S") != std::string::npos);
}

TEST_CASE("The optional log file receives one timestamped line per event") {
    const auto dir = alignd::test::scratch_dir("logging");
    {
        auto log = make_logger({"info", dir + "/alignd.log", true}, "test-file");
        log->info("Start written by {} on {}", "operator", "BL:ALIGN:Start");
        log->debug("not at info level");
    }
    std::ifstream in(dir + "/alignd.log");
    std::stringstream ss;
    ss << in.rdbuf();
    CHECK_THAT(
        ss.str(),
        Catch::Matches(
            R"(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} info  Start written by operator on BL:ALIGN:Start\n)"));
    CHECK_THROWS(make_logger({"loud", "", false}, "bad-level"));
}
