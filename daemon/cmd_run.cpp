// alignd run --config CONFIG [...]: the service in the foreground, as systemd runs it.
#include <cstdlib>
#include <iostream>

#include "config/beamline.h"
#include "daemon/args.h"
#include "daemon/commands.h"
#include "daemon/paths.h"
#include "daemon/service/logging.h"
#include "daemon/service/problem_set.h"
#include "daemon/service/service.h"

namespace alignd::daemon {

int cmd_run(const std::vector<std::string>& argv) {
    const Args args(argv,
                    {"config", "data", "port", "log-file", "log-level", "macro", "resume", "max-failed-moves",
                     "fault-timeout"},
                    {"return-on-stop", "start"});
    if (args.all("config").empty() || !args.positional().empty()) {
        std::cerr << "usage: alignd run --config FILE|FOLDER [--config ...] [--data DIR] [--port N] "
                     "[--log-file FILE]\n"
                     "                  [--log-level info] [--macro NAME=VALUE] [--resume yes|no]\n"
                     "                  [--max-failed-moves N] [--fault-timeout SECONDS] [--return-on-stop]\n"
                     "                  [--start]\n";
        return 2;
    }
    // Before any thread exists, so that every thread inherits the mask and only the service
    // loop takes SIGTERM, SIGINT and SIGHUP.
    block_service_signals();

    LogOptions lo;
    lo.level = args.get_or("log-level", "info");
    lo.file = args.get_or("log-file", "");
    lo.systemd = under_systemd();
    auto log = make_logger(lo);

    ServiceOptions o;
    o.configs = args.all("config");
    for (const auto& m : args.all("macro")) config::parse_macro_argument(m, o.macros);
    const bool env_data = std::getenv("STATE_DIRECTORY") || std::getenv("ALIGND_DATA");
    if (args.get("data") || env_data) {
        o.data = data_dir(args.get("data"));
    } else {
        // Nothing on the command line or from systemd: the first configuration's data folder.
        o.data = load_problems(o.configs, o.macros).front()->beamline.data_dir;
    }
    if (const auto p = args.get("port")) o.port = static_cast<std::uint16_t>(std::stoi(*p));
    const std::string resume = args.get_or("resume", "yes");
    if (resume != "yes" && resume != "no") throw InvalidInput("--resume takes yes or no, not " + resume);
    o.resume = resume == "yes";
    o.max_failed_moves = static_cast<int>(args.number_or("max-failed-moves", 3));
    o.fault_timeout_s = args.number_or("fault-timeout", 600);
    if (!(o.fault_timeout_s >= 0))
        throw InvalidInput("--fault-timeout takes seconds >= 0 (0: wait forever), not " +
                           args.get_or("fault-timeout", ""));
    o.return_on_stop = args.flag("return-on-stop");
    o.start_at_launch = args.flag("start");
    try {
        return run_service(o, log);
    } catch (const std::exception& e) {
        log->critical("{}", e.what());
        return 1;
    }
}

}  // namespace alignd::daemon
