#include "tests/epics/server/test_pvs.h"

#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "tests/support/net.h"

namespace alignd::test {

using epics::NativeType;
using epics::SharedPV;

// A worker that finishes put-callbacks later, as a motor record does at the end of a move.
struct TestPVs::Late {
    std::mutex mu;
    std::condition_variable cv;
    std::vector<std::pair<std::chrono::steady_clock::time_point, std::function<void()>>> jobs;
    bool stop = false;
    std::thread worker{[this] { run(); }};

    void run() {
        std::unique_lock lock(mu);
        while (!stop) {
            if (jobs.empty()) {
                cv.wait(lock);
                continue;
            }
            const auto t = jobs.front().first;
            if (cv.wait_until(lock, t) == std::cv_status::timeout || std::chrono::steady_clock::now() >= t) {
                auto job = std::move(jobs.front().second);
                jobs.erase(jobs.begin());
                lock.unlock();
                job();
                lock.lock();
            }
        }
    }
    void after(std::chrono::milliseconds d, std::function<void()> f) {
        std::lock_guard lock(mu);
        jobs.emplace_back(std::chrono::steady_clock::now() + d, std::move(f));
        cv.notify_all();
    }
    ~Late() {
        {
            std::lock_guard lock(mu);
            stop = true;
            cv.notify_all();
        }
        worker.join();
    }
};

TestPVs::TestPVs(epics::ServerConfig cfg) {
    if (cfg.port() == 5064) cfg.port(free_port());
    cfg.interface("127.0.0.1").beacon_addresses({"127.0.0.1:" + std::to_string(free_port())});
    server = std::make_unique<epics::Server>(cfg);
    epics::Metadata dm;
    dm.units = "mm";
    dm.precision = 3;
    dm.display_low = -10, dm.display_high = 10;
    dm.alarm_low = -9, dm.warning_low = -8, dm.warning_high = 8, dm.alarm_high = 9;
    dm.control_low = -5, dm.control_high = 5;
    dm.class_name = "ai";
    epics::Metadata em;
    em.enum_strings = {"Off", "On", "Auto"};
    em.class_name = "mbbo";

    auto add = [this](const std::string& name, SharedPV pv) {
        pvs.emplace(name, pv);
        server->add(name, pv);
    };
    add("T:DOUBLE", SharedPV(NativeType::Double, 1, 3.14159, dm));
    add("T:FLOAT", SharedPV(NativeType::Float, 1, 2.5, dm));
    add("T:LONG", SharedPV(NativeType::Long, 1, std::int32_t{-42}, dm));
    add("T:SHORT", SharedPV(NativeType::Short, 1, std::int32_t{7}, dm));
    add("T:CHAR", SharedPV(NativeType::Char, 1, std::int32_t{200}));
    add("T:ENUM", SharedPV(NativeType::Enum, 1, std::int32_t{1}, em));
    add("T:STRING", SharedPV(NativeType::String, 1, "hello"));
    add("T:WAVE:DOUBLE", SharedPV(NativeType::Double, 10, std::vector<double>{0, 1.5, 2, 3, 4}));
    add("T:WAVE:FLOAT", SharedPV(NativeType::Float, 8, std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8}));
    add("T:WAVE:LONG", SharedPV(NativeType::Long, 6, std::vector<std::int32_t>{-1, 2, -3, 4, -5, 6}));
    add("T:WAVE:SHORT", SharedPV(NativeType::Short, 4, std::vector<std::int16_t>{-7, 8, -9, 10}));
    add("T:WAVE:CHAR", SharedPV(NativeType::Char, 16, std::vector<std::uint8_t>{'a', 'b', 'c', 0}));
    add("T:WAVE:STRING", SharedPV(NativeType::String, 3, std::vector<std::string>{"x", "yy", "zzz"}));
    add("T:WAVE:ENUM", SharedPV(NativeType::Enum, 3, std::vector<std::uint16_t>{0, 1, 2}, em));
    std::vector<std::uint16_t> image(kImageElements);
    for (std::size_t i = 0; i < image.size(); ++i) image[i] = static_cast<std::uint16_t>(i * 7 + 3);
    add("T:IMAGE", SharedPV(NativeType::Short, kImageElements, std::move(image)));
    epics::Access ro;
    ro.read_only = true;
    add("T:RO", SharedPV(NativeType::Double, 1, 1.0, {}, ro));
    epics::Access other;
    other.write_hosts = {"no-such-host.invalid"};
    add("T:HOSTONLY", SharedPV(NativeType::Double, 1, 2.0, {}, other));

    late = std::make_shared<Late>();
    SharedPV slow(NativeType::Double, 1, 0.0);
    // Like a motor: the move starts at once, the put-callback completes when it ends. The
    // handler captures `this`, not the PV, so that the PV does not own itself.
    slow.on_put([this](epics::PutOperation op) {
        late->after(std::chrono::milliseconds(300), [this, op]() mutable {
            pvs.at("T:SLOW").post(op.value());
            op.complete();
        });
    });
    add("T:SLOW", slow);
    SharedPV reject(NativeType::Double, 1, 0.0);
    reject.on_put([](epics::PutOperation op) { op.reject(160, "T:REJECT refuses every value"); });
    add("T:REJECT", reject);
}

TestPVs::~TestPVs() {
    server.reset();
    late.reset();
}

std::map<std::string, std::string> TestPVs::client_env() const {
    return {{"EPICS_CA_AUTO_ADDR_LIST", "NO"},
            {"EPICS_CA_ADDR_LIST", "127.0.0.1:" + std::to_string(port())},
            {"EPICS_CA_MAX_ARRAY_BYTES", "100000000"},
            {"EPICS_CA_REPEATER_PORT", std::to_string(free_port())}};
}

}  // namespace alignd::test
