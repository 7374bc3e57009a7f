// The server's C++ API: values, posting rules, ports and beacons.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "epics/server.h"
#include "epics/server/wire.h"
#include "tests/epics/server/raw_client.h"
#include "tests/support/net.h"

using namespace alignd;
using epics::NativeType;
using epics::SharedPV;
using epics::Value;
namespace wire = epics::server::wire;

namespace {

// A UDP socket on 127.0.0.1:port owned by the test.
struct UdpListener {
    int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    explicit UdpListener(std::uint16_t port) {
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(port);
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    }
    ~UdpListener() { ::close(fd); }
    std::vector<std::uint8_t> receive(int timeout_ms) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, timeout_ms) <= 0) return {};
        std::vector<std::uint8_t> b(2048);
        const ssize_t n = ::recv(fd, b.data(), b.size(), 0);
        b.resize(n > 0 ? std::size_t(n) : 0);
        return b;
    }
};

}  // namespace

TEST_CASE("Values share their array storage and convert their elements") {
    std::vector<std::uint16_t> frame(1000, 7);
    const std::uint16_t* data = frame.data();
    const Value v(std::move(frame));
    const Value copy = v;
    CHECK(copy.elements<std::uint16_t>().data() == data);  // moved in once, never copied
    CHECK(copy.count() == 1000);
    CHECK(copy.as_double(999) == 7.0);
    CHECK(copy.elements<double>().empty());
    CHECK(Value(2.5).as_string() == "2.5");
    CHECK(Value("12.5").as_double() == 12.5);
    CHECK(Value(std::int32_t{-3}).as_int() == -3);
    CHECK(Value(std::vector<std::string>{"a", "b"}).as_string(1) == "b");
}

TEST_CASE("Posting converts to the native type and refuses values that do not fit") {
    SharedPV wave(NativeType::Long, 4, std::vector<std::int32_t>{1, 2});
    CHECK(wave.value().count() == 2);
    wave.post(std::vector<double>{1.9, -2.9, 3.0});
    CHECK(wave.value().kind() == Value::Kind::Int32Array);
    CHECK(wave.value().as_int(0) == 1);
    CHECK(wave.value().as_int(1) == -2);
    CHECK_THROWS_AS(wave.post(std::vector<double>(5)), epics::ServerError);
    epics::Metadata m;
    m.enum_strings = {"Done", "Moving"};
    SharedPV e(NativeType::Enum, 1, std::int32_t{0}, m);
    e.post("Moving");
    CHECK(e.value().as_int() == 1);
    CHECK_THROWS_AS(e.post("Nonsense"), epics::ServerError);
    SharedPV d(NativeType::Double, 1, 0.0);
    d.post(std::int32_t{3}, {3, epics::Severity::Major});
    CHECK(d.value().as_double() == 3.0);
    CHECK(d.alarm().severity == epics::Severity::Major);
    CHECK_THROWS_AS(SharedPV(NativeType::Double, 0, 0.0), epics::ServerError);
}

TEST_CASE("Adding a name twice is an error and NAME.VAL is the same name") {
    epics::Server server(
        epics::ServerConfig().port(test::free_port()).interface("127.0.0.1").beacon_addresses({}));
    server.add("A:B", SharedPV(NativeType::Double, 1, 0.0));
    CHECK_THROWS_AS(server.add("A:B.VAL", SharedPV(NativeType::Double, 1, 0.0)), epics::ServerError);
    CHECK_THROWS_AS(server.add("", SharedPV(NativeType::Double, 1, 0.0)), epics::ServerError);
}

TEST_CASE("Beacons announce the TCP port to the configured address") {
    const std::uint16_t beacon_port = test::free_port();
    UdpListener repeater(beacon_port);
    epics::Server server(epics::ServerConfig()
                             .port(test::free_port())
                             .interface("127.0.0.1")
                             .beacon_addresses({"127.0.0.1:" + std::to_string(beacon_port)}));
    auto b = repeater.receive(5000);
    REQUIRE(b.size() == 16);
    CHECK(wire::get16(b.data()) == wire::cmd::RSRV_IS_UP);
    CHECK(wire::get16(b.data() + 4) == 13);
    CHECK(wire::get16(b.data() + 6) == server.tcp_port());
    const auto first = wire::get32(b.data() + 8);
    b = repeater.receive(5000);
    REQUIRE(b.size() == 16);
    CHECK(wire::get32(b.data() + 8) == first + 1);  // the beacon counter
}

TEST_CASE("Two servers run side by side and a taken TCP port falls back to a free one") {
    const std::uint16_t p = test::free_port();
    // Another server's TCP listener on p.
    const int other = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(p);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(other, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    REQUIRE(::listen(other, 4) == 0);
    epics::Server s1(epics::ServerConfig().port(p).interface("127.0.0.1").beacon_addresses({}));
    CHECK(s1.udp_port() == p);
    CHECK(s1.tcp_port() != p);
    epics::Server s2(epics::ServerConfig().port(0).interface("127.0.0.1").beacon_addresses({}));
    CHECK(s2.udp_port() == s2.tcp_port());
    s1.add("ONE", SharedPV(NativeType::Double, 1, 1.0));
    s2.add("TWO", SharedPV(NativeType::Double, 1, 2.0));
    const auto r1 = test::udp_search(s1.udp_port(), "ONE", 1);
    REQUIRE(r1.size() == 2);
    CHECK(r1[1].h.data_type == s1.tcp_port());  // clients connect to the port the reply names
    CHECK(test::udp_search(s1.udp_port(), "TWO", 2, std::chrono::milliseconds(300)).empty());
    CHECK(test::udp_search(s2.udp_port(), "TWO", 3).size() == 2);
    test::RawClient c1(s1.tcp_port()), c2(s2.tcp_port());
    c1.handshake();
    c2.handshake();
    CHECK(c1.create("ONE", 1).type == 6);
    CHECK(c2.create("TWO", 1).type == 6);
    ::close(other);
}
