// alignd demo [--variant kb4|tes8] [--data DIR] [--time-scale X]: the README's first command.
// Starts alignd-twin and the daemon as separate processes on free loopback ports, writes Start over
// Channel Access as an operator would, follows the run and prints what happened and where the
// data went.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "daemon/args.h"
#include "daemon/commands.h"
#include "daemon/demo/child.h"
#include "daemon/journal/journal.h"
#include "daemon/paths.h"
#include "epics/client.h"
#include "twin/variant.h"

namespace alignd::daemon {
namespace {

std::string example_config(const std::string& variant) {
    const std::string path = examples_dir() + "/twin-" + variant + ".yaml";
    if (!std::filesystem::exists(path)) throw Error("no example configuration " + path);
    return path;
}

std::string num(double v, int precision = 4) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    return buf;
}

}  // namespace

int cmd_demo(const std::vector<std::string>& argv) {
    const Args args(argv, {"variant", "data", "time-scale", "seed", "timeout"});
    const std::string variant = args.get_or("variant", "kb4");
    const twin::Variant v = twin::make_variant(variant);
    const std::string config = example_config(variant);
    const std::filesystem::path data = std::filesystem::absolute(
        args.get_or("data", "alignd-demo/" + variant + "-" + std::to_string(::getpid())));
    std::filesystem::create_directories(data);
    const std::string time_scale = args.get_or("time-scale", "20");
    const double timeout = args.number_or("timeout", 600);

    const std::uint16_t twin_port = free_loopback_port();
    std::uint16_t daemon_port = free_loopback_port();
    while (daemon_port == twin_port) daemon_port = free_loopback_port();
    const std::string twin_addr = "127.0.0.1:" + std::to_string(twin_port);
    const std::string daemon_addr = "127.0.0.1:" + std::to_string(daemon_port);

    std::cout << "alignd demo: " << v.description << " (" << variant << ", " << v.dim() << " DOFs)\n"
              << "  twin   alignd-twin --variant " << variant << " on " << twin_addr << " (time scale "
              << time_scale << ")\n  daemon alignd run --config " << config << " on " << daemon_addr
              << "\n  data   " << data.string() << "\n";
    const std::map<std::string, std::string> loopback{{"EPICS_CA_AUTO_ADDR_LIST", "NO"},
                                                      {"EPICS_CAS_INTF_ADDR_LIST", "127.0.0.1"},
                                                      {"EPICS_CAS_BEACON_ADDR_LIST", "127.0.0.1"}};
    auto env_with = [&](std::map<std::string, std::string> extra) {
        for (const auto& kv : loopback) extra.insert(kv);
        return extra;
    };
    ChildProcess twin_proc(
        {sibling_executable("alignd-twin"), "--variant", variant, "--prefix", "TWIN:", "--port",
         std::to_string(twin_port), "--time-scale", time_scale, "--seed", args.get_or("seed", "1")},
        env_with({{"EPICS_CA_ADDR_LIST", "127.0.0.1:1"}}), (data / "twin.log").string());
    if (!twin_proc.wait_for_log("alignd-twin ready", std::chrono::seconds(30)))
        throw Error("alignd-twin did not start; its log: " + twin_proc.log());
    ChildProcess daemon_proc(
        {sibling_executable("alignd"), "run", "--config", config, "--data", data.string(), "--port",
         std::to_string(daemon_port), "--macro", "P=TWIN:"},
        env_with({{"EPICS_CA_ADDR_LIST", twin_addr}, {"EPICS_CAS_SERVER_PORT", std::to_string(daemon_port)}}),
        (data / "alignd.log").string());

    std::string last_state, final_message;
    int last_evals = -1;
    double start_fitness = NAN, final_fitness = NAN, wall = NAN;
    std::int64_t run = 0;
    {
        // The operator's side: a CA client that sees both servers.
        epics::Context ca(epics::Config::from_env()
                              .with_addr_list(twin_addr + " " + daemon_addr)
                              .with_auto_addr_list(false));
        const std::string P = "TWIN:ALIGN:";
        epics::Channel start(ca, P + "Start"), state(ca, P + "State"), evals(ca, P + "Evaluations"),
            best(ca, P + "BestFitness"), message(ca, P + "LongMessage"), run_pv(ca, P + "Run"),
            truth(ca, "TWIN:twin:Fitness_RBV");
        try {
            state.wait_connected(30.0);
            truth.wait_connected(10.0);
            start.wait_connected(10.0);
        } catch (const Error& e) {
            throw Error(std::string(e.what()) + "\n--- alignd log ---\n" + daemon_proc.log());
        }
        start_fitness = truth.get<double>();
        std::cout << "  start: log power density " << num(start_fitness, 6) << " (power density "
                  << num(std::exp(start_fitness)) << "); twin optimum " << num(v.optimum_fitness, 6) << "\n";

        const auto t0 = std::chrono::steady_clock::now();
        std::cout << "caput " << P << "Start 1\n";
        start.put_wait(std::int32_t{1}, 10.0);

        bool seen_running = false;
        for (;;) {
            std::this_thread::sleep_for(std::chrono::milliseconds(250));
            const std::string s = state.get<epics::EnumValue>().text;
            const int n = evals.get<std::int32_t>();
            const double elapsed =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (s != last_state || (n != last_evals && n % 8 == 0)) {
                std::cout << "  [" << num(elapsed, 3) << " s] " << s << ", " << n
                          << " evaluations, best fitness " << num(best.get<double>(), 5) << "\n";
                last_state = s;
                last_evals = n;
            }
            if (s != "Idle" && s != "Converged" && s != "Stopped") seen_running = true;
            if (seen_running && (s == "Converged" || s == "Stopped")) break;
            if (!daemon_proc.running()) throw Error("the daemon exited; its log: " + daemon_proc.log());
            if (elapsed > timeout) throw Error("the run did not finish within " + num(timeout) + " s");
        }
        wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        final_fitness = truth.get<double>();
        run = run_pv.get<std::int32_t>();
        std::vector<std::uint8_t> msg = message.get<std::vector<std::uint8_t>>();
        final_message.assign(msg.begin(), std::find(msg.begin(), msg.end(), 0));
    }  // the operator's channels close before the servers go away
    daemon_proc.terminate();
    twin_proc.terminate();

    const double gap = (v.optimum_fitness - final_fitness) / (v.optimum_fitness - start_fitness);
    std::cout << "\nsummary (" << last_state << "): " << final_message << "\n"
              << "  evaluations        " << last_evals << " in " << num(wall, 3) << " s\n"
              << "  power density      start " << num(std::exp(start_fitness)) << " -> best "
              << num(std::exp(final_fitness)) << " (log " << num(start_fitness, 6) << " -> "
              << num(final_fitness, 6) << ")\n"
              << "  gap to the optimum " << num(v.optimum_fitness - final_fitness, 3)
              << " in log power density; " << num(100 * gap, 3) << " % of the starting gap\n"
              << "  journal            " << journal_path(data).string() << " (run " << run << ")\n"
              << "  report             " << (run_dir(data, run) / "report.html").string() << "\n"
              << "  logs               " << (data / "alignd.log").string() << ", "
              << (data / "twin.log").string() << "\n"
              << "  export             alignd export " << run << " --data " << data.string() << "\n";
    return last_state == "Converged" ? 0 : 1;
}

}  // namespace alignd::daemon
