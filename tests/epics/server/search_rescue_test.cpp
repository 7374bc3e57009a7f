// SearchRescue: which searches are answered a second time, and when.
#include <catch2/catch.hpp>

#include <arpa/inet.h>

#include "epics/server/search_rescue.h"

using alignd::epics::server::SearchRescue;
using namespace std::chrono_literals;

namespace {

sockaddr_in addr(const char* ip, std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    inet_pton(AF_INET, ip, &a.sin_addr);
    return a;
}

std::uint32_t ip(const char* s) {
    return addr(s, 0).sin_addr.s_addr;
}

}  // namespace

TEST_CASE(
    "A search answered while a circuit of the same host was emptied is answered again after its close") {
    SearchRescue r;
    const auto t0 = SearchRescue::Clock::now();
    const std::vector<std::uint8_t> request{1, 2, 3};
    r.answered(addr("127.0.0.1", 40000), request, t0 + 1ms);
    REQUIRE_FALSE(r.next_due());
    r.emptied_circuit_closed(ip("127.0.0.1"), t0, t0 + 2ms);
    REQUIRE(r.next_due() == t0 + 2ms + SearchRescue::kDelays[0]);
    REQUIRE(r.take_due(t0 + 3ms).empty());
    auto due = r.take_due(t0 + 2ms + SearchRescue::kDelays[0]);
    REQUIRE(due.size() == 1);
    CHECK(due[0].request == request);
    CHECK(ntohs(due[0].to.sin_port) == 40000);
    due = r.take_due(t0 + 2ms + SearchRescue::kDelays[1]);
    REQUIRE(due.size() == 1);
    CHECK_FALSE(r.next_due());
}

TEST_CASE("A search answered just after an emptied circuit closed is answered again later") {
    SearchRescue r;
    const auto t0 = SearchRescue::Clock::now();
    r.emptied_circuit_closed(ip("127.0.0.1"), t0, t0);
    r.answered(addr("127.0.0.1", 40000), std::vector<std::uint8_t>{7}, t0 + 1ms);
    REQUIRE(r.next_due() == t0 + 1ms + SearchRescue::kDelays[0]);
    CHECK(r.take_due(t0 + 1s).size() == 2);
}

TEST_CASE("Searches of other hosts and searches long before the emptying are answered once") {
    SearchRescue r;
    const auto t0 = SearchRescue::Clock::now();
    r.answered(addr("127.0.0.1", 40000), std::vector<std::uint8_t>{1}, t0);
    r.answered(addr("127.0.0.2", 40000), std::vector<std::uint8_t>{2}, t0 + 1s);
    r.emptied_circuit_closed(ip("127.0.0.1"), t0 + 1s, t0 + 1s + 1ms);
    CHECK_FALSE(r.next_due());
    // Long after a close, a search is answered once.
    r.answered(addr("127.0.0.1", 40000), std::vector<std::uint8_t>{3}, t0 + 3s);
    CHECK_FALSE(r.next_due());
}
