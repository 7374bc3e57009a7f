#include "daemon/service/service.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <mutex>
#include <thread>

#include "daemon/journal/journal.h"
#include "daemon/paths.h"
#include "daemon/service/control_pvs.h"
#include "daemon/service/notify.h"
#include "daemon/service/problem_set.h"
#include "daemon/service/run.h"
#include "daemon/service/state_machine.h"
#include "epics/client.h"
#include "epics/server.h"

namespace alignd::daemon {
namespace {

using Clock = std::chrono::steady_clock;

sigset_t service_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    return set;
}

std::vector<std::string> dof_names(const LoadedProblem& p) {
    std::vector<std::string> out;
    for (const auto& d : p.beamline.dofs) out.push_back(d.name);
    return out;
}

PvLayout layout_of(const LoadedProblem& p) {
    PvLayout l;
    l.prefix = p.beamline.prefix;
    for (const auto& d : p.beamline.dofs) {
        l.dofs.push_back(d.name);
        l.dof_units.push_back(d.units);
    }
    for (const auto& o : p.beamline.objectives) l.objectives.push_back(o.name);
    return l;
}

class Service {
public:
    Service(const ServiceOptions& options, std::shared_ptr<spdlog::logger> log)
        : options_(options),
          log_(std::move(log)),
          problems_(load_problems(options.configs, options.macros)),
          journal_((std::filesystem::create_directories(options.data), journal_path(options.data))),
          server_(server_config()),
          pvs_(server_, problems_.front()->beamline.prefix, write_hosts(), commands_, 2000),
          machine_(
              [this](State from, Trigger t, State to, const std::string& why) { observe(from, t, to, why); }),
          notifier_(Notifier::from_env()) {
        for (const auto& p : problems_) pvs_.ensure_layout(layout_of(*p));
        publish_problems();
        machine_.on_entry(State::Stopping, [this] {
            if (run_) run_->request_stop();
        });
        log_->info("serving {} PVs under {} on CA port {}; journal {}; {} configuration(s): {}",
                   pvs_.names().size(), pvs_.prefix(), server_.udp_port(), journal_.path().string(),
                   problems_.size(), problem_list());
        pvs_.post_state(State::Idle);
        pvs_.post_message("Idle: write 1 to " + pvs_.prefix() + "Start");
    }

    int loop() {
        const sigset_t set = service_signals();
        check_interrupted_run();
        notifier_.ready(status_line());
        if (options_.start_at_launch) commands_.push({Command::Kind::Start, -1, "the command line"});
        auto next_beat = Clock::now();
        auto next_watchdog = Clock::now();
        const auto watchdog = notifier_.watchdog_interval();
        bool terminate = false;
        while (!terminate) {
            timespec ts{0, 50'000'000};
            siginfo_t info{};
            const int sig = sigtimedwait(&set, &info, &ts);
            if (sig == SIGTERM || sig == SIGINT) {
                log_->info("{} received: stopping", sig == SIGTERM ? "SIGTERM" : "SIGINT");
                terminate = true;
            } else if (sig == SIGHUP) {
                commands_.push({Command::Kind::Reload, -1, "SIGHUP"});
            }
            while (auto c = commands_.pop(std::chrono::milliseconds(0))) handle(*c);
            if (run_ && run_->finished() && !reported_finish_) {
                reported_finish_ = true;
                notifier_.status(status_line());
            }
            const auto now = Clock::now();
            if (now >= next_beat) {
                pvs_.beat();
                next_beat = now + std::chrono::seconds(1);
            }
            if (watchdog && now >= next_watchdog) {
                notifier_.watchdog();
                next_watchdog = now + *watchdog;
            }
        }
        notifier_.stopping("Stopping");
        stop_run("the daemon is stopping", std::chrono::seconds(10));
        run_.reset();
        log_->info("journal {} closed; exiting", journal_.path().string());
        return 0;
    }

private:
    epics::ServerConfig server_config() const {
        auto c = epics::ServerConfig::from_env();
        if (options_.port) c.port(*options_.port);
        return c;
    }

    std::vector<std::string> write_hosts() const {
        std::vector<std::string> hosts;
        for (const auto& p : problems_)
            for (const auto& h : p->beamline.control.write_hosts) {
                hosts.push_back(h);
                // "localhost" means this machine: CA clients announce its host name, not "localhost".
                if (h == "localhost") {
                    char name[256] = {};
                    if (::gethostname(name, sizeof name - 1) == 0 && name[0]) hosts.emplace_back(name);
                }
            }
        return hosts;
    }

