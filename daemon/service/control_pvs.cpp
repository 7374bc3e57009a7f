#include "daemon/service/control_pvs.h"

#include <cmath>

namespace alignd::daemon {
namespace {

using epics::NativeType;
using epics::SharedPV;

std::string origin_of(const epics::PutOperation& op) {
    return op.host().empty() ? std::string("an unnamed host")
                             : op.host() + (op.user().empty() ? "" : " (" + op.user() + ")");
}

std::vector<std::uint8_t> chars(const std::string& s, std::size_t max) {
    std::vector<std::uint8_t> v(s.begin(),
                                s.begin() + static_cast<std::ptrdiff_t>(std::min(s.size(), max - 1)));
    v.push_back(0);
    return v;
}

}  // namespace

void CommandQueue::push(Command c) {
    {
        std::lock_guard<std::mutex> lock(m_);
        q_.push_back(std::move(c));
    }
    cv_.notify_one();
}

std::optional<Command> CommandQueue::pop(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_for(lock, timeout, [&] { return !q_.empty(); })) return std::nullopt;
    Command c = std::move(q_.front());
    q_.pop_front();
    return c;
}

ControlPvs::ControlPvs(epics::Server& server, const std::string& prefix,
                       const std::vector<std::string>& write_hosts, CommandQueue& commands, int history)
    : server_(server),
      prefix_(prefix),
      commands_(commands),
      history_(static_cast<std::size_t>(std::max(1, history))) {
    write_access_.write_hosts = write_hosts;
    const epics::Access read_only{true, {}};
    auto command = [&](const std::string& name, Command::Kind kind) {
        SharedPV p(NativeType::Long, 1, std::int32_t{0}, {}, write_access_);
        p.on_put([this, kind, name](epics::PutOperation op) {
            if (op.value().as_double() != 0) commands_.push({kind, -1, origin_of(op)});
            op.complete();
        });
        add(name, p);
    };
    command("Start", Command::Kind::Start);
    command("Stop", Command::Kind::Stop);
    command("Pause", Command::Kind::Pause);
    command("Resume", Command::Kind::Resume);

    epics::Metadata state_meta;
    state_meta.enum_strings = state_names();
    add("State", SharedPV(NativeType::Enum, 1, std::int32_t{0}, state_meta, read_only));
    add("Message", SharedPV(NativeType::String, 1, std::string("alignd starting"), {}, read_only));
    add("LongMessage", SharedPV(NativeType::Char, 512, chars("alignd starting", 512), {}, read_only));

    SharedPV config(NativeType::Enum, 1, std::int32_t{0}, {}, write_access_);
    config.on_put([this](epics::PutOperation op) {
        commands_.push({Command::Kind::SelectConfig, op.value().as_int(), origin_of(op)});
        op.complete();
    });
    add("Config", config);
    add("ConfigName", SharedPV(NativeType::String, 1, std::string(), {}, read_only));
    for (const char* n : {"Run", "Evaluations", "Iteration", "Heartbeat", "Paused"})
        add(n, SharedPV(NativeType::Long, 1, std::int32_t{0}, {}, read_only));
    epics::Metadata fit;
    fit.precision = 4;
    add("Fitness", SharedPV(NativeType::Double, 1, std::nan(""), fit, read_only));
    add("BestFitness", SharedPV(NativeType::Double, 1, std::nan(""), fit, read_only));
    epics::Metadata eta;
    eta.units = "s";
    eta.precision = 0;
    add("ETA", SharedPV(NativeType::Double, 1, 0.0, eta, read_only));
    add("FitnessHistory", SharedPV(NativeType::Double, history_, std::vector<double>{}, fit, read_only));
    add("BestFitnessHistory", SharedPV(NativeType::Double, history_, std::vector<double>{}, fit, read_only));
    add("DofNames", SharedPV(NativeType::String, 16, std::vector<std::string>{}, {}, read_only));
    add("DofCurrent", SharedPV(NativeType::Double, 16, std::vector<double>{}, fit, read_only));
    add("DofBest", SharedPV(NativeType::Double, 16, std::vector<double>{}, fit, read_only));
}

void ControlPvs::add(const std::string& relative, SharedPV p) {
    server_.add(prefix_ + relative, p);
    pvs_.emplace(relative, p);
}

SharedPV& ControlPvs::pv(const std::string& relative) {
    return pvs_.at(relative);
}

