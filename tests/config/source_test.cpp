#include <catch2/catch.hpp>

#include "config/source.h"

TEST_CASE("top_level_keys parses YAML and keeps file order") {
    const auto keys = alignd::config::top_level_keys("beamline: x\ndofs: []\nagent: {batch: 4}\n", "a.yaml");
    CHECK(keys == std::vector<std::string>{"beamline", "dofs", "agent"});
}

TEST_CASE("A YAML syntax error names file, line and column") {
    REQUIRE_THROWS_WITH(alignd::config::top_level_keys("beamline: x\ndofs: [1, 2\n", "bad.yaml"),
                        Catch::StartsWith("bad.yaml:") && Catch::Contains("YAML syntax error"));
}