    std::string problem_list() const {
        std::string s;
        for (std::size_t i = 0; i < problems_.size(); ++i) s += (i ? ", " : "") + problems_[i]->name;
        return s;
    }

    void publish_problems() {
        std::vector<std::string> names;
        for (const auto& p : problems_) names.push_back(p->name);
        pvs_.set_problems(names, selected_);
        pvs_.select_problem(selected_, dof_names(*problems_[static_cast<std::size_t>(selected_)]));
    }

    std::string status_line() {
        std::lock_guard<std::recursive_mutex> lock(state_m_);
        return std::string(name(machine_.state())) + ", " + std::to_string(run_ ? run_->evaluations() : 0) +
               " evaluations";
    }

    bool fire(Trigger t, const std::string& why) {
        std::lock_guard<std::recursive_mutex> lock(state_m_);
        return machine_.try_fire(t, why);
    }

    State state() {
        std::lock_guard<std::recursive_mutex> lock(state_m_);
        return machine_.state();
    }

    void observe(State from, Trigger t, State to, const std::string& why) {
        const std::string text = why.empty() ? std::string(name(to)) : why;
        log_->info("state {} -> {} ({}): {} [{}State]", name(from), name(to), name(t), text, pvs_.prefix());
        pvs_.post_state(to);
        pvs_.post_message(text);
        if (run_ && run_->id() > 0) {
            try {
                journal_.record_event(run_->id(), {0, std::string(name(to)), text});
            } catch (const std::exception& e) {
                log_->error("journal: {}", e.what());
            }
        }
        notifier_.status(std::string(name(to)) + ", " + std::to_string(run_ ? run_->evaluations() : 0) +
                         " evaluations: " + text);
    }

    void refuse(const std::string& what, const Command& c) {
        const std::string msg = what + " (from " + c.origin + ")";
        log_->warn("{} [{}Message]", msg, pvs_.prefix());
        pvs_.post_message(msg);
    }

    void start_run(std::optional<std::int64_t> resume, const std::string& origin) {
        const auto problem = problems_[static_cast<std::size_t>(selected_)];
        RunSettings s;
        s.data = options_.data;
        s.resume_run = resume;
        s.max_failed_moves = options_.max_failed_moves;
        s.fault_timeout_s = options_.fault_timeout_s;
        s.return_on_stop = options_.return_on_stop;
        run_.reset();
        run_ = std::make_unique<Run>(
            problem, journal_, pvs_, ca_, log_, s,
            [this](Trigger t, const std::string& why) { return fire(t, why); }, [this] { return state(); });
        reported_finish_ = false;
        fire(Trigger::Start, (resume ? "resuming run " + std::to_string(*resume) : "Start") + " of " +
                                 problem->name + " by " + origin);
        run_->start();
    }

