// The server's replies checked byte by byte with a hand-written client (facts C.2-C.4).
#include <catch2/catch.hpp>

#include <cstring>
#include <thread>

#include "epics/server/wire.h"
#include "tests/epics/server/raw_client.h"
#include "tests/epics/server/test_pvs.h"

using namespace alignd;
namespace wire = epics::server::wire;
using test::RawClient;

namespace {

double be_double(const std::uint8_t* p) {
    std::uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u = (u << 8) | p[i];
    double d;
    std::memcpy(&d, &u, 8);
    return d;
}

std::vector<std::uint8_t> double_payload(double d) {
    std::uint64_t u;
    std::memcpy(&u, &d, 8);
    std::vector<std::uint8_t> p(8);
    for (int i = 0; i < 8; ++i) p[i] = std::uint8_t(u >> (56 - 8 * i));
    return p;
}

std::vector<std::uint8_t> event_payload(std::uint16_t mask) {
    std::vector<std::uint8_t> p(16, 0);
    wire::put16(p.data() + 12, mask);
    return p;
}

constexpr std::uint16_t DBR_STRING = 0, DBR_DOUBLE = 6, DBR_TIME_DOUBLE = 20, DBR_CTRL_DOUBLE = 34,
                        DBR_GR_ENUM = 24, DBR_TIME_STRING = 14, DBR_CLASS_NAME = 38, DBR_SHORT = 1;

}  // namespace

TEST_CASE("A UDP search is answered with the TCP port and unknown names get no reply") {
    test::TestPVs pvs;
    auto replies = test::udp_search(pvs.server->udp_port(), "T:DOUBLE", 1234);
    REQUIRE(replies.size() == 2);
    CHECK(replies[0].h.command == wire::cmd::VERSION);
    CHECK(replies[0].h.p1 == 77);  // the request's sequence number
    CHECK(replies[1].h.command == wire::cmd::SEARCH);
    CHECK(replies[1].h.data_type == pvs.server->tcp_port());
    CHECK(replies[1].h.p1 == 0xFFFFFFFFu);
    CHECK(replies[1].h.p2 == 1234);
    REQUIRE(replies[1].payload.size() == 8);
    CHECK(wire::get16(replies[1].payload.data()) == 13);
    CHECK(test::udp_search(pvs.server->udp_port(), "NO:SUCH:PV", 5, std::chrono::milliseconds(300)).empty());
    CHECK(test::udp_search(pvs.server->udp_port(), "T:DOUBLE.VAL", 6).size() == 2);
}

TEST_CASE("Create channel sends access rights then the native type and count, and clear channel echoes") {
    test::TestPVs pvs;
    RawClient c(pvs.server->tcp_port());
    c.handshake();
    const auto d = c.create("T:DOUBLE", 11);
    CHECK(d.rights == 3);
    CHECK(d.type == 6);
    CHECK(d.count == 1);
    const auto img = c.create("T:IMAGE", 12);
    CHECK(img.type == 1);
    CHECK(img.count == test::TestPVs::kImageElements);  // needs the extended header
    const auto ro = c.create("T:RO", 13);
    CHECK(ro.rights == 1);
    c.send(wire::cmd::CREATE_CHAN, 0, 0, 14, 13, test::name_payload("NO:SUCH:PV"));
    const auto fail = c.expect(wire::cmd::CREATE_CH_FAIL);
    CHECK(fail.h.p1 == 14);
    c.send(wire::cmd::CLEAR_CHANNEL, 0, 0, d.sid, 11);
    const auto cleared = c.expect(wire::cmd::CLEAR_CHANNEL);
    CHECK(cleared.h.p1 == d.sid);
    CHECK(cleared.h.p2 == 11);
    c.send(wire::cmd::READ_NOTIFY, DBR_DOUBLE, 1, d.sid, 99);  // the SID is gone now
    const auto err = c.expect(wire::cmd::ERROR);
    CHECK(err.h.p2 == wire::eca::BADCHID);
    c.send(wire::cmd::ECHO, 0, 0, 0, 0);
    CHECK(c.expect(wire::cmd::ECHO).h.command == wire::cmd::ECHO);
}

