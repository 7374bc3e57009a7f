// Creating and clearing the only channel of a circuit over and over. libca (7.0.3.1) shuts a
// circuit down as soon as its last channel goes; a search reply for the next channel that arrives
// while that circuit is being torn down binds the channel to the dying circuit, and libca then
// parks it in its disconnect governor for 10 s (docs/ca-server.md, "Idle-circuit race"). The
// server re-answers such searches once the circuit is gone, so every cycle connects at once.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "tests/epics/client/loopback.h"

using namespace alignd::epics;
using alignd::test::Loopback;

namespace {

struct ChurnResult {
    int failures = 0;
    std::string first_failure;
    std::vector<double> connect_seconds;
};

ChurnResult churn(Loopback& lb, int cycles, double connect_timeout, std::chrono::milliseconds hold = {}) {
    ChurnResult r;
    for (int cycle = 0; cycle < cycles; ++cycle) {
        const auto t0 = std::chrono::steady_clock::now();
        try {
            Channel ch(lb.ctx, "CHURN:value");
            ch.wait_connected(connect_timeout);
            r.connect_seconds.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            if (ch.get<double>(2.0) != 4.5) throw std::runtime_error("wrong value");
            std::this_thread::sleep_for(hold);
        } catch (const std::exception& e) {
            r.connect_seconds.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            if (r.failures++ == 0) r.first_failure = "cycle " + std::to_string(cycle) + ": " + e.what();
        }
    }
    return r;
}

}  // namespace

// Holding each channel 50 ms lets libca's search timer go idle, so the next channel's search goes
// out at once and its reply races the teardown of the emptied circuit: without the server's
// search rescue about 1.5 % of these cycles took 3-10 s (6 of 400 measured), with it none.
TEST_CASE("A channel created read and cleared 200 times in a row connects within 2 s every time") {
    Loopback lb;
    lb.server->add("CHURN:value", SharedPV(NativeType::Double, 1, 4.5));
    const ChurnResult r = churn(lb, 200, 2.0, std::chrono::milliseconds(50));
    INFO(r.first_failure);
    REQUIRE(r.failures == 0);
}

// By hand: how long each connection takes, without the 2 s bound (ALIGND_CHURN_CYCLES cycles;
// ALIGND_CHURN_NO_RESCUE=1 turns the server's search rescue off to show the race).
TEST_CASE("Churn connect-time distribution", "[.][churn-measure]") {
    Loopback lb;
    if (std::getenv("ALIGND_CHURN_NO_RESCUE")) {
        lb.server.reset();
        lb.server =
            std::make_unique<Server>(alignd::test::loopback_server_config(lb.port).rescue_searches(false));
    }
    lb.server->add("CHURN:value", SharedPV(NativeType::Double, 1, 4.5));
    const char* n = std::getenv("ALIGND_CHURN_CYCLES");
    const int cycles = n ? std::atoi(n) : 300;
    const char* hold = std::getenv("ALIGND_CHURN_HOLD_MS");
    ChurnResult r = churn(lb, cycles, 15.0, std::chrono::milliseconds(hold ? std::atoi(hold) : 0));
    auto s = r.connect_seconds;
    std::sort(s.begin(), s.end());
    const auto slow = std::count_if(s.begin(), s.end(), [](double x) { return x > 1.0; });
    std::string slow_cycles;
    for (std::size_t i = 0; i < r.connect_seconds.size(); ++i)
        if (r.connect_seconds[i] > 1.0) slow_cycles += " " + std::to_string(i);
    WARN("cycles " << cycles << ", failures " << r.failures << ", slower than 1 s: " << slow << ", median "
                   << s[s.size() / 2] * 1e3 << " ms, p99 " << s[s.size() * 99 / 100] * 1e3 << " ms, max "
                   << s.back() * 1e3 << " ms; slow cycles:" << slow_cycles);
}
