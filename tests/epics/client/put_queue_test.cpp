// Put-callbacks on one channel run one at a time: the server holds a second WRITE_NOTIFY until
// the first completes, as rsrv does, and completes them in order.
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

struct Held {
    std::mutex m;
    std::vector<PutOperation> ops;
    std::size_t size() {
        std::lock_guard lk(m);
        return ops.size();
    }
    PutOperation at(std::size_t i) {
        std::lock_guard lk(m);
        return ops.at(i);
    }
};

}  // namespace

TEST_CASE("A second put-callback on a channel waits until the first completes, then runs") {
    Loopback lb;
    SharedPV pv(NativeType::Double, 1, 0.0);
    Held held;
    pv.on_put([&](PutOperation op) {
        std::lock_guard lk(held.m);
        held.ops.push_back(op);
    });
    lb.server->add("Q:motor", pv);
    Channel ch(lb.ctx, "Q:motor");
    ch.wait_connected(5.0);

    PutCompletion first = ch.put_callback(1.0);
    PutCompletion second = ch.put_callback(2.0);
    REQUIRE(eventually([&] { return held.size() == 1; }));
    // The "motor" is moving to 1.0: the second move is not handed to it yet.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    CHECK(held.size() == 1);
    CHECK(held.at(0).value().as_double() == 1.0);
    CHECK_FALSE(first.done());
    CHECK_FALSE(second.done());

    pv.post(1.0);
    held.at(0).complete();
    CHECK(first.wait(5.0));
    REQUIRE(eventually([&] { return held.size() == 2; }));
    CHECK(held.at(1).value().as_double() == 2.0);
    CHECK_FALSE(second.done());

    pv.post(2.0);
    held.at(1).complete();
    CHECK(second.wait(5.0));
    CHECK(ch.get<double>() == 2.0);
}

TEST_CASE("Queued put-callbacks complete in order and a rejected one lets the next run") {
    Loopback lb;
    SharedPV pv(NativeType::Double, 1, 0.0);
    Held held;
    pv.on_put([&](PutOperation op) {
        std::lock_guard lk(held.m);
        held.ops.push_back(op);
    });
    lb.server->add("Q:seq", pv);
    Channel ch(lb.ctx, "Q:seq");
    ch.wait_connected(5.0);

    std::mutex m;
    std::vector<int> order;
    auto note = [&](int i) {
        return [&, i](bool, const std::string&) {
            std::lock_guard lk(m);
            order.push_back(i);
        };
    };
    std::vector<PutCompletion> ops;
    for (int i = 0; i < 5; ++i) ops.push_back(ch.put_callback(double(i), note(i)));
    for (std::size_t i = 0; i < 5; ++i) {
        REQUIRE(eventually([&] { return held.size() == i + 1; }));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        REQUIRE(held.size() == i + 1);  // only one at a time reaches the handler
        CHECK(held.at(i).value().as_double() == double(i));
        if (i == 2)
            held.at(i).reject(160, "limit switch");
        else
            held.at(i).complete();
    }
    for (std::size_t i = 0; i < 5; ++i) {
        if (i == 2) {
            CHECK_THROWS_AS(ops[i].wait(5.0), CaError);
        } else {
            CHECK(ops[i].wait(5.0));
        }
    }
    std::lock_guard lk(m);
    CHECK(order == std::vector<int>{0, 1, 2, 3, 4});
}

TEST_CASE("Put-callbacks on different channels of one PV run at the same time") {
    Loopback lb;
    SharedPV pv(NativeType::Double, 1, 0.0);
    Held held;
    pv.on_put([&](PutOperation op) {
        std::lock_guard lk(held.m);
        held.ops.push_back(op);
    });
    lb.server->add("Q:shared", pv);
    Context other(alignd::test::loopback_client_config(lb.port));
    Channel a(lb.ctx, "Q:shared"), b(other, "Q:shared");
    a.wait_connected(5.0);
    b.wait_connected(5.0);
    PutCompletion pa = a.put_callback(1.0), pb = b.put_callback(2.0);
    REQUIRE(eventually([&] { return held.size() == 2; }));
    held.at(0).complete();
    held.at(1).complete();
    CHECK(pa.wait(5.0));
    CHECK(pb.wait(5.0));
}