TEST_CASE("Read-notify replies carry the status in p1 and the DBR layouts libca expects") {
    test::TestPVs pvs;
    RawClient c(pvs.server->tcp_port());
    c.handshake();
    const auto d = c.create("T:DOUBLE.VAL", 1);
    c.send(wire::cmd::READ_NOTIFY, DBR_CTRL_DOUBLE, 1, d.sid, 500);
    auto r = c.expect(wire::cmd::READ_NOTIFY);
    CHECK(r.h.p1 == wire::eca::NORMAL);
    CHECK(r.h.p2 == 500);
    REQUIRE(r.payload.size() == 88);
    CHECK(wire::get16(r.payload.data() + 4) == 3);  // precision
    CHECK(std::string(reinterpret_cast<const char*>(r.payload.data() + 8)) == "mm");
    CHECK(be_double(r.payload.data() + 16) == 10);  // upper display
    CHECK(be_double(r.payload.data() + 32) == 9);   // upper alarm
    CHECK(be_double(r.payload.data() + 40) == 8);   // upper warning
    CHECK(be_double(r.payload.data() + 72) == -5);  // lower control
    CHECK(be_double(r.payload.data() + 80) == Approx(3.14159));

    c.send(wire::cmd::READ_NOTIFY, DBR_TIME_STRING, 1, d.sid, 501);
    r = c.expect(wire::cmd::READ_NOTIFY);
    REQUIRE(r.payload.size() == 56);
    CHECK(wire::get32(r.payload.data() + 4) > 1000000000u);  // EPICS epoch seconds
    CHECK(std::string(reinterpret_cast<const char*>(r.payload.data() + 12)) == "3.142");

    c.send(wire::cmd::READ_NOTIFY, DBR_CLASS_NAME, 1, d.sid, 502);
    r = c.expect(wire::cmd::READ_NOTIFY);
    CHECK(std::string(reinterpret_cast<const char*>(r.payload.data())) == "ai");

    const auto e = c.create("T:ENUM", 2);
    c.send(wire::cmd::READ_NOTIFY, DBR_GR_ENUM, 1, e.sid, 503);
    r = c.expect(wire::cmd::READ_NOTIFY);
    REQUIRE(r.payload.size() == 424);
    CHECK(wire::get16(r.payload.data() + 4) == 3);
    CHECK(std::string(reinterpret_cast<const char*>(r.payload.data() + 6 + 26 * 2)) == "Auto");
    CHECK(wire::get16(r.payload.data() + 422) == 1);

    // Dynamic array size: count 0 gets the current count; a larger count is zero-filled.
    const auto w = c.create("T:WAVE:DOUBLE", 3);
    CHECK(w.count == 10);
    c.send(wire::cmd::READ_NOTIFY, DBR_DOUBLE, 0, w.sid, 504);
    r = c.expect(wire::cmd::READ_NOTIFY);
    CHECK(r.h.count == 5);
    CHECK(r.payload.size() == 40);
    CHECK(be_double(r.payload.data() + 8) == 1.5);
    c.send(wire::cmd::READ_NOTIFY, DBR_DOUBLE, 8, w.sid, 505);
    r = c.expect(wire::cmd::READ_NOTIFY);
    CHECK(r.h.count == 8);
    CHECK(be_double(r.payload.data() + 56) == 0.0);
    c.send(wire::cmd::READ_NOTIFY, DBR_DOUBLE, 11, w.sid, 506);  // more than the PV has
    r = c.expect(wire::cmd::READ_NOTIFY);
    CHECK(r.h.p1 == wire::eca::BADCOUNT);
    c.send(wire::cmd::READ_NOTIFY, 39, 1, w.sid, 507);  // no such DBR type
    r = c.expect(wire::cmd::READ_NOTIFY);
    CHECK(r.h.p1 == wire::eca::BADTYPE);
}

