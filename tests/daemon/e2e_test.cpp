// End to end: alignd-twin and alignd as separate processes over loopback Channel Access, driven
// by a CA client as an operator would.
#include <catch2/catch.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "daemon/journal/journal.h"
#include "epics/client.h"
#include "tests/support/net.h"
#include "tests/support/subprocess.h"
#include "twin/variant.h"

using namespace std::chrono_literals;
using alignd::test::Subprocess;

namespace {

using Clock = std::chrono::steady_clock;

std::string read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The twin and the daemon on free loopback ports, and an operator's CA client seeing both.
class Beamline {
public:
    explicit Beamline(const std::string& variant = "kb4", const std::string& write_hosts = "",
                      bool folder = false, std::vector<std::string> daemon_args = {})
        : dir_(alignd::test::scratch_dir("e2e-" + variant)),
          twin_port_(alignd::test::free_port()),
          daemon_port_(alignd::test::free_port()),
          config_(folder ? dir_ + "/configs/" + variant + ".yaml" : dir_ + "/" + variant + ".yaml"),
          config_arg_(folder ? dir_ + "/configs" : config_),
          daemon_args_(std::move(daemon_args)) {
        // A copy of the example and its site file, so that a test may change what it allows.
        const std::string cdir = std::filesystem::path(config_).parent_path().string();
        std::filesystem::create_directories(cdir + "/site");
        std::filesystem::copy_file(alignd::test::source("config/examples/twin-" + variant + ".yaml"),
                                   config_);
        std::string common = read(alignd::test::source("config/examples/site/twin-common.yaml"));
        if (!write_hosts.empty()) {
            const auto at = common.find("write_hosts: [localhost]");
            REQUIRE(at != std::string::npos);
            common.replace(at, 24, "write_hosts: [" + write_hosts + "]");
        }
        std::ofstream(cdir + "/site/twin-common.yaml") << common;
        twin_ = std::make_unique<Subprocess>(
            std::vector<std::string>{alignd::test::binary("twin/alignd-twin"), "--variant", variant,
                                     "--prefix", "TWIN:", "--port", std::to_string(twin_port_),
                                     "--time-scale", "50", "--seed", "3"},
            std::map<std::string, std::string>{{"EPICS_CAS_INTF_ADDR_LIST", "127.0.0.1"}},
            dir_ + "/twin.log");
        wait_log(*twin_, "alignd-twin ready");
        start_daemon();
        ctx_ = std::make_unique<alignd::epics::Context>(
            alignd::epics::Config()
                .with_addr_list(addr(twin_port_) + " " + addr(daemon_port_))
                .with_auto_addr_list(false));
    }

    void start_daemon() {
        std::vector<std::string> argv{alignd::test::binary("daemon/alignd"),
                                      "run",
                                      "--config",
                                      config_arg_,
                                      "--data",
                                      dir_,
                                      "--port",
                                      std::to_string(daemon_port_),
                                      "--macro",
                                      "P=TWIN:"};
        argv.insert(argv.end(), daemon_args_.begin(), daemon_args_.end());
        daemon_ = std::make_unique<Subprocess>(
            argv,
            std::map<std::string, std::string>{{"EPICS_CA_ADDR_LIST", addr(twin_port_)},
                                               {"EPICS_CAS_INTF_ADDR_LIST", "127.0.0.1"},
                                               {"EPICS_CAS_SERVER_PORT", std::to_string(daemon_port_)}},
            dir_ + "/alignd-" + std::to_string(++daemon_starts_) + ".log");
        wait_log(*daemon_, "serving");
    }

    static std::string addr(std::uint16_t p) { return "127.0.0.1:" + std::to_string(p); }
    static void wait_log(Subprocess& p, const std::string& text) {
        const auto deadline = Clock::now() + 60s;
        while (p.log().find(text) == std::string::npos) {
            INFO(p.log());
            REQUIRE(p.running());
            REQUIRE(Clock::now() < deadline);
            std::this_thread::sleep_for(20ms);
        }
    }

    alignd::epics::Channel& pv(const std::string& name) {
        auto it = channels_.find(name);
        if (it == channels_.end()) {
            it = channels_.emplace(name, std::make_unique<alignd::epics::Channel>(*ctx_, name)).first;
            it->second->wait_connected(20.0);
        }
        return *it->second;
    }
    std::string state() { return pv("TWIN:ALIGN:State").get<alignd::epics::EnumValue>().text; }
    int evaluations() { return pv("TWIN:ALIGN:Evaluations").get<std::int32_t>(); }
    std::string message() {
        const auto v = pv("TWIN:ALIGN:LongMessage").get<std::vector<std::uint8_t>>();
        return std::string(v.begin(), std::find(v.begin(), v.end(), 0));
    }
    void start() { pv("TWIN:ALIGN:Start").put_wait(std::int32_t{1}, 10.0); }

