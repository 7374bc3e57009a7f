// The ask/tell protocol over JSON lines. The configuration needs only dofs, objectives and agent;
// the driver reports measured outputs by objective name or by the names the objectives' from:
// expressions use (cam.flux, i0, ...), and config::assess() turns them into objective values and
// validity exactly as the daemon does.
#include "daemon/cmd_ask_tell.h"

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "config/problem.h"
#include "core/agent/agent.h"

namespace alignd::daemon {
namespace {

using nlohmann::json;

json number(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

// A request field that is not what it should be.
[[noreturn]] void bad(const std::string& message) {
    throw InvalidInput(message);
}

std::map<std::string, double> numbers(const json& j, const std::string& what) {
    if (!j.is_object()) bad(what + " must be an object of name: number");
    std::map<std::string, double> out;
    for (const auto& [k, v] : j.items()) {
        if (!v.is_number()) bad(what + "." + k + " must be a number");
        out[k] = v.get<double>();
    }
    return out;
}

}  // namespace

struct AskTellSession::Impl {
    config::Beamline beamline;
    Agent agent;

    explicit Impl(config::Beamline b)
        : beamline(std::move(b)),
          agent(config::to_problem(beamline),
                config::to_agent_options(beamline, config::search_centre(beamline)),
                config::search_centre(beamline)) {}

    json named(const std::vector<double>& x) const {
        json out = json::object();
        for (std::size_t i = 0; i < beamline.dofs.size() && i < x.size(); ++i)
            out[beamline.dofs[i].name] = number(x[i]);
        return out;
    }

    json ask(const json& q) {
        int n = beamline.agent.batch;
        if (q.is_number_integer()) {
            n = q.get<int>();
        } else if (!q.is_boolean() || !q.get<bool>()) {
            bad("\"ask\" takes a positive whole number of points (or true for the configured batch)");
        }
        if (n < 1 || n > 1000)
            bad("\"ask\" takes a number of points between 1 and 1000, not " + std::to_string(n));
        json points = json::array();
        for (const auto& p : agent.ask(n)) points.push_back(named(p));
        json out{{"points", points}};
        if (agent.last_ask().fallback) out["note"] = agent.last_ask().note;
        return out;
    }

    Observation observation(const json& item, std::size_t index) {
        const std::string where = "tell[" + std::to_string(index) + "]";
        if (!item.is_object())
            bad(where + " must be an object {\"x\": {...}, \"y\": {...}, \"valid\": true}");
        for (const auto& [k, v] : item.items())
            if (k != "x" && k != "y" && k != "valid" && k != "reason")
                bad(where + " has an unknown key \"" + k + "\"; the keys are x, y, valid, reason");
        if (!item.contains("x")) bad(where + " has no \"x\" (the DOF positions)");
        std::map<std::string, double> x = numbers(item["x"], where + ".x");
        // Inactive DOFs stay where they are: the driver need not report them.
        for (std::size_t i = 0; i < beamline.dofs.size(); ++i)
            if (!beamline.dofs[i].active && !x.count(beamline.dofs[i].name))
                x[beamline.dofs[i].name] = agent.current_position()[i];
        bool valid = true;
        if (item.contains("valid")) {
            if (!item["valid"].is_boolean()) bad(where + ".valid must be true or false");
            valid = item["valid"].get<bool>();
        }
        std::string reason;
        if (item.contains("reason")) {
            if (!item["reason"].is_string()) bad(where + ".reason must be a string");
            reason = item["reason"].get<std::string>();
        }
        const std::map<std::string, double> y =
            item.contains("y") ? numbers(item["y"], where + ".y") : std::map<std::string, double>{};
        config::Assessment a;
        if (valid) {
            a = config::assess(beamline, y);  // throws naming a missing output
        } else {
            a.valid = false;
        }
        if (!reason.empty()) a.reason = reason + (a.reason.empty() ? "" : "; " + a.reason);
        Observation obs =
            valid ? config::to_observation(beamline, x, a) : config::to_observation(beamline, x, [&] {
                config::Assessment empty = a;
                for (const auto& o : beamline.objectives) empty.values[o.name] = std::nan("");
                return empty;
            }());
        if (!obs.valid) obs.outputs.clear();
        obs.valid = a.valid;
        obs.reason = a.reason;
        return obs;
    }

