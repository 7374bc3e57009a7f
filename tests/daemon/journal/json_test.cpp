#include <catch2/catch.hpp>

#include "daemon/journal/json.h"

using alignd::daemon::json_string;

TEST_CASE("json_string quotes and escapes quotes and backslashes and control characters and keeps UTF-8") {
    CHECK(json_string("") == "\"\"");
    CHECK(json_string("kb4") == "\"kb4\"");
    CHECK(json_string("say \"hi\"\\") == "\"say \\\"hi\\\"\\\\\"");
    CHECK(json_string("a\nb\rc\td") == "\"a\\nb\\rc\\td\"");
    CHECK(json_string(std::string("\x01\x1f", 2)) == "\"\\u0001\\u001f\"");
    CHECK(json_string(std::string("nul\0x", 5)) == "\"nul\\u0000x\"");
    CHECK(json_string("\xc2\xb5rad") == "\"\xc2\xb5rad\"");  // micro sign, UTF-8
}
