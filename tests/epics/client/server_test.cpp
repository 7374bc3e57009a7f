// The client against the project's own CA server on loopback: every native type, scalars and
// arrays, TIME and CTRL classes, puts and put-callbacks, monitors, and reconnection.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <numeric>
#include <thread>

#include "tests/epics/client/loopback.h"
#include "tests/support/eventually.h"

using namespace alignd::epics;
using alignd::test::Loopback;
namespace srv = alignd::epics;

using alignd::test::eventually;

namespace {

// Values a monitor delivered, shared with its callback thread.
template <class T>
struct Collected {
    std::mutex m;
    std::vector<Timed<T>> values;
    void add(const Timed<T>& v) {
        std::lock_guard lk(m);
        values.push_back(v);
    }
    std::size_t size() {
        std::lock_guard lk(m);
        return values.size();
    }
    Timed<T> last() {
        std::lock_guard lk(m);
        return values.back();
    }
};

}  // namespace

TEST_CASE("Every native scalar type connects with its type, count, access and value") {
    Loopback lb;
    srv::Metadata dm;
    dm.units = "mm";
    dm.precision = 4;
    dm.display_low = -10;
    dm.display_high = 10;
    dm.control_low = -5;
    dm.control_high = 5;
    dm.alarm_high = 9;
    dm.warning_high = 8;
    srv::Metadata em;
    em.enum_strings = {"Off", "On", "Fault"};
    lb.server->add("T:double", srv::SharedPV(NativeType::Double, 1, 1.25, dm));
    lb.server->add("T:float", srv::SharedPV(NativeType::Float, 1, 2.5));
    lb.server->add("T:long", srv::SharedPV(NativeType::Long, 1, std::int32_t{-70000}));
    lb.server->add("T:short", srv::SharedPV(NativeType::Short, 1, std::int32_t{-1234}));
    lb.server->add("T:char", srv::SharedPV(NativeType::Char, 1, std::int32_t{200}));
    lb.server->add("T:enum", srv::SharedPV(NativeType::Enum, 1, std::int32_t{1}, em));
    lb.server->add("T:string", srv::SharedPV(NativeType::String, 1, "hello beamline"));

    Channel d(lb.ctx, "T:double"), f(lb.ctx, "T:float"), l(lb.ctx, "T:long"), s(lb.ctx, "T:short"),
        c(lb.ctx, "T:char"), e(lb.ctx, "T:enum"), str(lb.ctx, "T:string");
    for (Channel* ch : {&d, &f, &l, &s, &c, &e, &str}) {
        ch->wait_connected();
        CHECK(ch->element_count() == 1);
        CHECK(ch->read_access());
        CHECK(ch->write_access());
        CHECK_FALSE(ch->host().empty());
    }
    CHECK(d.native_type() == FieldType::Double);
    CHECK(f.native_type() == FieldType::Float);
    CHECK(l.native_type() == FieldType::Long);
    CHECK(s.native_type() == FieldType::Short);
    CHECK(c.native_type() == FieldType::Char);
    CHECK(e.native_type() == FieldType::Enum);
    CHECK(str.native_type() == FieldType::String);

    CHECK(d.get<double>() == 1.25);
    CHECK(f.get<float>() == 2.5f);
    CHECK(l.get<std::int32_t>() == -70000);
    CHECK(s.get<std::int16_t>() == -1234);
    CHECK(c.get<std::uint8_t>() == 200);
    CHECK(str.get<std::string>() == "hello beamline");
    // Conversions the server performs: a number read as another type, or as a string.
    CHECK(l.get<double>() == -70000.0);
    CHECK(s.get<std::int32_t>() == -1234);
    CHECK(std::stod(d.get<std::string>()) == Approx(1.25));

    const EnumValue ev = e.get<EnumValue>();
    CHECK(ev.index == 1);
    CHECK(ev.text == "On");
    CHECK(e.get<std::uint16_t>() == 1);
    CHECK(e.get<std::string>() == "On");

    const Timed<double> td = d.get_timed<double>();
    CHECK(td.severity == AlarmSeverity::None);
    const auto age = std::chrono::system_clock::now() - td.stamp;
    CHECK(age > std::chrono::seconds(-5));
    CHECK(age < std::chrono::minutes(5));
}