    // Polls until pred() or the timeout; returns pred()'s last value.
    template <class F>
    bool wait_until(F pred, std::chrono::seconds timeout) {
        const auto deadline = Clock::now() + timeout;
        while (Clock::now() < deadline) {
            if (pred()) return true;
            REQUIRE(daemon_->running());
            std::this_thread::sleep_for(50ms);
        }
        return pred();
    }

    Subprocess& daemon() { return *daemon_; }
    const std::string& config() const { return config_; }
    const std::string& dir() const { return dir_; }
    std::string journal() const { return dir_ + "/journal.sqlite"; }
    void forget_channels() { channels_.clear(); }

private:
    std::string dir_;
    std::uint16_t twin_port_, daemon_port_;
    std::string config_, config_arg_;
    std::vector<std::string> daemon_args_;
    int daemon_starts_ = 0;
    std::unique_ptr<Subprocess> twin_, daemon_;
    std::unique_ptr<alignd::epics::Context> ctx_;
    std::map<std::string, std::unique_ptr<alignd::epics::Channel>> channels_;
};

}  // namespace

TEST_CASE("A full kb4 alignment over CA ends within 5 % of the twin's known optimum (normalized gap)",
          "[.][e2e]") {
    Beamline bl("kb4");
    const double start = bl.pv("TWIN:twin:Fitness_RBV").get<double>();
    bl.start();
    REQUIRE(bl.wait_until([&] { return bl.state() == "Converged" || bl.state() == "Stopped"; }, 600s));
    INFO(bl.daemon().log());
    CHECK(bl.state() == "Converged");
    const double optimum = alignd::twin::make_variant("kb4").optimum_fitness;
    const double final_fitness = bl.pv("TWIN:twin:Fitness_RBV").get<double>();
    const double gap = (optimum - final_fitness) / (optimum - start);
    INFO("start " << start << ", final " << final_fitness << ", optimum " << optimum);
    CHECK(gap < 0.05);
    {
        // Every refit journaled its models' named, finite hyperparameters.
        alignd::daemon::Journal j(bl.journal());
        const auto refits = j.refits(1);
        CHECK(refits.size() >= 2);
        const int evaluations = static_cast<int>(j.samples(1).size());
        for (const auto& r : refits) {
            CHECK(!r.model.empty());
            CHECK(r.samples > 0);
            CHECK(r.samples <= evaluations);
            CHECK(!r.hyperparameters.empty());
            for (const auto& [name, value] : r.hyperparameters) {
                CHECK(!name.empty());
                CHECK(std::isfinite(value));
            }
        }
    }
    // The report is written beside the journal.
    CHECK(bl.wait_until([&] { return std::filesystem::exists(bl.dir() + "/runs/1/report.html"); }, 60s));
    // A second run without restarting the daemon.
    bl.start();
    CHECK(bl.wait_until([&] { return bl.pv("TWIN:ALIGN:Run").get<std::int32_t>() == 2; }, 30s));
    bl.pv("TWIN:ALIGN:Stop").put_wait(std::int32_t{1}, 5.0);
    CHECK(bl.wait_until([&] { return bl.state() == "Stopped"; }, 10s));
    CHECK(alignd::daemon::Journal(bl.journal()).runs().size() == 2);
}

TEST_CASE("Stop during a move halts every motor and reaches Stopped within one second", "[.][e2e]") {
    Beamline bl("kb4");
    bl.start();
    const std::vector<std::string> motors{"kbv_pitch", "kbv_trans", "kbh_pitch", "kbh_trans"};
    auto any_moving = [&] {
        for (const auto& m : motors)
            if (bl.pv("TWIN:" + m + ".DMOV").get<std::int32_t>() == 0) return true;
        return false;
    };
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= 2 && any_moving(); }, 120s));
    // Start during a run is refused with a message.
    bl.start();
    CHECK(bl.wait_until([&] { return bl.message().find("Start refused") != std::string::npos; }, 5s));
    const auto t0 = Clock::now();
    bl.pv("TWIN:ALIGN:Stop").put_wait(std::int32_t{1}, 5.0);
    while (Clock::now() - t0 < 1s && (bl.state() != "Stopped" || any_moving()))
        std::this_thread::sleep_for(10ms);
    CHECK(bl.state() == "Stopped");
    CHECK_FALSE(any_moving());
    // Nothing recorded is lost: once the run has ended (a sample measured before the Stop may still be
    // committed by the run thread after the motors are stopped), the journal holds exactly the samples
    // the daemon counted.
    CHECK(
        bl.wait_until([&] { return alignd::daemon::Journal(bl.journal()).run(1).status == "stopped"; }, 10s));
    const int journaled = static_cast<int>(alignd::daemon::Journal(bl.journal()).samples(1).size());
    CHECK(bl.wait_until([&] { return bl.evaluations() == journaled; }, 2s));
    CHECK(bl.evaluations() == journaled);
}