TEST_CASE("A number written as a string is converted and read back as a string") {
    test::TestPVs pvs;
    RawClient c(pvs.server->tcp_port());
    c.handshake();
    const auto d = c.create("T:DOUBLE", 1);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_STRING, 1, d.sid, 7, test::name_payload("-2.5"));
    auto r = c.expect(wire::cmd::WRITE_NOTIFY);
    CHECK(r.h.p1 == wire::eca::NORMAL);
    CHECK(r.h.p2 == 7);
    CHECK(pvs["T:DOUBLE"].value().as_double() == -2.5);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_STRING, 1, d.sid, 8, test::name_payload("not a number"));
    CHECK(c.expect(wire::cmd::WRITE_NOTIFY).h.p1 == wire::eca::PUTFAIL);
    c.send(wire::cmd::READ_NOTIFY, DBR_STRING, 1, d.sid, 9);
    r = c.expect(wire::cmd::READ_NOTIFY);
    CHECK(std::string(reinterpret_cast<const char*>(r.payload.data())) == "-2.500");

    const auto e = c.create("T:ENUM", 2);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_STRING, 1, e.sid, 10, test::name_payload("Off"));
    CHECK(c.expect(wire::cmd::WRITE_NOTIFY).h.p1 == wire::eca::NORMAL);
    CHECK(pvs["T:ENUM"].value().as_int() == 0);
    const auto s = c.create("T:STRING", 3);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_DOUBLE, 1, s.sid, 11, double_payload(42));
    CHECK(c.expect(wire::cmd::WRITE_NOTIFY).h.p1 == wire::eca::NORMAL);
    CHECK(pvs["T:STRING"].value().as_string() == "42");
}

TEST_CASE("Writes to a read-only PV or from a host not on the list are refused with ECA_NOWTACCESS") {
    test::TestPVs pvs;
    RawClient c(pvs.server->tcp_port());
    c.handshake("some-other-host");
    const auto ro = c.create("T:RO", 1);
    CHECK(ro.rights == 1);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_DOUBLE, 1, ro.sid, 21, double_payload(5));
    auto r = c.expect(wire::cmd::WRITE_NOTIFY);
    CHECK(r.h.p1 == wire::eca::NOWTACCESS);
    CHECK(r.h.p2 == 21);
    c.send(wire::cmd::WRITE, DBR_DOUBLE, 1, ro.sid, 1, double_payload(5));
    r = c.expect(wire::cmd::ERROR);
    CHECK(r.h.p1 == 1);  // the channel's CID
    CHECK(r.h.p2 == wire::eca::NOWTACCESS);
    REQUIRE(r.payload.size() > 16);
    CHECK(wire::get16(r.payload.data()) == wire::cmd::WRITE);  // the offending request's header
    CHECK(pvs["T:RO"].value().as_double() == 1.0);

    const auto h = c.create("T:HOSTONLY", 2);
    CHECK(h.rights == 1);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_DOUBLE, 1, h.sid, 22, double_payload(5));
    CHECK(c.expect(wire::cmd::WRITE_NOTIFY).h.p1 == wire::eca::NOWTACCESS);
    CHECK(pvs["T:HOSTONLY"].value().as_double() == 2.0);

    // From the listed host (names compare case-insensitively) the same write is accepted.
    RawClient ok(pvs.server->tcp_port());
    ok.handshake("NO-SUCH-HOST.invalid");
    const auto h2 = ok.create("T:HOSTONLY", 1);
    CHECK(h2.rights == 3);
    ok.send(wire::cmd::WRITE_NOTIFY, DBR_DOUBLE, 1, h2.sid, 23, double_payload(5));
    CHECK(ok.expect(wire::cmd::WRITE_NOTIFY).h.p1 == wire::eca::NORMAL);
    CHECK(pvs["T:HOSTONLY"].value().as_double() == 5.0);

    // Changing the rules tells connected clients their new rights.
    epics::Access open;
    pvs["T:RO"].set_access(open);
    r = c.expect(wire::cmd::ACCESS_RIGHTS);
    CHECK(r.h.p1 == 1);
    CHECK(r.h.p2 == 3);
}