TEST_CASE("Control metadata arrives through DBR_CTRL: units, precision, limits and enum strings") {
    Loopback lb;
    srv::Metadata dm;
    dm.units = "mrad";
    dm.precision = 3;
    dm.display_low = -2;
    dm.display_high = 2;
    dm.alarm_low = -1.9;
    dm.warning_low = -1.5;
    dm.warning_high = 1.5;
    dm.alarm_high = 1.9;
    dm.control_low = -1;
    dm.control_high = 1;
    lb.server->add("C:pitch", srv::SharedPV(NativeType::Double, 1, 0.1, dm));
    srv::Metadata lm;
    lm.units = "cts";
    lm.control_low = 0;
    lm.control_high = 4095;
    lb.server->add("C:long", srv::SharedPV(NativeType::Long, 1, std::int32_t{7}, lm));
    srv::Metadata em;
    em.enum_strings = {"Single", "Multiple", "Continuous"};
    lb.server->add("C:mode", srv::SharedPV(NativeType::Enum, 1, std::int32_t{2}, em));

    const Control c = Channel(lb.ctx, "C:pitch").control();
    CHECK(c.type == FieldType::Double);
    CHECK(c.units == "mrad");
    CHECK(c.precision == 3);
    CHECK(c.display_low == -2);
    CHECK(c.display_high == 2);
    CHECK(c.alarm_low == Approx(-1.9));
    CHECK(c.warning_low == Approx(-1.5));
    CHECK(c.warning_high == Approx(1.5));
    CHECK(c.alarm_high == Approx(1.9));
    CHECK(c.control_low == -1);
    CHECK(c.control_high == 1);

    const Control l = Channel(lb.ctx, "C:long").control();
    CHECK(l.type == FieldType::Long);
    CHECK(l.units == "cts");
    CHECK(l.control_high == 4095);

    const Control m = Channel(lb.ctx, "C:mode").control();
    CHECK(m.type == FieldType::Enum);
    CHECK(m.enum_strings == std::vector<std::string>{"Single", "Multiple", "Continuous"});
}

TEST_CASE("Arrays of every numeric type are read at the server's current length") {
    Loopback lb;
    lb.server->add("A:double", srv::SharedPV(NativeType::Double, 100, std::vector<double>{1.5, -2.5, 3.5}));
    lb.server->add("A:float", srv::SharedPV(NativeType::Float, 100, std::vector<float>{0.5f, 1.5f}));
    lb.server->add("A:long",
                   srv::SharedPV(NativeType::Long, 100, std::vector<std::int32_t>{1 << 20, -5, 7, 9}));
    lb.server->add("A:short", srv::SharedPV(NativeType::Short, 100, std::vector<std::int16_t>{-3, 4}));
    // uint16 pixels above 32767 travel bit for bit as CA shorts.
    lb.server->add("A:u16",
                   srv::SharedPV(NativeType::Short, 100, std::vector<std::uint16_t>{0, 40000, 65535}));
    lb.server->add("A:char",
                   srv::SharedPV(NativeType::Char, 100, std::vector<std::uint8_t>{0, 128, 255, 1, 2}));

    Channel d(lb.ctx, "A:double"), f(lb.ctx, "A:float"), l(lb.ctx, "A:long"), s(lb.ctx, "A:short"),
        u(lb.ctx, "A:u16"), c(lb.ctx, "A:char");
    d.wait_connected();
    CHECK(d.element_count() == 100);
    CHECK(d.get<std::vector<double>>() == std::vector<double>{1.5, -2.5, 3.5});
    CHECK(f.get<std::vector<float>>() == std::vector<float>{0.5f, 1.5f});
    CHECK(l.get<std::vector<std::int32_t>>() == std::vector<std::int32_t>{1 << 20, -5, 7, 9});
    CHECK(s.get<std::vector<std::int16_t>>() == std::vector<std::int16_t>{-3, 4});
    CHECK(u.get<std::vector<std::uint16_t>>() == std::vector<std::uint16_t>{0, 40000, 65535});
    CHECK(c.get<std::vector<std::uint8_t>>() == std::vector<std::uint8_t>{0, 128, 255, 1, 2});
    // One type read as another: the server converts element by element.
    CHECK(l.get<std::vector<double>>() == std::vector<double>{1 << 20, -5, 7, 9});
    CHECK(d.get<double>() == 1.5);

    // Array puts, then the new current length is what a get returns.
    d.put_wait(std::vector<double>{9, 8, 7, 6, 5});
    CHECK(d.get<std::vector<double>>() == std::vector<double>{9, 8, 7, 6, 5});
    u.put_wait(std::vector<std::uint16_t>{65000, 1});
    CHECK(u.get<std::vector<std::uint16_t>>() == std::vector<std::uint16_t>{65000, 1});
    CHECK_THROWS_AS(c.put(std::vector<std::uint8_t>(101, 1)), CaError);  // more than the native count
}