TEST_CASE("After SIGKILL mid-run the restarted daemon resumes without losing a sample", "[.][e2e]") {
    Beamline bl("kb4");
    bl.start();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= 20; }, 300s));
    bl.daemon().signal(SIGKILL);
    bl.daemon().wait(10s);
    std::size_t before = 0;
    int init_before = 0;
    {
        alignd::daemon::Journal j(bl.journal());
        CHECK(j.intact());
        before = j.samples(1).size();
        for (const auto& s : j.samples(1)) init_before += s.phase == "init" ? 1 : 0;
        REQUIRE(before >= 20);
        REQUIRE(j.interrupted_run());
    }
    bl.forget_channels();
    bl.start_daemon();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= static_cast<int>(before) + 4; }, 300s));
    bl.pv("TWIN:ALIGN:Stop").put_wait(std::int32_t{1}, 5.0);
    REQUIRE(bl.wait_until([&] { return bl.state() == "Stopped"; }, 10s));
    CHECK_THAT(bl.daemon().log(), Catch::Contains("resumed"));
    alignd::daemon::Journal j(bl.journal());
    CHECK(j.runs().size() == 1);
    const auto samples = j.samples(1);
    REQUIRE(samples.size() >= before + 4);
    int init = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
        CHECK(samples[i].seq == static_cast<int>(i));
        init += samples[i].phase == "init" ? 1 : 0;
    }
    CHECK(init_before > 0);
    CHECK(init == init_before);  // the initial design was measured once, not again after the restart
}

TEST_CASE("A camera fault mid-run marks samples invalid without ending the run", "[.][e2e]") {
    Beamline bl("kb4");
    bl.start();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= 4; }, 120s));
    bl.pv("TWIN:twin:CameraFault").put_wait(std::int32_t{1}, 5.0);  // Empty frames
    const int at_fault = bl.evaluations();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= at_fault + 3; }, 120s));
    bl.pv("TWIN:twin:CameraFault").put_wait(std::int32_t{0}, 5.0);
    const int after = bl.evaluations();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= after + 3; }, 120s));
    const std::string s = bl.state();
    CHECK((s == "Sampling" || s == "Optimizing" || s == "MovingToBest" || s == "Converged"));
    alignd::daemon::Journal j(bl.journal());
    int invalid = 0;
    for (const auto& sample : j.samples(1))
        if (!sample.valid) {
            ++invalid;
            CHECK_FALSE(sample.reason.empty());
        }
    CHECK(invalid >= 2);
    CHECK(j.run(1).status == "running");
}

TEST_CASE("A PV disconnect holds the run in Fault and the run continues when the PV returns", "[.][e2e]") {
    Beamline bl("kb4");
    bl.start();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= 3; }, 120s));
    bl.pv("TWIN:twin:Disconnect").put_wait(std::string("kbh_trans.RBV"), 5.0);
    REQUIRE(bl.wait_until([&] { return bl.state() == "Fault"; }, 60s));
    CHECK_THAT(bl.message(), Catch::Contains("kbh_trans"));
    const int during = bl.evaluations();
    bl.pv("TWIN:twin:Reconnect").put_wait(std::string("all"), 5.0);
    REQUIRE(bl.wait_until([&] { return bl.state() != "Fault" && bl.evaluations() >= during + 2; }, 120s));
    CHECK((bl.state() == "Sampling" || bl.state() == "Optimizing"));
}