TEST_CASE("A put-callback completes only when the handler completes it, possibly later") {
    test::TestPVs pvs;
    epics::SharedPV motor(epics::NativeType::Double, 1, 0.0);
    std::mutex mu;
    std::vector<epics::PutOperation> held;
    motor.on_put([&](epics::PutOperation op) {
        std::lock_guard lock(mu);
        held.push_back(op);
    });
    pvs.server->add("T:MOTOR", motor);
    RawClient c(pvs.server->tcp_port());
    c.handshake();
    const auto m = c.create("T:MOTOR", 1);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_DOUBLE, 1, m.sid, 31, double_payload(7.5));
    CHECK_FALSE(c.recv(std::chrono::milliseconds(200)));  // nothing until the move ends
    epics::PutOperation op = [&] {
        for (;;) {
            std::lock_guard lock(mu);
            if (!held.empty()) return held.front();
        }
    }();
    CHECK(op.value().as_double() == 7.5);
    CHECK(op.host() == "testhost");
    CHECK(op.user() == "tester");
    CHECK(op.wants_completion());
    std::thread([&] {
        motor.post(op.value());
        op.complete();
        op.complete();  // a second completion does nothing
    }).join();
    auto r = c.expect(wire::cmd::WRITE_NOTIFY);
    CHECK(r.h.p1 == wire::eca::NORMAL);
    CHECK(r.h.p2 == 31);
    CHECK(motor.value().as_double() == 7.5);

    // A put whose operation is dropped unfinished fails with ECA_PUTFAIL; a rejection carries its code.
    {
        std::lock_guard lock(mu);
        held.clear();
    }
    c.send(wire::cmd::WRITE_NOTIFY, DBR_DOUBLE, 1, m.sid, 32, double_payload(1));
    for (;;) {
        std::lock_guard lock(mu);
        if (!held.empty()) {
            held.clear();
            break;
        }
    }
    CHECK(c.expect(wire::cmd::WRITE_NOTIFY).h.p1 == wire::eca::PUTFAIL);
    const auto rej = c.create("T:REJECT", 2);
    c.send(wire::cmd::WRITE_NOTIFY, DBR_DOUBLE, 1, rej.sid, 33, double_payload(1));
    CHECK(c.expect(wire::cmd::WRITE_NOTIFY).h.p1 == wire::eca::PUTFAIL);
}

TEST_CASE("Subscriptions get the current value at once then every post and flow control coalesces") {
    test::TestPVs pvs;
    RawClient c(pvs.server->tcp_port());
    c.handshake();
    const auto d = c.create("T:DOUBLE", 1);
    c.send(wire::cmd::EVENT_ADD, DBR_TIME_DOUBLE, 1, d.sid, 41, event_payload(5));
    auto u = c.expect(wire::cmd::EVENT_ADD);
    CHECK(u.h.p1 == wire::eca::NORMAL);
    CHECK(u.h.p2 == 41);
    REQUIRE(u.payload.size() == 24);
    CHECK(be_double(u.payload.data() + 16) == Approx(3.14159));
    pvs["T:DOUBLE"].post(1.0);
    u = c.expect(wire::cmd::EVENT_ADD);
    CHECK(be_double(u.payload.data() + 16) == 1.0);
    pvs["T:DOUBLE"].post(2.0, {4, epics::Severity::Minor});
    u = c.expect(wire::cmd::EVENT_ADD);
    CHECK(wire::get16(u.payload.data()) == 4);
    CHECK(wire::get16(u.payload.data() + 2) == 1);

    // A subscription for DBE_PROPERTY only sees metadata changes.
    c.send(wire::cmd::EVENT_ADD, DBR_CTRL_DOUBLE, 1, d.sid, 42, event_payload(8));
    u = c.expect(wire::cmd::EVENT_ADD);
    CHECK(u.h.p2 == 42);
    auto meta = pvs["T:DOUBLE"].metadata();
    meta.units = "um";
    pvs["T:DOUBLE"].set_metadata(meta);
    u = c.expect(wire::cmd::EVENT_ADD);
    CHECK(u.h.p2 == 42);
    CHECK(std::string(reinterpret_cast<const char*>(u.payload.data() + 8)) == "um");

    // EVENTS_OFF: posts are held back; EVENTS_ON delivers only the newest value.
    c.send(wire::cmd::EVENTS_OFF, 0, 0, 0, 0);
    c.send(wire::cmd::ECHO, 0, 0, 0, 0);
    c.expect(wire::cmd::ECHO);
    for (int i = 0; i < 100; ++i) pvs["T:DOUBLE"].post(100.0 + i);
    c.send(wire::cmd::ECHO, 0, 0, 0, 0);
    CHECK(c.recv()->h.command == wire::cmd::ECHO);  // no update before it
    c.send(wire::cmd::EVENTS_ON, 0, 0, 0, 0);
    u = c.expect(wire::cmd::EVENT_ADD);
    CHECK(u.h.p2 == 41);
    CHECK(be_double(u.payload.data() + 16) == 199.0);
    c.send(wire::cmd::ECHO, 0, 0, 0, 0);
    CHECK(c.recv()->h.command == wire::cmd::ECHO);  // exactly one update

    // Cancel: the confirmation is an EVENT_ADD without payload; no updates afterwards.
    c.send(wire::cmd::EVENT_CANCEL, DBR_TIME_DOUBLE, 1, d.sid, 41);
    u = c.expect(wire::cmd::EVENT_ADD);
    CHECK(u.h.p2 == 41);
    CHECK(u.payload.empty());
    pvs["T:DOUBLE"].post(5.0);
    c.send(wire::cmd::ECHO, 0, 0, 0, 0);
    CHECK(c.recv()->h.command == wire::cmd::ECHO);
    c.send(wire::cmd::EVENT_CANCEL, DBR_TIME_DOUBLE, 1, d.sid, 41);
    CHECK(c.expect(wire::cmd::ERROR).h.p2 == wire::eca::BADMONID);
}

