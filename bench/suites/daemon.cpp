// Suite "daemon": alignments through the daemon and the twin as separate processes over loopback
// Channel Access, as on a beamline. Reports evaluations, wall time split into motion, acquisition
// and optimizer (the daemon's own accounting, logged at the end of each run), the optimizer's share
// of the wall time, the result against the twin's known optimum and the daemon's peak resident
// memory (VmHWM).
//   alignd-bench daemon [--quick] [--evaluations N] [--long-only]
//     N: the long tes8 run's fixed budget (default 1000); --long-only runs that case alone.
// The long run refits hyperparameters at every kLongRefitEvery-th tell, from the previous fit only
// (fit_restarts 0): with the example's settings (a refit with a random restart of every GP and of
// the validity classifier at every tell) one batch costs about a minute at n = 700 and grows as
// n^3. Every sample still conditions every model; only the hyperparameter search is cheaper.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "bench/bench.h"
#include "daemon/demo/child.h"
#include "daemon/journal/journal.h"
#include "epics/client.h"
#include "twin/variant.h"

namespace alignd::bench {
namespace {

std::string read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

long peak_rss_kib(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    return -1;
}

constexpr int kLongRefitEvery = 10;
constexpr int kLongFitRestarts = 0;

// One alignment; `budget` > 0 replaces the example's stop rules by a fixed evaluation budget and
// the refit schedule by the long run's (above).
void align(const std::string& case_name, const std::string& variant, int budget) {
    using namespace std::chrono_literals;
    const std::string examples = daemon::examples_dir();
    const auto dir = std::filesystem::temp_directory_path() /
                     ("alignd-bench-daemon-" + case_name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "site");
    std::filesystem::copy_file(examples + "/site/twin-common.yaml", dir / "site/twin-common.yaml");
    std::string text = read(examples + "/twin-" + variant + ".yaml");
    if (budget > 0) {
        text = std::regex_replace(text, std::regex(R"(stop: \{[^\n]*\})"),
                                  "stop: {max_evaluations: " + std::to_string(budget) +
                                      "}\n  refit_every: " + std::to_string(kLongRefitEvery) +
                                      "\n  fit_restarts: " + std::to_string(kLongFitRestarts));
    }
    const auto config = (dir / (variant + ".yaml")).string();
    std::ofstream(config) << text;

    const auto twin_port = daemon::free_loopback_port();
    auto daemon_port = daemon::free_loopback_port();
    while (daemon_port == twin_port) daemon_port = daemon::free_loopback_port();
    const std::string twin_addr = "127.0.0.1:" + std::to_string(twin_port);
    const std::map<std::string, std::string> lo{{"EPICS_CA_AUTO_ADDR_LIST", "NO"},
                                                {"EPICS_CAS_INTF_ADDR_LIST", "127.0.0.1"}};
    auto env = [&](std::map<std::string, std::string> e) {
        e.insert(lo.begin(), lo.end());
        return e;
    };
    daemon::ChildProcess twin(
        {daemon::sibling_executable("alignd-twin"), "--variant", variant, "--prefix", "TWIN:", "--port",
         std::to_string(twin_port), "--time-scale", "20", "--seed", "1"},
        env({{"EPICS_CA_ADDR_LIST", "127.0.0.1:1"}}), (dir / "twin.log").string());
    if (!twin.wait_for_log("alignd-twin ready", 30s)) throw Error("alignd-twin did not start: " + twin.log());
    daemon::ChildProcess alignd({daemon::sibling_executable("alignd"), "run", "--config", config, "--data",
                                 dir.string(), "--port", std::to_string(daemon_port), "--macro", "P=TWIN:"},
                                env({{"EPICS_CA_ADDR_LIST", twin_addr}}), (dir / "alignd.log").string());
    double start_fitness = NAN, final_fitness = NAN, wall = NAN;
    {
        epics::Context ca(epics::Config()
                              .with_addr_list(twin_addr + " 127.0.0.1:" + std::to_string(daemon_port))
                              .with_auto_addr_list(false));
        epics::Channel start(ca, "TWIN:ALIGN:Start"), state(ca, "TWIN:ALIGN:State"),
            truth(ca, "TWIN:twin:Fitness_RBV");
        state.wait_connected(30.0);
        truth.wait_connected(10.0);
        start.wait_connected(10.0);
        start_fitness = truth.get<double>();
        const auto t0 = Clock::now();
        start.put_wait(std::int32_t{1}, 10.0);
        bool seen = false;
        for (;;) {
            std::this_thread::sleep_for(200ms);
            const std::string s = state.get<epics::EnumValue>().text;
            if (s != "Idle" && s != "Converged" && s != "Stopped") seen = true;
            if (seen && (s == "Converged" || s == "Stopped")) break;
            if (!alignd.running()) throw Error("the daemon exited: " + alignd.log());
        }
        wall = seconds_since(t0);
        final_fitness = truth.get<double>();
    }
    // The report is written after Converged; wait for the run's last log line.
    for (int i = 0; i < 300 && alignd.log().find("report") == std::string::npos; ++i)
        std::this_thread::sleep_for(100ms);
    const long rss = peak_rss_kib(alignd.pid());
    alignd.terminate();
    twin.terminate();

    const std::string log = alignd.log();
    std::smatch m;
    double motion = NAN, acquisition = NAN, optimizer = NAN, run_wall = NAN;
    if (std::regex_search(
            log, m,
            std::regex(
                R"(wall ([0-9.eE+-]+) s, motion ([0-9.eE+-]+) s, acquisition ([0-9.eE+-]+) s, optimizer ([0-9.eE+-]+) s)"))) {
        run_wall = std::stod(m[1]);
        motion = std::stod(m[2]);
        acquisition = std::stod(m[3]);
        optimizer = std::stod(m[4]);
    }
    const daemon::Journal journal(dir / "journal.sqlite");
    const auto samples = journal.samples(1);
    int valid = 0;
    for (const auto& s : samples) valid += s.valid ? 1 : 0;
    const twin::Variant v = twin::make_variant(variant);
    JsonLine("daemon", case_name)
        .add("variant", variant)
        .add("evaluations", static_cast<std::int64_t>(samples.size()))
        .add("valid", valid)
        .add("status", journal.run(1).status)
        .add("wall_s", wall)
        .add("run_wall_s", run_wall)
        .add("motion_s", motion)
        .add("acquisition_s", acquisition)
        .add("optimizer_s", optimizer)
        .add("optimizer_share", optimizer / run_wall)
        .add("twin_time_scale", 20.0)
        .add("refit_every", budget > 0 ? kLongRefitEvery : 1)
        .add("fit_restarts", budget > 0 ? kLongFitRestarts : 1)
        .add("start_fitness", start_fitness)
        .add("final_fitness", final_fitness)
        .add("optimum_fitness", v.optimum_fitness)
        .add("normalized_gap", (v.optimum_fitness - final_fitness) / (v.optimum_fitness - start_fitness))
        .add("peak_rss_MiB", static_cast<double>(rss) / 1024.0)
        .add("data", dir.string())
        .print();
}

}  // namespace

void bench_daemon(const Args& args) {
    int long_budget = 1000;
    bool long_only = false;
    for (std::size_t i = 0; i < args.rest.size(); ++i) {
        if (args.rest[i] == "--evaluations" && i + 1 < args.rest.size())
            long_budget = std::stoi(args.rest[i + 1]);
        if (args.rest[i] == "--long-only") long_only = true;
    }
    if (long_only) {
        align("tes8_" + std::to_string(long_budget), "tes8", long_budget);
        return;
    }
    align("kb4", "kb4", 0);
    if (args.quick) return;
    align("tes8", "tes8", 0);
    align("tes8_" + std::to_string(long_budget), "tes8", long_budget);
}

}  // namespace alignd::bench
