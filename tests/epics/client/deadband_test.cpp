// Monitor deadbands (MDEL/ADEL style): DBE_VALUE and DBE_LOG subscriptions see only the posts
// that moved the value by more than their deadband; alarm changes still reach DBE_ALARM.
#include <catch2/catch.hpp>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "tests/epics/client/loopback.h"
#include "tests/support/eventually.h"

using namespace alignd::epics;
using alignd::test::Loopback;

using alignd::test::eventually;

namespace {

struct Seen {
    std::mutex m;
    std::vector<double> values;
    void add(const Timed<double>& v) {
        std::lock_guard lk(m);
        values.push_back(v.value);
    }
    std::vector<double> get() {
        std::lock_guard lk(m);
        return values;
    }
    bool has(double x) {
        std::lock_guard lk(m);
        return !values.empty() && values.back() == x;
    }
};

}  // namespace

TEST_CASE("DBE_VALUE and DBE_LOG monitors honour the PV's value and archive deadbands") {
    Loopback lb;
    SharedPV pv(NativeType::Double, 1, 0.0);
    pv.set_deadband({.value = 0.5, .archive = 2.0});
    lb.server->add("D:ai", pv);
    Channel ch(lb.ctx, "D:ai");
    ch.wait_connected(5.0);
    Seen value, log, alarm;
    auto sv = ch.subscribe<double>([&](const Timed<double>& v) { value.add(v); }, Events::Value);
    auto sl = ch.subscribe<double>([&](const Timed<double>& v) { log.add(v); }, Events::Log);
    auto sa = ch.subscribe<double>([&](const Timed<double>& v) { alarm.add(v); }, Events::Alarm);
    REQUIRE(eventually([&] { return value.has(0.0) && log.has(0.0) && alarm.has(0.0); }));

    pv.post(0.3);  // within both deadbands of 0
    pv.post(0.6);  // beyond 0.5: DBE_VALUE
    REQUIRE(eventually([&] { return value.has(0.6); }));
    pv.post(1.0);  // 0.4 from 0.6: nothing
    pv.post(2.5);  // 1.9 from 0.6: DBE_VALUE; 2.5 from 0: DBE_LOG
    REQUIRE(eventually([&] { return value.has(2.5) && log.has(2.5); }));
    pv.post(2.6, {.status = 4, .severity = Severity::Minor});  // within deadbands, alarm changed
    REQUIRE(eventually([&] { return alarm.has(2.6); }));
    pv.post(10.0);  // beyond both
    REQUIRE(eventually([&] { return value.has(10.0) && log.has(10.0); }));

    CHECK(value.get() == std::vector<double>{0.0, 0.6, 2.5, 10.0});
    CHECK(log.get() == std::vector<double>{0.0, 2.5, 10.0});
    CHECK(alarm.get() == std::vector<double>{0.0, 2.6});
    CHECK(ch.get<double>() == 10.0);  // a get always reads the newest value
}

TEST_CASE("A zero deadband drops repeated values and the default posts every value") {
    Loopback lb;
    SharedPV zero(NativeType::Long, 1, std::int32_t{1});
    zero.set_deadband({.value = 0, .archive = 0});
    SharedPV every(NativeType::Long, 1, std::int32_t{1});
    lb.server->add("D:zero", zero);
    lb.server->add("D:every", every);
    Channel cz(lb.ctx, "D:zero"), ce(lb.ctx, "D:every");
    cz.wait_connected(5.0);
    ce.wait_connected(5.0);
    Seen sz, se;
    auto a = cz.subscribe<double>([&](const Timed<double>& v) { sz.add(v); }, Events::Value);
    auto b = ce.subscribe<double>([&](const Timed<double>& v) { se.add(v); }, Events::Value);
    REQUIRE(eventually([&] { return sz.has(1) && se.has(1); }));
    for (std::int32_t x : {1, 1, 2, 2, 3}) {
        zero.post(x);
        every.post(x);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // no coalescing in between
    }
    REQUIRE(eventually([&] { return sz.has(3) && se.get().size() == 6; }));
    CHECK(sz.get() == std::vector<double>{1, 2, 3});
    CHECK(se.get() == std::vector<double>{1, 1, 1, 2, 2, 3});
}