TEST_CASE("A 4096x4096 uint16 frame of 32 MiB goes out and comes in with extended headers") {
    test::TestPVs pvs;
    constexpr std::size_t n = 4096 * 4096;
    std::vector<std::uint16_t> frame(n);
    for (std::size_t i = 0; i < n; ++i) frame[i] = static_cast<std::uint16_t>(i ^ (i >> 12));
    epics::SharedPV cam(epics::NativeType::Short, n, std::move(frame));
    pvs.server->add("T:FRAME", cam);
    RawClient c(pvs.server->tcp_port());
    c.handshake();
    const auto f = c.create("T:FRAME", 1);
    CHECK(f.count == n);
    c.send(wire::cmd::READ_NOTIFY, DBR_SHORT, 0, f.sid, 51);
    auto r = c.expect(wire::cmd::READ_NOTIFY, std::chrono::seconds(30));
    CHECK(r.h.extended);
    CHECK(r.h.count == n);
    REQUIRE(r.payload.size() == 2 * n);
    bool same = true;
    for (std::size_t i = 0; i < n && same; i += 997)
        same = wire::get16(r.payload.data() + 2 * i) == static_cast<std::uint16_t>(i ^ (i >> 12));
    CHECK(same);

    // A client writes a whole frame back (extended header in the request).
    std::vector<std::uint8_t> payload(2 * n);
    for (std::size_t i = 0; i < n; ++i)
        wire::put16(payload.data() + 2 * i, static_cast<std::uint16_t>(i & 0xFFFF));
    c.send(wire::cmd::WRITE_NOTIFY, DBR_SHORT, n, f.sid, 52, payload);
    r = c.expect(wire::cmd::WRITE_NOTIFY, std::chrono::seconds(30));
    CHECK(r.h.p1 == wire::eca::NORMAL);
    const auto v = cam.value();
    REQUIRE(v.count() == n);
    CHECK(static_cast<std::uint16_t>(v.elements<std::int16_t>()[n - 1]) == ((n - 1) & 0xFFFF));
}

TEST_CASE("A malformed message closes that circuit only") {
    test::TestPVs pvs;
    RawClient good(pvs.server->tcp_port());
    good.handshake();
    const auto d = good.create("T:DOUBLE", 1);
    RawClient bad(pvs.server->tcp_port());
    bad.handshake();
    std::vector<std::uint8_t> msg(16 + 5, 0);
    wire::write_header16(msg.data(), wire::cmd::CREATE_CHAN, 5, 0, 0, 1, 13);  // not a multiple of 8
    bad.send_raw(msg);
    CHECK(bad.closed_by_server());
    RawClient unknown(pvs.server->tcp_port());
    unknown.handshake();
    unknown.send(999, 0, 0, 0, 0);
    CHECK(unknown.expect(wire::cmd::ERROR).h.p2 == wire::eca::INTERNAL);
    CHECK(unknown.closed_by_server());
    good.send(wire::cmd::READ_NOTIFY, DBR_DOUBLE, 1, d.sid, 2);
    CHECK(be_double(good.expect(wire::cmd::READ_NOTIFY).payload.data()) == Approx(3.14159));
    CHECK(pvs.server->stats().circuits_dropped == 2);
}

