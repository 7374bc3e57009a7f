// Suite "ca": the CA client against the project's CA server on loopback, in one process: get
// round trip, monitor updates per second, put-callback round trip, and the get of a 2048x2048
// uint16 frame with its ratio to a memcpy of the same bytes (the baseline, measured in this run).
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include "bench/bench.h"
#include "epics/client.h"
#include "epics/server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace alignd::bench {

namespace {

// A loopback port free for TCP and UDP a moment ago.
std::uint16_t free_loopback_port() {
    for (int attempt = 0; attempt < 100; ++attempt) {
        const int t = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        std::uint16_t p = 0;
        if (::bind(t, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
            ::getsockname(t, reinterpret_cast<sockaddr*>(&a), &len) == 0)
            p = ntohs(a.sin_port);
        ::close(t);
        if (p == 0) continue;
        const int u = ::socket(AF_INET, SOCK_DGRAM, 0);
        a.sin_port = htons(p);
        const bool ok = ::bind(u, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
        ::close(u);
        if (ok) return p;
    }
    throw Error("bench ca: no free loopback port");
}

}  // namespace

void bench_ca(const Args& args) {
    using namespace alignd::epics;
    const std::uint16_t port = free_loopback_port();
    Server server(ServerConfig::from_env()
                      .port(port)
                      .interface("127.0.0.1")
                      .beacon_addresses({"127.0.0.1:" + std::to_string(free_loopback_port())}));
    SharedPV scalar(NativeType::Double, 1, 1.0);
    server.add("BENCH:scalar", scalar);
    SharedPV completes(NativeType::Double, 1, 0.0);
    completes.on_put([completes](alignd::epics::PutOperation op) mutable {
        completes.post(op.value());
        op.complete();
    });
    server.add("BENCH:put", completes);
    const int w = 2048, h = 2048;
    std::vector<std::uint16_t> pixels(static_cast<std::size_t>(w) * h);
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint16_t>(i * 40503u);
    server.add("BENCH:image1:ArrayData", SharedPV(NativeType::Short, pixels.size(), pixels));

    Context ctx(Config::from_env()
                    .with_addr_list("127.0.0.1:" + std::to_string(port))
                    .with_auto_addr_list(false)
                    .with_io_timeout(30));
    Channel ch(ctx, "BENCH:scalar"), put(ctx, "BENCH:put"), image(ctx, "BENCH:image1:ArrayData");
    ch.wait_connected(10);
    put.wait_connected(10);
    image.wait_connected(10);

    // Get round trip of one double (DBR_TIME_DOUBLE).
    {
        const int n = args.quick ? 200 : 2000;
        double sink = 0;
        for (int i = 0; i < 20; ++i) sink += ch.get<double>();
        const auto t0 = Clock::now();
        for (int i = 0; i < n; ++i) sink += ch.get<double>();
        const double s = seconds_since(t0);
        JsonLine("ca", "get_roundtrip_double")
            .add("gets", n)
            .add("mean_us", s / n * 1e6)
            .add("per_second", n / s)
            .add("value_ok", sink == 1.0 * (n + 20))
            .print();
    }
    // Put-callback round trip: WRITE_NOTIFY completed at once by the server's handler.
    {
        const int n = args.quick ? 200 : 2000;
        for (int i = 0; i < 20; ++i) put.put_wait(static_cast<double>(i));
        const auto t0 = Clock::now();
        for (int i = 0; i < n; ++i) put.put_wait(static_cast<double>(i));
        const double s = seconds_since(t0);
        JsonLine("ca", "put_callback_roundtrip")
            .add("puts", n)
            .add("mean_us", s / n * 1e6)
            .add("per_second", n / s)
            .add("last_ok", put.get<double>() == n - 1)
            .print();
    }
    // Monitor updates per second, two ways: ping-pong (post, wait until that value arrived:
    // every update is delivered, the rate is bounded by the round trip) and burst (post without
    // pause for a while: the server coalesces what the client cannot take; count what arrives).
    {
        std::mutex m;
        std::condition_variable cv;
        long received = 0;
        double last = 0;
        Subscription sub = ch.subscribe<double>([&](const Timed<double>& v) {
            {
                std::lock_guard lk(m);
                ++received;
                last = v.value;
            }
            cv.notify_all();
        });
        auto wait_for = [&](double value) {
            std::unique_lock lk(m);
            return cv.wait_for(lk, std::chrono::seconds(10), [&] { return last == value; });
        };
        wait_for(1.0);
        const int n = args.quick ? 500 : 5000;
        bool all = true;
        const auto t0 = Clock::now();
        for (int i = 0; i < n; ++i) {
            const double v = 10.0 + i;
            scalar.post(v);
            all = wait_for(v) && all;
        }
        const double s = seconds_since(t0);
        JsonLine("ca", "monitor_pingpong")
            .add("updates", n)
            .add("updates_per_second", n / s)
            .add("mean_latency_us", s / n * 1e6)
            .add("all_delivered", all)
            .print();

        const double duration = args.quick ? 0.5 : 2.0;
        long before;
        {
            std::lock_guard lk(m);
            before = received;
        }
        long posts = 0;
        const auto t1 = Clock::now();
        while (seconds_since(t1) < duration) scalar.post(static_cast<double>(1000000 + ++posts));
        const bool arrived = wait_for(static_cast<double>(1000000 + posts));
        const double s1 = seconds_since(t1);
        std::lock_guard lk(m);
        JsonLine("ca", "monitor_burst")
            .add("posted", static_cast<std::int64_t>(posts))
            .add("received", static_cast<std::int64_t>(received - before))
            .add("seconds", s1)
            .add("updates_per_second", (received - before) / s1)
            .add("posts_per_second", posts / s1)
            .add("last_value_arrived", arrived)
            .print();
    }
    // A 2048x2048 uint16 frame (8 MiB): get time against a memcpy of the same bytes.
    {
        const int reps = args.quick ? 5 : 15;
        std::vector<std::uint16_t> got;
        const double t_get = median_seconds([&] { got = image.get<std::vector<std::uint16_t>>(30); }, reps);
        std::vector<std::uint16_t> dst(pixels.size());
        const double t_copy = median_seconds(
            [&] { std::memcpy(dst.data(), pixels.data(), pixels.size() * sizeof(std::uint16_t)); }, reps);
        const double bytes = static_cast<double>(pixels.size() * sizeof(std::uint16_t));
        JsonLine("ca", "get_frame_2048x2048_u16")
            .add("bytes", static_cast<std::int64_t>(bytes))
            .add("get_ms", t_get * 1e3)
            .add("get_MBps", bytes / t_get / 1e6)
            .add("memcpy_ms", t_copy * 1e3)
            .add("ratio_get_to_memcpy", t_get / t_copy)
            .add("frame_ok", got == pixels)
            .print();
    }
}

}  // namespace alignd::bench