    json tell(const json& t) {
        std::vector<Observation> batch;
        if (t.is_array()) {
            for (std::size_t i = 0; i < t.size(); ++i) batch.push_back(observation(t[i], i));
        } else {
            batch.push_back(observation(t, 0));
        }
        if (batch.empty()) bad("\"tell\" got an empty list");
        agent.tell(batch);  // all or nothing: an InvalidInput records none of them
        return {{"ok", batch.size()}};
    }

    json best() const {
        const BestPoint b = agent.best();
        if (b.index < 0)
            return {{"x", nullptr}, {"fitness", nullptr}, {"posterior_mean", nullptr}, {"index", -1}};
        return {{"x", named(b.x)},
                {"fitness", number(b.fitness)},
                {"posterior_mean", number(b.posterior_mean)},
                {"index", b.index}};
    }

    json state() const {
        const ConvergenceStatus c = agent.converged();
        return {{"evaluations", agent.num_observations()},
                {"batches", agent.num_batches()},
                {"converged", c.converged},
                {"reason", to_string(c.reason)},
                {"message", c.message}};
    }
};

AskTellSession::AskTellSession(config::Beamline beamline)
    : impl_(std::make_unique<Impl>(std::move(beamline))) {}
AskTellSession::~AskTellSession() = default;

std::string AskTellSession::handle(const std::string& line) {
    json request;
    try {
        request = json::parse(line);
    } catch (const json::parse_error& e) {
        return json{{"error", std::string("not a JSON line: ") + e.what()}}.dump();
    }
    try {
        if (!request.is_object() || request.size() != 1)
            bad("a request is an object with one key: ask, tell, best or state");
        // Copy the key out of the iterator: a structured binding to *items().begin() refers into a
        // temporary proxy (ASan: stack-use-after-scope).
        const auto first = request.begin();
        const std::string key = first.key();
        const json& value = first.value();
        json answer;
        if (key == "ask")
            answer = impl_->ask(value);
        else if (key == "tell")
            answer = impl_->tell(value);
        else if (key == "best")
            answer = impl_->best();
        else if (key == "state")
            answer = impl_->state();
        else
            bad("unknown request \"" + key + "\"; the requests are ask, tell, best and state");
        return answer.dump();
    } catch (const std::exception& e) {
        // The session survives any bad request: the agent's tell() records nothing when it throws.
        return json{{"error", e.what()}}.dump();
    }
}

int cmd_ask_tell(const std::vector<std::string>& args) {
    config::LoadOptions load = config::LoadOptions::from_env();
    load.mode = config::LoadOptions::Mode::ask_tell;
    std::string file;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& s = args[i];
        const bool has_value = i + 1 < args.size();
        if ((s == "--config" || s == "-c") && has_value) {
            file = args[++i];
        } else if ((s == "-m" || s == "--macro") && has_value) {
            config::parse_macro_argument(args[++i], load.macros);
        } else if (s.rfind("-m", 0) == 0 && s.size() > 2 && s[2] != '-') {
            config::parse_macro_argument(s.substr(2), load.macros);
        } else {
            std::cerr << "alignd ask-tell: unexpected argument '" << s
                      << "'; usage: alignd ask-tell --config CONFIG [-m NAME=VALUE]...\n";
            return 2;
        }
    }
    if (file.empty()) {
        std::cerr << "alignd ask-tell: usage: alignd ask-tell --config CONFIG [-m NAME=VALUE]...\n";
        return 2;
    }
    config::Beamline beamline;
    try {
        beamline = config::load_file(file, load);
    } catch (const config::ConfigError& e) {
        for (const auto& d : e.diagnostics()) std::cerr << d.str() << "\n";
        return 1;
    }
    AskTellSession session(std::move(beamline));
    std::cerr << "alignd ask-tell: " << file << ": serving JSON lines on stdin\n";
    std::string line;
    while (std::getline(std::cin, line)) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::cout << session.handle(line) << std::endl;  // flushed: the driver waits for each line
    }
    return 0;
}

}  // namespace alignd::daemon