TEST_CASE("A client that stops reading is dropped past the queue limit while others are served") {
    test::TestPVs pvs(epics::ServerConfig().max_send_queue_bytes(16u << 20));
    RawClient stuck(pvs.server->tcp_port());
    stuck.handshake();
    const auto img = stuck.create("T:IMAGE", 1);
    // Ask for the 4 MiB image many times and never read the replies.
    for (int i = 0; i < 40; ++i) stuck.send(wire::cmd::READ_NOTIFY, DBR_SHORT, 0, img.sid, 100 + i);
    RawClient other(pvs.server->tcp_port());
    other.handshake();
    const auto d = other.create("T:DOUBLE", 1);
    other.send(wire::cmd::EVENT_ADD, DBR_DOUBLE, 1, d.sid, 9, event_payload(1));
    other.expect(wire::cmd::EVENT_ADD);
    for (int i = 0; i < 50; ++i) {
        pvs["T:DOUBLE"].post(double(i));
        CHECK(be_double(other.expect(wire::cmd::EVENT_ADD).payload.data()) == double(i));
    }
    for (int i = 0; i < 100 && pvs.server->stats().circuits_dropped == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    CHECK(pvs.server->stats().circuits_dropped == 1);
    CHECK(pvs.server->stats().circuits == 1);
}

TEST_CASE("Removing a PV sends CA_PROTO_SERVER_DISCONN to its clients") {
    test::TestPVs pvs;
    RawClient c(pvs.server->tcp_port());
    c.handshake();
    c.create("T:DOUBLE", 1);
    c.create("T:LONG", 2);
    pvs.server->remove("T:LONG.VAL");
    auto m = c.expect(wire::cmd::SERVER_DISCONN);
    CHECK(m.h.p1 == 2);
    CHECK(test::udp_search(pvs.server->udp_port(), "T:LONG", 5, std::chrono::milliseconds(300)).empty());
}

TEST_CASE("Many clients at once each get their own monitor updates") {
    test::TestPVs pvs;
    std::vector<std::unique_ptr<RawClient>> clients;
    std::vector<std::uint32_t> sids;
    for (int i = 0; i < 40; ++i) {
        clients.push_back(std::make_unique<RawClient>(pvs.server->tcp_port()));
        clients.back()->handshake("host" + std::to_string(i));
        sids.push_back(clients.back()->create("T:LONG", 1).sid);
        clients.back()->send(wire::cmd::EVENT_ADD, 5, 1, sids.back(), 3, event_payload(1));
        clients.back()->expect(wire::cmd::EVENT_ADD);
    }
    CHECK(pvs.server->stats().circuits == 40);
    pvs["T:LONG"].post(std::int32_t{1234});
    for (auto& c : clients) CHECK(wire::get32(c->expect(wire::cmd::EVENT_ADD).payload.data()) == 1234u);
}

TEST_CASE("A subscriber that stops reading is dropped after the send timeout and never delays others") {
    test::TestPVs pvs(epics::ServerConfig().send_timeout(std::chrono::milliseconds(300)));
    RawClient stuck(pvs.server->tcp_port());
    stuck.handshake();
    const auto img = stuck.create("T:IMAGE", 1);
    stuck.send(wire::cmd::EVENT_ADD, DBR_SHORT, 0, img.sid, 7,
               event_payload(1));  // 4 MiB updates, never read
    RawClient other(pvs.server->tcp_port());
    other.handshake();
    const auto d = other.create("T:DOUBLE", 1);
    other.send(wire::cmd::EVENT_ADD, DBR_DOUBLE, 1, d.sid, 9, event_payload(1));
    other.expect(wire::cmd::EVENT_ADD);
    std::vector<std::uint16_t> frame(test::TestPVs::kImageElements, 1);
    for (int i = 0; i < 20; ++i) {
        pvs["T:IMAGE"].post(epics::Value(frame));
        pvs["T:DOUBLE"].post(double(i));
        CHECK(be_double(other.expect(wire::cmd::EVENT_ADD).payload.data()) == double(i));
    }
    for (int i = 0; i < 200 && pvs.server->stats().circuits_dropped == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    CHECK(pvs.server->stats().circuits_dropped == 1);
    CHECK(stuck.closed_by_server());
    other.send(wire::cmd::READ_NOTIFY, DBR_DOUBLE, 1, d.sid, 3);
    CHECK(be_double(other.expect(wire::cmd::READ_NOTIFY).payload.data()) == 19.0);
}