    // Stop: STOP every motor now (Stopping's entry action), then Stopped once they are idle.
    void stop_run(const std::string& why, std::chrono::milliseconds wait_finish) {
        if (!run_) return;
        if (running(state())) {
            fire(Trigger::Stop, why);
            run_->request_stop();
            if (!options_.return_on_stop) {
                const auto deadline = Clock::now() + std::chrono::milliseconds(900);
                while (!run_->motors_idle() && Clock::now() < deadline)
                    std::this_thread::sleep_for(std::chrono::milliseconds(10));
                if (state() == State::Stopping) fire(Trigger::Halted, "every motor stopped");
            }
        }
        const auto deadline = Clock::now() + wait_finish;
        while (!run_->finished() && Clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }

    void handle(const Command& c) {
        switch (c.kind) {
            case Command::Kind::Start:
                if (running(state()))
                    return refuse("Start refused: a run is in progress (" + std::string(name(state())) + ")",
                                  c);
                if (run_ && !run_->finished()) {
                    // The last run is writing its report; give it a moment rather than refusing.
                    const auto deadline = Clock::now() + std::chrono::seconds(20);
                    while (!run_->finished() && Clock::now() < deadline)
                        std::this_thread::sleep_for(std::chrono::milliseconds(20));
                    if (!run_->finished()) return refuse("Start refused: the last run is still finishing", c);
                }
                return start_run(std::nullopt, c.origin);
            case Command::Kind::Stop:
                if (!run_ || !running(state())) return refuse("Stop: no run in progress", c);
                return stop_run("Stop written by " + c.origin, std::chrono::milliseconds(0));
            case Command::Kind::Pause:
            case Command::Kind::Resume: {
                const bool pause = c.kind == Command::Kind::Pause;
                if (!run_ || !running(state()))
                    return refuse(std::string(pause ? "Pause" : "Resume") + ": no run in progress", c);
                run_->set_paused(pause);
                pvs_.post_paused(pause);
                const std::string msg = pause ? "Paused by " + c.origin + ": holding before the next move"
                                              : "Resumed by " + c.origin;
                log_->info("{} [{}Pause]", msg, pvs_.prefix());
                pvs_.post_message(msg);
                return;
            }
            case Command::Kind::SelectConfig:
                if (running(state())) return refuse("Config change refused: a run is in progress", c);
                if (c.config < 0 || c.config >= static_cast<int>(problems_.size()))
                    return refuse("Config " + std::to_string(c.config) + " does not exist", c);
                selected_ = c.config;
                publish_problems();
                pvs_.post_message("Config " + problems_[static_cast<std::size_t>(selected_)]->name +
                                  " selected by " + c.origin);
                log_->info("configuration {} selected by {} [{}Config]",
                           problems_[static_cast<std::size_t>(selected_)]->name, c.origin, pvs_.prefix());
                return;
            case Command::Kind::Reload:
                return reload();
            case Command::Kind::Terminate:
                return;
        }
    }

    void reload() {
        try {
            ProblemSet fresh = load_problems(options_.configs, options_.macros);
            if (fresh.front()->beamline.prefix != pvs_.prefix())
                throw Error("the prefix changed to '" + fresh.front()->beamline.prefix +
                            "'; restart the service for that");
            const std::string current = problems_[static_cast<std::size_t>(selected_)]->name;
            problems_ = std::move(fresh);
            selected_ = 0;
            for (std::size_t i = 0; i < problems_.size(); ++i)
                if (problems_[i]->name == current) selected_ = static_cast<int>(i);
            for (const auto& p : problems_) pvs_.ensure_layout(layout_of(*p));
            publish_problems();
            const std::string msg =
                "reloaded " + std::to_string(problems_.size()) + " configuration(s): " + problem_list();
            log_->info("{} [{}Config]", msg, pvs_.prefix());
            pvs_.post_message(msg);
        } catch (const std::exception& e) {
            const std::string msg = std::string("reload refused, the old configurations stay: ") + e.what();
            log_->error("{} [{}Message]", msg, pvs_.prefix());
            pvs_.post_message(msg);
        }
    }

    void check_interrupted_run() {
        const auto r = journal_.interrupted_run();
        if (!r) return;
        int found = -1;
        for (std::size_t i = 0; i < problems_.size(); ++i)
            if (problems_[i]->name == r->problem) found = static_cast<int>(i);
        if (options_.resume && found >= 0) {
            log_->warn("run {} ({}) was interrupted with {} samples; resuming it", r->id, r->problem,
                       journal_.samples(r->id).size());
            selected_ = found;
            publish_problems();
            start_run(r->id, "the restarted daemon");
        } else {
            const std::string msg = "run " + std::to_string(r->id) + " (" + r->problem +
                                    ") was interrupted with " +
                                    std::to_string(journal_.samples(r->id).size()) + " samples; not resumed";
            journal_.end_run(r->id, "interrupted", msg);
            log_->warn("{} [{}Message]", msg, pvs_.prefix());
            pvs_.post_message(msg);
        }
    }

    ServiceOptions options_;
    std::shared_ptr<spdlog::logger> log_;
    ProblemSet problems_;
    int selected_ = 0;
    Journal journal_;
    CommandQueue commands_;
    epics::Server server_;
    ControlPvs pvs_;
    epics::Context ca_;
    std::recursive_mutex state_m_;
    StateMachine machine_;
    Notifier notifier_;
    std::unique_ptr<Run> run_;
    bool reported_finish_ = false;
};

}  // namespace

void block_service_signals() {
    const sigset_t set = service_signals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int run_service(const ServiceOptions& options, std::shared_ptr<spdlog::logger> log) {
    Service service(options, std::move(log));
    return service.loop();
}

}  // namespace alignd::daemon