TEST_CASE("A camera-sized 4096x4096 uint16 frame (32 MiB) is read whole") {
    Loopback lb;
    const std::size_t n = 4096u * 4096u;
    std::vector<std::uint16_t> frame(n);
    for (std::size_t i = 0; i < n; ++i) frame[i] = static_cast<std::uint16_t>(i * 2654435761u >> 16);
    lb.server->add("CAM:image1:ArrayData", srv::SharedPV(NativeType::Short, n, frame));
    Channel ch(lb.ctx, "CAM:image1:ArrayData");
    ch.wait_connected();
    CHECK(ch.element_count() == n);
    const auto got = ch.get<std::vector<std::uint16_t>>(30.0);
    REQUIRE(got.size() == n);
    CHECK(got == frame);
}

TEST_CASE("put, put-callback and put_wait write every scalar type") {
    Loopback lb;
    srv::Metadata em;
    em.enum_strings = {"Done", "Acquire"};
    lb.server->add("P:double", srv::SharedPV(NativeType::Double, 1, 0.0));
    lb.server->add("P:long", srv::SharedPV(NativeType::Long, 1, std::int32_t{0}));
    lb.server->add("P:short", srv::SharedPV(NativeType::Short, 1, std::int32_t{0}));
    lb.server->add("P:enum", srv::SharedPV(NativeType::Enum, 1, std::int32_t{0}, em));
    lb.server->add("P:string", srv::SharedPV(NativeType::String, 1, ""));
    Channel d(lb.ctx, "P:double"), l(lb.ctx, "P:long"), s(lb.ctx, "P:short"), e(lb.ctx, "P:enum"),
        str(lb.ctx, "P:string");
    d.wait_connected();
    d.put(3.25);
    CHECK(eventually([&] { return d.get<double>() == 3.25; }));
    d.put_wait(-1.0);
    CHECK(d.get<double>() == -1.0);
    l.put_wait(std::int32_t{123456});
    CHECK(l.get<std::int32_t>() == 123456);
    s.put_wait(std::int16_t{-42});
    CHECK(s.get<std::int16_t>() == -42);
    e.put_wait(std::uint16_t{1});
    CHECK(e.get<EnumValue>().text == "Acquire");
    e.put_wait(std::string("Done"));
    CHECK(e.get<std::uint16_t>() == 0);
    str.put_wait(std::string("XF:08BM"));
    CHECK(str.get<std::string>() == "XF:08BM");
    CHECK_THROWS_AS(str.put(std::string(40, 'x')), alignd::InvalidInput);

    // No lock: wait() returning promises that the callback has returned (a CI run under ASan once
    // leaked the message when the test read `called` first and left while the callback still ran).
    bool called = false;
    std::string message;
    PutCompletion op = d.put_callback(7.0, [&](bool ok, const std::string& m) {
        called = ok;
        message = m;
    });
    REQUIRE(op.wait(5.0));
    CHECK(called);
    CHECK(message == "Normal successful completion");
    CHECK(d.get<double>() == 7.0);
}