TEST_CASE(
    "A PV still disconnected after the fault timeout ends the run in Stopped with every motor stopped and "
    "the PV named",
    "[.][e2e]") {
    Beamline bl("kb4", "", false, {"--fault-timeout", "3"});
    bl.start();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= 3; }, 120s));
    bl.pv("TWIN:twin:Disconnect").put_wait(std::string("kbh_trans.RBV"), 5.0);
    REQUIRE(bl.wait_until([&] { return bl.state() == "Fault"; }, 60s));
    const auto in_fault = Clock::now();
    REQUIRE(bl.wait_until([&] { return bl.state() == "Stopped"; }, 60s));
    CHECK(Clock::now() - in_fault >= 2s);  // not before the timeout (3 s from entering Fault)
    CHECK_THAT(bl.message(), Catch::Contains("kbh_trans") && Catch::Contains("fault timeout"));
    for (const char* m : {"kbv_pitch", "kbv_trans", "kbh_pitch"})
        CHECK(bl.pv(std::string("TWIN:") + m + ".DMOV").get<std::int32_t>() == 1);
    const int at_stop = bl.evaluations();
    std::this_thread::sleep_for(1s);
    CHECK(bl.evaluations() == at_stop);  // nothing moves or measures any more
    alignd::daemon::Journal j(bl.journal());
    CHECK(j.run(1).status == "failed");
    CHECK_THAT(j.run(1).message, Catch::Contains("kbh_trans"));
    // Once the PV is back the daemon runs again without a restart.
    bl.pv("TWIN:twin:Reconnect").put_wait(std::string("all"), 5.0);
    bl.start();
    REQUIRE(bl.wait_until(
        [&] { return bl.pv("TWIN:ALIGN:Run").get<std::int32_t>() == 2 && bl.evaluations() >= 2; }, 120s));
}

TEST_CASE("A write to Start from a host that the configuration does not allow is refused", "[.][e2e]") {
    Beamline bl("kb4", "control-room-7");
    CHECK_FALSE(bl.pv("TWIN:ALIGN:Start").write_access());
    CHECK_THROWS(bl.start());
    std::this_thread::sleep_for(500ms);
    CHECK(bl.state() == "Idle");
    CHECK(bl.evaluations() == 0);
}

TEST_CASE("Every PV the generic panel names exists on a running daemon", "[.][e2e]") {
    Beamline bl("kb4");
    const std::string bob = read(alignd::test::source("panels/alignd.bob"));
    std::set<std::string> names;
    for (std::size_t at = bob.find("$(P)"); at != std::string::npos; at = bob.find("$(P)", at + 1))
        names.insert("TWIN:ALIGN:" + bob.substr(at + 4, bob.find('<', at) - at - 4));
    REQUIRE(names.size() > 15);
    for (const auto& n : names) {
        INFO(n);
        CHECK_NOTHROW(bl.pv(n));
    }
}

TEST_CASE("SIGTERM stops the daemon cleanly with motors stopped and the journal closed", "[.][e2e]") {
    Beamline bl("kb4");
    bl.start();
    REQUIRE(bl.wait_until([&] { return bl.evaluations() >= 2; }, 120s));
    bl.daemon().signal(SIGTERM);
    CHECK(bl.daemon().wait(20s) == 0);
    alignd::daemon::Journal j(bl.journal());
    CHECK(j.intact());
    CHECK(j.run(1).status == "stopped");
    CHECK_THAT(bl.daemon().log(), Catch::Contains("SIGTERM"));
}

TEST_CASE(
    "Several configurations are served as the Config enum and SIGHUP reloads them only when all are valid",
    "[.][e2e]") {
    Beamline bl("kb4", "", true);
    const std::string folder = std::filesystem::path(bl.config()).parent_path().string();
    bl.daemon().signal(SIGTERM);
    bl.daemon().wait(20s);
    std::filesystem::copy_file(bl.config(), folder + "/kb4-again.yaml");
    bl.forget_channels();
    bl.start_daemon();
    auto& config = bl.pv("TWIN:ALIGN:Config");
    CHECK(config.control().enum_strings == std::vector<std::string>{"kb4-again", "kb4"});
    config.put_wait(std::int32_t{1}, 5.0);
    CHECK(bl.wait_until([&] { return bl.pv("TWIN:ALIGN:ConfigName").get<std::string>() == "kb4"; }, 10s));
    // A bad file: the reload is refused, the old set stays and Message says why.
    std::ofstream(folder + "/broken.yaml") << "beamline: [unclosed\n";
    bl.daemon().signal(SIGHUP);
    CHECK(bl.wait_until([&] { return bl.message().find("reload refused") != std::string::npos; }, 10s));
    CHECK_THAT(bl.message(), Catch::Contains("broken.yaml"));
    CHECK(config.control().enum_strings.size() == 2);
    std::filesystem::remove(folder + "/broken.yaml");
    std::filesystem::copy_file(bl.config(), folder + "/kb4-third.yaml");
    bl.daemon().signal(SIGHUP);
    CHECK(bl.wait_until([&] { return bl.message().find("reloaded 3") != std::string::npos; }, 10s));
    CHECK(config.control().enum_strings.size() == 3);
    CHECK(bl.pv("TWIN:ALIGN:ConfigName").get<std::string>() == "kb4");  // the selection survives
}
