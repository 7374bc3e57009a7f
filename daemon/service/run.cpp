#include "daemon/service/run.h"

#include <cmath>
#include <sstream>

#include "config/problem.h"
#include "core/agent/agent.h"
#include "daemon/paths.h"
#include "daemon/report/png.h"
#include "daemon/report/report.h"
#include "daemon/service/instrument.h"

namespace alignd::daemon {
namespace {

using Clock = std::chrono::steady_clock;

std::string fmt(double v) {
    std::ostringstream os;
    os.precision(5);
    os << v;
    return os.str();
}

std::string point_text(const config::Beamline& b, const std::vector<double>& x) {
    std::string out;
    for (std::size_t i = 0; i < x.size() && i < b.dofs.size(); ++i)
        out += (i ? ", " : "") + b.dofs[i].name + " " + fmt(x[i]) +
               (b.dofs[i].units.empty() ? "" : " " + b.dofs[i].units);
    return out;
}

}  // namespace

// The loop's working state, local to the run thread.
struct Run::Loop {
    std::unique_ptr<Agent> agent;
    std::vector<double> snapshot;
    std::vector<double> best_x;
    double best = -INFINITY;
    int iteration = 0;
    int refits_journaled = 0;  // Agent::last_refit().count already in the journal
    int failed_moves = 0;
    bool initial_done = false;
    bool kept_start_image = false;
    std::string gave_up;  // why the run ended after the fault timeout (names the PV); empty otherwise
    Clock::time_point started = Clock::now();
    double motion_s = 0, acquisition_s = 0, optimizer_s = 0;
};

Run::Run(std::shared_ptr<const LoadedProblem> problem, Journal& journal, ControlPvs& pvs,
         const epics::Context& ca, std::shared_ptr<spdlog::logger> log, RunSettings settings, FireFn fire,
         StateFn state)
    : problem_(std::move(problem)),
      journal_(journal),
      pvs_(pvs),
      ca_(ca),
      log_(std::move(log)),
      settings_(std::move(settings)),
      fire_(std::move(fire)),
      state_(std::move(state)) {}

Run::~Run() {
    request_stop();
    if (thread_.joinable()) thread_.join();
}

void Run::start() {
    thread_ = std::thread([this] { body(); });
}

void Run::request_stop() {
    stop_ = true;
    std::lock_guard<std::mutex> lock(m_);
    if (instrument_) instrument_->stop_all();
}

bool Run::motors_idle() const {
    return !moving_ || finished_;
}

double Run::best_fitness() const {
    std::lock_guard<std::mutex> lock(m_);
    return best_fitness_;
}

std::string Run::outcome() const {
    std::lock_guard<std::mutex> lock(m_);
    return outcome_;
}

void Run::body() {
    std::string status = "stopped", message;
    try {
        execute();
        std::lock_guard<std::mutex> lock(m_);
        status = outcome_;
    } catch (const std::exception& e) {
        message = std::string("run failed: ") + e.what();
        log_->error("{} [{}Message]", message, pvs_.prefix());
        status = "failed";
        {
            std::lock_guard<std::mutex> lock(m_);
            outcome_ = status;
            if (instrument_) instrument_->stop_all();
        }
        moving_ = false;
        fire_(Trigger::Stop, message);
        fire_(Trigger::Halted, "every motor stopped after the failure");
        if (run_id_ > 0) {
            try {
                journal_.end_run(run_id_, status, message);
            } catch (const std::exception& je) {
                log_->error("journal: {}", je.what());
            }
        }
    }
    if (run_id_ > 0 && settings_.write_report) {
        try {
            const auto html = run_dir(settings_.data, run_id_) / "report.html";
            write_report(journal_, run_id_, html);
            log_->info("run {}: report {}", run_id_.load(), html.string());
        } catch (const std::exception& e) {
            log_->error("run {}: the report could not be written: {}", run_id_.load(), e.what());
        }
    }
    finished_ = true;
}

void Run::execute() {
    const config::Beamline& b = problem_->beamline;
    Loop L;
    {
        std::lock_guard<std::mutex> lock(m_);
        instrument_ = std::make_unique<Instrument>(ca_, b);
    }
    Instrument& inst = *instrument_;

    // After settings_.fault_timeout_s in Fault the run ends: the stop flag is raised, every motor
    // STOPped, and FaultTimeout leads through Stopping to Stopped; L.gave_up says why.
    const auto fault_timeout = std::chrono::duration<double>(settings_.fault_timeout_s);
    auto give_up = [&](const std::string& pv, Clock::time_point since) -> bool {
        if (settings_.fault_timeout_s <= 0 || Clock::now() - since < fault_timeout) return false;
        L.gave_up = (pv.empty() ? std::string("a PV") : pv) + " still disconnected after " +
                    fmt(settings_.fault_timeout_s) + " s (fault timeout); the run ends";
        stop_ = true;
        inst.stop_all();
        fire_(Trigger::FaultTimeout, L.gave_up);
        return true;
    };

    // Waits in Fault until every PV is back (or Stop, or the fault timeout), then re-checks in
    // Connecting.
    auto wait_fault = [&](const std::string& pv) -> bool {
        fire_(Trigger::Disconnected, pv + " disconnected; the run waits for it");
        const auto since = Clock::now();
        std::string missing = pv;
        for (;;) {
            if (stop_) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
            if (const std::string now = inst.disconnected_pv(); !now.empty()) {
                missing = now;
                if (give_up(missing, since)) return false;
                continue;
            }
            try {
                fire_(Trigger::Reconnected, pv + " is back; checking every PV");
                inst.connect();
                fire_(Trigger::Connected, "every PV connected; continuing the run");
                if (L.initial_done) fire_(Trigger::InitialDone, "initial samples were done before the fault");
                return true;
            } catch (const Error& e) {
                if (stop_) return false;
                log_->warn("reconnect: {}", e.what());
                fire_(Trigger::Disconnected, std::string("still waiting: ") + e.what());
                if (give_up(missing, since)) return false;
            }
        }
    };

    // Ends a run that gave up in Fault: motors were STOPped by give_up(); Stopped, with the PV named.
    auto finish_gave_up = [&] {
        fire_(Trigger::Halted, L.gave_up + "; every motor stopped");
        if (run_id_ > 0) journal_.end_run(run_id_, "failed", L.gave_up);
        log_->error("{} [{}Message]", L.gave_up, pvs_.prefix());
        std::lock_guard<std::mutex> lock(m_);
        outcome_ = "failed";
    };

    // Connecting: every motor, camera and detector, with its limits.
    const auto connecting_since = Clock::now();
    for (;;) {
        if (stop_) return;
        try {
            inst.connect();
            break;
        } catch (const Error& e) {
            if (stop_) return;
            const std::string pv = inst.disconnected_pv();
            fire_(Trigger::Disconnected, std::string("cannot connect: ") + e.what());
            while (!stop_) {
                if (give_up(pv.empty() ? e.what() : pv, connecting_since)) return finish_gave_up();
                std::this_thread::sleep_for(std::chrono::milliseconds(500));
                if (inst.disconnected_pv().empty() || pv.empty()) break;
            }
            if (stop_) return;
            if (give_up(pv.empty() ? e.what() : pv, connecting_since)) return finish_gave_up();
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
            fire_(Trigger::Reconnected, "retrying the connection");
        }
    }

    const Problem problem = config::to_problem(b);
    std::vector<std::string> dof_names, units, objectives;
    std::vector<double> lower, upper;
    for (const auto& d : b.dofs) {
        dof_names.push_back(d.name);
        units.push_back(d.units);
        lower.push_back(d.search.lo);
        upper.push_back(d.search.hi);
    }
    for (const auto& o : problem.objectives) objectives.push_back(o.name);
    pvs_.ensure_layout({b.prefix, dof_names, units, objectives, 0});

    if (settings_.resume_run) {
        const RunInfo info = journal_.run(*settings_.resume_run);
        if (info.config_hash != problem_->hash)
            log_->warn("run {}: the configuration changed since the run began; resuming with the new one",
                       info.id);
        run_id_ = info.id;
        L.snapshot = info.snapshot;
        L.agent = std::make_unique<Agent>(problem, config::to_agent_options(b, L.snapshot), L.snapshot);
        const auto samples = journal_.samples(info.id);
        std::vector<Observation> batch;
        int batch_no = -1;
        auto flush = [&] {
            if (!batch.empty()) L.agent->tell(batch);
            batch.clear();
        };
        int replayed = 0;
        pvs_.reset_history();
        for (const auto& s : samples) {
            if (s.phase == "best") continue;
            if (s.batch != batch_no) flush();
            batch_no = s.batch;
            Observation o;
            o.x = s.readbacks;
            for (const auto& [k, v] : s.outputs) o.outputs[k] = v;
            o.valid = s.valid;
            o.reason = s.reason;
            o.batch = s.batch;
            batch.push_back(std::move(o));
            ++replayed;
            if (s.valid && s.fitness && *s.fitness > L.best) L.best = *s.fitness, L.best_x = s.readbacks;
            L.iteration = s.batch + 1;
            pvs_.post_sample(s.fitness.value_or(NAN), L.best, dof_names, s.readbacks, L.best_x, {});
        }
        flush();
        // The replayed refits were journaled by the interrupted run.
        L.refits_journaled = L.agent->last_refit().count;
        evaluations_ = static_cast<int>(samples.size());
        L.kept_start_image = true;
        log_->info("run {}: resumed; {} samples replayed from {} (no initial sample repeated)", info.id,
                   replayed, journal_.path().string());
    } else {
        L.snapshot = inst.positions();
        RunInfo info;
        info.problem = problem_->name;
        info.config_path = problem_->path;
        info.config_text = problem_->text;
        info.config_files = problem_->files;
        info.config_hash = problem_->hash;
        info.dofs = dof_names;
        info.units = units;
        info.snapshot = L.snapshot;
        info.lower = lower;
        info.upper = upper;
        info.objectives = objectives;
        run_id_ = journal_.begin_run(info);
        pvs_.reset_history();
        L.agent = std::make_unique<Agent>(problem, config::to_agent_options(b, L.snapshot), L.snapshot);
        log_->info("run {}: {} ({}), snapshot {}", run_id_.load(), problem_->name, problem_->path,
                   point_text(b, L.snapshot));
    }
    pvs_.post_run(run_id_);
    journal_.record_event(run_id_, {0, "Connecting", "connected; snapshot " + point_text(b, L.snapshot)});
    fire_(Trigger::Connected, "every PV connected and within its limits");

    // The hyperparameters of a tell() that refit, every model in one transaction (like a sample).
    auto journal_refit = [&] {
        const RefitReport& r = L.agent->last_refit();
        if (r.count == L.refits_journaled) return;
        L.refits_journaled = r.count;
        std::vector<Refit> rows;
        const double t = unix_now();
        for (const ModelHyperparameters& m : r.models) {
            Refit row;
            row.run_id = run_id_;
            row.samples = m.observations;
            row.model = m.model;
            row.t = t;
            for (std::size_t i = 0; i < m.names.size() && i < m.values.size(); ++i)
                row.hyperparameters.emplace_back(m.names[i], m.values[i]);
            // Not hyperparameters, but what the fit reached: log p(y|theta) + log p(theta) (GPML Eq. 5.8).
            row.hyperparameters.emplace_back("fit_objective", m.objective);
            rows.push_back(std::move(row));
        }
        journal_.record_refits(rows);
    };

    const int q = std::max(1, b.agent.batch);
    const int budget = b.agent.max_evaluations;

    // Moves to x, verifies arrival, measures; journals the sample and returns it (nullopt when
    // the run was stopped before the sample was complete: nothing is recorded then).
    auto sample_at = [&](const std::vector<double>& x, const std::string& phase,
                         bool keep_frame) -> std::optional<Sample> {
        for (;;) {
            if (stop_) return std::nullopt;
            while (paused_ && !stop_) std::this_thread::sleep_for(std::chrono::milliseconds(50));
            if (stop_) return std::nullopt;
            if (const std::string pv = inst.disconnected_pv(); !pv.empty()) {
                if (!wait_fault(pv)) return std::nullopt;
                continue;
            }
            Sample s;
            s.run_id = run_id_;
            s.seq = evaluations_;
            s.batch = L.iteration;
            s.phase = phase;
            s.setpoints = x;
            s.t_requested = unix_now();
            const auto t0 = Clock::now();
            bool arrived = false;
            try {
                moving_ = true;
                s.readbacks = inst.move_to(x);
                moving_ = false;
                arrived = true;
            } catch (const LimitViolation& e) {
                moving_ = false;
                s.reason = e.what();
                log_->error("{}", e.what());
            } catch (const Error& e) {
                moving_ = false;
                if (stop_) return std::nullopt;
                if (const std::string pv = inst.disconnected_pv(); !pv.empty()) {
                    if (!wait_fault(pv)) return std::nullopt;
                    continue;  // the same point again
                }
                ++L.failed_moves;
                s.reason = std::string("arrival failed: ") + e.what();
                log_->warn("{} ({} of {} allowed)", s.reason, L.failed_moves, settings_.max_failed_moves);
            }
            s.t_arrived = unix_now();
            L.motion_s += std::chrono::duration<double>(Clock::now() - t0).count();
            if (arrived) {
                const auto t1 = Clock::now();
                try {
                    Measurement m = inst.measure(keep_frame);
                    s.outputs.assign(m.objectives.begin(), m.objectives.end());
                    s.image = m.image;
                    s.valid = m.valid;
                    s.reason = m.reason;
                    if (s.valid) {
                        const double f = L.agent->fitness_of(m.objectives);
                        if (std::isfinite(f))
                            s.fitness = f;
                        else
                            s.valid = false, s.reason = "fitness is not finite";
                    }
                    if (keep_frame && !m.frame.empty()) {
                        const std::string label = phase == "best" ? "best" : "start";
                        journal_.record_image(
                            run_id_, {label, m.width, m.height, encode_png(m.frame, m.width, m.height)});
                    }
                } catch (const Error& e) {
                    if (stop_) return std::nullopt;
                    if (const std::string pv = inst.disconnected_pv(); !pv.empty()) {
                        if (!wait_fault(pv)) return std::nullopt;
                        continue;
                    }
                    s.valid = false;
                    s.reason = std::string("measurement failed: ") + e.what();
                }
                L.acquisition_s += std::chrono::duration<double>(Clock::now() - t1).count();
            } else {
                s.readbacks = inst.positions();
            }
            s.t_measured = unix_now();
            journal_.record_sample(s);  // committed before anything else sees it
            ++evaluations_;
            if (s.valid && s.fitness && *s.fitness > L.best && phase != "best") {
                L.best = *s.fitness;
                L.best_x = s.readbacks;
                std::lock_guard<std::mutex> lock(m_);
                best_fitness_ = L.best;
            }
            std::map<std::string, double> last(s.outputs.begin(), s.outputs.end());
            pvs_.post_sample(s.fitness.value_or(NAN), L.best, dof_names, s.readbacks, L.best_x, last);
            const double per_eval = std::chrono::duration<double>(Clock::now() - L.started).count() /
                                    std::max(1, evaluations_.load());
            pvs_.post_progress(evaluations_, L.iteration,
                               per_eval * std::max(0, budget - evaluations_.load()));
            std::string outs;
            for (const auto& [k, v] : s.outputs) outs += (outs.empty() ? "" : ", ") + k + " " + fmt(v);
            if (s.valid)
                log_->info("sample {} (batch {}, {}): {} -> {}; fitness {} (best {}) [{}Evaluations]", s.seq,
                           s.batch, phase, point_text(b, s.readbacks), outs, fmt(*s.fitness), fmt(L.best),
                           pvs_.prefix());
            else
                log_->info("sample {} (batch {}, {}): {} -> invalid: {} [{}Evaluations]", s.seq, s.batch,
                           phase, point_text(b, s.readbacks), s.reason, pvs_.prefix());
            return s;
        }
    };

    std::string converged_message;
    while (!stop_) {
        const ConvergenceStatus c = L.agent->converged();
        if (c.converged) {
            converged_message = c.message;
            break;
        }
        if (L.failed_moves >= settings_.max_failed_moves) {
            const std::string why =
                std::to_string(L.failed_moves) + " moves failed to arrive; stopping the run";
            {
                std::lock_guard<std::mutex> lock(m_);
                outcome_ = "failed";
            }
            stop_ = true;
            inst.stop_all();
            fire_(Trigger::Stop, why);
            fire_(Trigger::Halted, "every motor stopped");
            journal_.end_run(run_id_, "failed", why);
            return;
        }
        while (paused_ && !stop_) std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (stop_) break;
        if (const std::string pv = inst.disconnected_pv(); !pv.empty()) {
            if (!wait_fault(pv)) break;
            continue;
        }
        const auto t0 = Clock::now();
        try {
            L.agent->set_current_position(inst.positions());
        } catch (const Error& e) {
            if (const std::string pv = inst.disconnected_pv(); !pv.empty() && wait_fault(pv)) continue;
            if (stop_) break;
            throw;
        }
        const auto points = L.agent->ask(q);
        L.optimizer_s += std::chrono::duration<double>(Clock::now() - t0).count();
        const bool initial = L.agent->last_ask().initial_design;
        if (!initial && !L.initial_done) {
            L.initial_done = true;
            fire_(Trigger::InitialDone,
                  "initial samples done (" + std::to_string(evaluations_) + "); Bayesian optimization");
        }
        std::vector<Observation> batch;
        for (const auto& x : points) {
            const bool keep = !L.kept_start_image;
            const auto s = sample_at(x, initial ? "init" : "optimize", keep);
            if (!s) break;
            if (keep) L.kept_start_image = true;
            Observation o;
            o.x = s->readbacks;
            for (const auto& [k, v] : s->outputs) o.outputs[k] = v;
            o.valid = s->valid;
            o.reason = s->reason;
            o.batch = s->batch;
            bool finite = true;
            for (double v : o.x) finite = finite && std::isfinite(v);
            if (finite) batch.push_back(std::move(o));
            if (L.failed_moves >= settings_.max_failed_moves) break;
        }
        if (!batch.empty()) {
            const auto t1 = Clock::now();
            L.agent->tell(batch);
            L.optimizer_s += std::chrono::duration<double>(Clock::now() - t1).count();
            journal_refit();
        }
        ++L.iteration;
    }

    auto finish_stopped = [&] {
        if (!L.gave_up.empty()) return finish_gave_up();  // no return move: a PV is missing
        if (settings_.return_on_stop && !L.snapshot.empty()) {
            log_->info("returning to the snapshot: {}", point_text(b, L.snapshot));
            try {
                moving_ = true;
                inst.move_to(L.snapshot);
            } catch (const Error& e) {
                log_->error("return to the snapshot failed: {}", e.what());
            }
            moving_ = false;
        }
        fire_(Trigger::Halted, "every motor stopped");
        journal_.end_run(run_id_, "stopped",
                         "stopped by the operator after " + std::to_string(evaluations_) + " samples");
        std::lock_guard<std::mutex> lock(m_);
        outcome_ = "stopped";
    };
    if (stop_) return finish_stopped();

    // The final move: the best point under the model (or the snapshot, or stay), readback-confirmed.
    fire_(Trigger::Converge, converged_message);
    std::optional<std::vector<double>> target;
    std::string where;
    switch (b.agent.after) {
        case config::AfterConvergence::best:
            target = L.agent->best().x;
            where = "the best point";
            break;
        case config::AfterConvergence::start:
            target = L.snapshot;
            where = "the snapshot";
            break;
        case config::AfterConvergence::stay:
            where = "the last sample (stay)";
            break;
    }
    if (target) {
        const auto s = sample_at(*target, "best", true);
        if (!s) return finish_stopped();
        log_->info("at {}: {} (target {}){}", where, point_text(b, s->readbacks), point_text(b, *target),
                   s->fitness ? "; fitness " + fmt(*s->fitness) : "");
    }
    const std::string summary = converged_message + "; " + std::to_string(evaluations_) +
                                " samples, best fitness " + fmt(L.best) + "; at " + where;
    fire_(Trigger::Arrived, summary);
    journal_.end_run(run_id_, "converged", summary);
    log_->info("run {}: wall {} s, motion {} s, acquisition {} s, optimizer {} s", run_id_.load(),
               fmt(std::chrono::duration<double>(Clock::now() - L.started).count()), fmt(L.motion_s),
               fmt(L.acquisition_s), fmt(L.optimizer_s));
    std::lock_guard<std::mutex> lock(m_);
    outcome_ = "converged";
}

}  // namespace alignd::daemon