TEST_CASE("wait() on a put-callback returns only after the completion callback has returned") {
    Loopback lb;
    lb.server->add("P:slowcb", srv::SharedPV(NativeType::Double, 1, 0.0));
    Channel ch(lb.ctx, "P:slowcb");
    ch.wait_connected();
    std::atomic<bool> returned{false};
    PutCompletion op = ch.put_callback(1.5, [&](bool, const std::string&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        returned = true;
    });
    REQUIRE(op.wait(5.0));
    CHECK(returned.load());
    CHECK(op.done());
}

TEST_CASE("A put-callback that the server completes late is waited for, and one never completed times out") {
    Loopback lb;
    srv::SharedPV pv(NativeType::Double, 1, 0.0);
    std::mutex m;
    std::vector<srv::PutOperation> held;
    pv.on_put([&](srv::PutOperation op) {
        std::lock_guard lk(m);
        held.push_back(op);
    });
    lb.server->add("M:late", pv);
    Channel ch(lb.ctx, "M:late");
    ch.wait_connected();

    PutCompletion op = ch.put_callback(2.5);
    REQUIRE(eventually([&] {
        std::lock_guard lk(m);
        return !held.empty();
    }));
    CHECK_FALSE(op.done());
    CHECK_FALSE(op.wait(0.2));  // the "motor" is still moving
    std::thread finisher([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        std::lock_guard lk(m);
        pv.post(held.back().value());
        held.back().complete();
    });
    CHECK(op.wait(10.0));
    finisher.join();
    CHECK(op.done());
    CHECK(ch.get<double>() == 2.5);

    // A put that nobody completes: put_wait reports a timeout naming the PV.
    try {
        ch.put_wait(3.0, 0.3);
        FAIL("put_wait returned without completion");
    } catch (const CaError& e) {
        CHECK(e.timed_out());
        CHECK_THAT(e.what(), Catch::Contains("M:late"));
    }
    std::lock_guard lk(m);
    for (auto& h : held) h.complete();
}

TEST_CASE("A rejected put-callback and a write to a read-only PV are errors naming the PV") {
    Loopback lb;
    srv::SharedPV guarded(NativeType::Double, 1, 0.0);
    guarded.on_put([](srv::PutOperation op) { op.reject(160, "refused by the test"); });
    lb.server->add("R:guarded", guarded);
    srv::Access ro;
    ro.read_only = true;
    lb.server->add("R:rbv", srv::SharedPV(NativeType::Double, 1, 1.0, {}, ro));

    Channel g(lb.ctx, "R:guarded");
    g.wait_connected();
    try {
        g.put_wait(1.0, 5.0);
        FAIL("a rejected put succeeded");
    } catch (const CaError& e) {
        CHECK_FALSE(e.timed_out());
        CHECK(e.pv() == "R:guarded");
    }
    Channel r(lb.ctx, "R:rbv");
    r.wait_connected();
    CHECK(r.read_access());
    CHECK_FALSE(r.write_access());
    CHECK_THROWS_AS(r.put(2.0), CaError);
    CHECK(r.get<double>() == 1.0);
}

TEST_CASE("Monitors deliver the current value at once, then every posted value with alarm and timestamp") {
    Loopback lb;
    srv::SharedPV pv(NativeType::Double, 1, 0.5);
    lb.server->add("MON:x", pv);
    Channel ch(lb.ctx, "MON:x");
    ch.wait_connected();
    Collected<double> got;
    Subscription sub = ch.subscribe<double>([&](const Timed<double>& v) { got.add(v); });
    REQUIRE(eventually([&] { return got.size() >= 1; }));
    CHECK(got.last().value == 0.5);
    for (int i = 1; i <= 20; ++i) pv.post(static_cast<double>(i));
    REQUIRE(eventually([&] { return got.size() >= 1 && got.last().value == 20.0; }));
    // Values arrive in order (the server may coalesce a burst, never reorder it).
    {
        std::lock_guard lk(got.m);
        for (std::size_t i = 1; i < got.values.size(); ++i)
            CHECK(got.values[i].value > got.values[i - 1].value);
    }
    // An alarm: DBE_ALARM subscribers see the severity change.
    Collected<double> alarms;
    Subscription asub = ch.subscribe<double>([&](const Timed<double>& v) { alarms.add(v); }, Events::Alarm);
    REQUIRE(eventually([&] { return alarms.size() >= 1; }));
    pv.post(21.0, srv::Alarm{3, srv::Severity::Major});
    REQUIRE(eventually([&] { return alarms.last().severity == AlarmSeverity::Major; }));
    CHECK(alarms.last().alarm_status == 3);
    CHECK(alarms.last().value == 21.0);
    CHECK(alarms.last().stamp.time_since_epoch().count() != 0);
}