void ControlPvs::ensure_layout(const PvLayout& layout) {
    const epics::Access read_only{true, {}};
    for (std::size_t i = 0; i < layout.dofs.size(); ++i) {
        epics::Metadata m;
        m.units = i < layout.dof_units.size() ? layout.dof_units[i] : "";
        m.precision = 5;
        for (const char* suffix : {":Current", ":Best"}) {
            const std::string rel = layout.dofs[i] + suffix;
            if (!pvs_.count(rel)) add(rel, SharedPV(NativeType::Double, 1, std::nan(""), m, read_only));
        }
    }
    for (const auto& o : layout.objectives) {
        epics::Metadata m;
        m.precision = 4;
        if (!pvs_.count(o + ":Last"))
            add(o + ":Last", SharedPV(NativeType::Double, 1, std::nan(""), m, read_only));
    }
}

void ControlPvs::set_problems(const std::vector<std::string>& names, int selected) {
    epics::Metadata m;
    for (const auto& n : names) m.enum_strings.push_back(n.substr(0, 25));
    if (m.enum_strings.size() > 16) m.enum_strings.resize(16);
    auto& config = pv("Config");
    config.set_metadata(m);
    config.post(std::int32_t{selected});
    pv("ConfigName")
        .post(names.empty() ? std::string() : names.at(static_cast<std::size_t>(selected)).substr(0, 39));
}

void ControlPvs::select_problem(int index, const std::vector<std::string>& dofs) {
    pv("Config").post(std::int32_t{index});
    pv("DofNames")
        .post(std::vector<std::string>(
            dofs.begin(),
            dofs.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(dofs.size(), 16))));
}

void ControlPvs::post_state(State s) {
    pv("State").post(static_cast<std::int32_t>(s));
}

void ControlPvs::post_message(const std::string& message) {
    pv("Message").post(message.substr(0, 39));
    pv("LongMessage").post(chars(message, 512));
}

void ControlPvs::post_run(std::int64_t run) {
    pv("Run").post(static_cast<std::int32_t>(run));
}

void ControlPvs::post_progress(int evaluations, int iteration, double eta_seconds) {
    pv("Evaluations").post(std::int32_t{evaluations});
    pv("Iteration").post(std::int32_t{iteration});
    pv("ETA").post(eta_seconds);
}

void ControlPvs::post_sample(double fitness, double best_fitness, const std::vector<std::string>& dofs,
                             const std::vector<double>& current, const std::vector<double>& best,
                             const std::map<std::string, double>& objectives) {
    std::vector<double> fh, bh;
    {
        std::lock_guard<std::mutex> lock(m_);
        if (fitness_history_.size() >= history_) {
            fitness_history_.erase(fitness_history_.begin());
            best_history_.erase(best_history_.begin());
        }
        fitness_history_.push_back(fitness);
        best_history_.push_back(best_fitness);
        fh = fitness_history_;
        bh = best_history_;
    }
    if (std::isfinite(fitness)) pv("Fitness").post(fitness);
    if (std::isfinite(best_fitness)) pv("BestFitness").post(best_fitness);
    pv("FitnessHistory").post(std::move(fh));
    pv("BestFitnessHistory").post(std::move(bh));
    for (std::size_t i = 0; i < dofs.size(); ++i) {
        if (i < current.size()) pvs_.at(dofs[i] + ":Current").post(current[i]);
        if (i < best.size()) pvs_.at(dofs[i] + ":Best").post(best[i]);
    }
    const auto n = std::min<std::size_t>(16, dofs.size());
    pv("DofCurrent")
        .post(std::vector<double>(
            current.begin(), current.begin() + static_cast<std::ptrdiff_t>(std::min(n, current.size()))));
    pv("DofBest").post(std::vector<double>(
        best.begin(), best.begin() + static_cast<std::ptrdiff_t>(std::min(n, best.size()))));
    for (const auto& [name, value] : objectives) {
        const auto it = pvs_.find(name + ":Last");
        if (it != pvs_.end()) it->second.post(value);
    }
}

void ControlPvs::reset_history() {
    {
        std::lock_guard<std::mutex> lock(m_);
        fitness_history_.clear();
        best_history_.clear();
    }
    pv("FitnessHistory").post(std::vector<double>{});
    pv("BestFitnessHistory").post(std::vector<double>{});
    pv("Fitness").post(std::nan(""));
    pv("BestFitness").post(std::nan(""));
}

void ControlPvs::post_paused(bool paused) {
    pv("Paused").post(std::int32_t{paused ? 1 : 0});
}

void ControlPvs::beat() {
    std::int32_t n;
    {
        std::lock_guard<std::mutex> lock(m_);
        n = ++heartbeat_;
    }
    pv("Heartbeat").post(n);
}

std::vector<std::string> ControlPvs::names() const {
    std::vector<std::string> out;
    for (const auto& [rel, p] : pvs_) out.push_back(prefix_ + rel);
    return out;
}

}  // namespace alignd::daemon