TEST_CASE("Monitors of arrays and strings, and DBE_PROPERTY on a metadata change") {
    Loopback lb;
    srv::SharedPV arr(NativeType::Short, 1000, std::vector<std::uint16_t>{1, 2, 3});
    srv::SharedPV text(NativeType::String, 1, "a");
    srv::SharedPV prop(NativeType::Double, 1, 1.0);
    lb.server->add("MON:arr", arr);
    lb.server->add("MON:text", text);
    lb.server->add("MON:prop", prop);
    Channel a(lb.ctx, "MON:arr"), t(lb.ctx, "MON:text"), p(lb.ctx, "MON:prop");
    Collected<std::vector<std::uint16_t>> ga;
    Collected<std::string> gt;
    Collected<double> gp;
    Subscription sa = a.subscribe<std::vector<std::uint16_t>>([&](const auto& v) { ga.add(v); });
    Subscription st = t.subscribe<std::string>([&](const auto& v) { gt.add(v); });
    Subscription sp = p.subscribe<double>([&](const auto& v) { gp.add(v); }, Events::Property);
    REQUIRE(eventually([&] { return ga.size() >= 1 && gt.size() >= 1 && gp.size() >= 1; }));
    CHECK(ga.last().value == std::vector<std::uint16_t>{1, 2, 3});
    arr.post(std::vector<std::uint16_t>(500, 60000));
    text.post("b");
    REQUIRE(eventually([&] { return ga.last().value.size() == 500 && gt.last().value == "b"; }));
    CHECK(ga.last().value[499] == 60000);
    const std::size_t before = gp.size();
    prop.post(2.0);  // a value change is no property event
    srv::Metadata m;
    m.units = "keV";
    prop.set_metadata(m);
    REQUIRE(eventually([&] { return gp.size() > before; }));
}

TEST_CASE("A channel drops when its server stops and reconnects by itself when it serves again") {
    Loopback lb;
    auto serve = [&](double v) { lb.server->add("RC:x", srv::SharedPV(NativeType::Double, 1, v)); };
    serve(1.0);
    std::atomic<int> ups{0}, downs{0};
    Channel ch(lb.ctx, "RC:x", [&](Connection c) { (c == Connection::Connected ? ups : downs)++; });
    ch.wait_connected();
    Collected<double> got;
    Subscription sub = ch.subscribe<double>([&](const Timed<double>& v) { got.add(v); });
    REQUIRE(eventually([&] { return got.size() >= 1; }));
    // The connection callback runs on the libca thread just after connected() changes (so that it
    // sees the new state): the counts are polled, not read once.
    CHECK(eventually([&] { return ups == 1; }));

    lb.restart_server();
    REQUIRE(eventually([&] { return !ch.connected(); }, 10.0));
    CHECK(eventually([&] { return downs == 1; }));
    CHECK_THROWS_AS(ch.get<double>(0.2), CaError);

    lb.start_server();  // a new server object on the same port
    serve(2.0);
    ch.wait_connected(60.0);  // libca backs off its searches: roughly twice the outage
    CHECK(eventually([&] { return ups == 2; }));
    CHECK(ch.get<double>() == 2.0);
    // libca re-installs the subscription on the new circuit.
    REQUIRE(eventually([&] { return got.last().value == 2.0; }));
}
