#include "daemon/journal/export.h"

#include "daemon/journal/json.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace alignd::daemon {
namespace {

std::string number(double v) {
    if (!std::isfinite(v)) return "";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string json_number(double v) {
    return std::isfinite(v) ? number(v) : "null";
}

// RFC 4180: quote a field that holds a comma, quote or line break.
std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string json_named(const Named& values) {
    std::string out = "{";
    for (std::size_t i = 0; i < values.size(); ++i)
        out += (i ? "," : "") + json_string(values[i].first) + ":" + json_number(values[i].second);
    return out + "}";
}

std::string json_array(const std::vector<double>& v) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + json_number(v[i]);
    return out + "]";
}

double lookup(const Named& values, const std::string& name) {
    for (const auto& [k, v] : values)
        if (k == name) return v;
    return std::nan("");
}

std::vector<std::string> names_in_order(const std::vector<Sample>& samples, Named Sample::*field) {
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (const auto& s : samples)
        for (const auto& [k, v] : s.*field)
            if (seen.insert(k).second) out.push_back(k);
    return out;
}

}  // namespace

std::string export_csv(const Journal& journal, std::int64_t run_id) {
    const RunInfo run = journal.run(run_id);
    const auto samples = journal.samples(run_id);
    const auto outputs = names_in_order(samples, &Sample::outputs);
    const auto image = names_in_order(samples, &Sample::image);
    std::ostringstream os;
    os << "seq,batch,phase,valid,reason,fitness,t_requested,t_arrived,t_measured";
    for (const auto& d : run.dofs) os << "," << csv_field("setpoint:" + d);
    for (const auto& d : run.dofs) os << "," << csv_field("readback:" + d);
    for (const auto& n : outputs) os << "," << csv_field("output:" + n);
    for (const auto& n : image) os << "," << csv_field("image:" + n);
    os << "\n";
    for (const auto& s : samples) {
        os << s.seq << "," << s.batch << "," << csv_field(s.phase) << "," << (s.valid ? 1 : 0) << ","
           << csv_field(s.reason) << "," << (s.fitness ? number(*s.fitness) : "") << ","
           << number(s.t_requested) << "," << number(s.t_arrived) << "," << number(s.t_measured);
        for (std::size_t i = 0; i < run.dofs.size(); ++i)
            os << "," << (i < s.setpoints.size() ? number(s.setpoints[i]) : "");
        for (std::size_t i = 0; i < run.dofs.size(); ++i)
            os << "," << (i < s.readbacks.size() ? number(s.readbacks[i]) : "");
        for (const auto& n : outputs) os << "," << number(lookup(s.outputs, n));
        for (const auto& n : image) os << "," << number(lookup(s.image, n));
        os << "\n";
    }
    return os.str();
}

std::string export_json(const Journal& journal, std::int64_t run_id) {
    const RunInfo run = journal.run(run_id);
    std::ostringstream os;
    os << "{\"run\":{\"id\":" << run.id << ",\"problem\":" << json_string(run.problem)
       << ",\"config_path\":" << json_string(run.config_path)
       << ",\"config_hash\":" << json_string(run.config_hash)
       << ",\"config_text\":" << json_string(run.config_text) << ",\"config_files\":[";
    for (std::size_t i = 0; i < run.config_files.size(); ++i)
        os << (i ? "," : "") << "{\"path\":" << json_string(run.config_files[i].path)
           << ",\"text\":" << json_string(run.config_files[i].text) << "}";
    os << "],\"started\":" << json_number(run.started) << ",\"ended\":" << json_number(run.ended)
       << ",\"status\":" << json_string(run.status) << ",\"message\":" << json_string(run.message)
       << ",\"dofs\":[";
    for (std::size_t i = 0; i < run.dofs.size(); ++i)
        os << (i ? "," : "") << "{\"name\":" << json_string(run.dofs[i])
           << ",\"units\":" << json_string(run.units[i]) << ",\"snapshot\":" << json_number(run.snapshot[i])
           << ",\"lower\":" << json_number(run.lower[i]) << ",\"upper\":" << json_number(run.upper[i]) << "}";
    os << "]},\n\"samples\":[";
    const auto samples = journal.samples(run_id);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const auto& s = samples[i];
        os << (i ? ",\n" : "\n") << "{\"seq\":" << s.seq << ",\"batch\":" << s.batch
           << ",\"phase\":" << json_string(s.phase) << ",\"valid\":" << (s.valid ? "true" : "false")
           << ",\"reason\":" << json_string(s.reason)
           << ",\"fitness\":" << (s.fitness ? json_number(*s.fitness) : "null")
           << ",\"setpoints\":" << json_array(s.setpoints) << ",\"readbacks\":" << json_array(s.readbacks)
           << ",\"outputs\":" << json_named(s.outputs) << ",\"image\":" << json_named(s.image)
           << ",\"t_requested\":" << json_number(s.t_requested)
           << ",\"t_arrived\":" << json_number(s.t_arrived) << ",\"t_measured\":" << json_number(s.t_measured)
           << "}";
    }
    os << "],\n\"refits\":[";
    const auto refits = journal.refits(run_id);
    for (std::size_t i = 0; i < refits.size(); ++i)
        os << (i ? ",\n" : "\n") << "{\"samples\":" << refits[i].samples
           << ",\"model\":" << json_string(refits[i].model) << ",\"t\":" << json_number(refits[i].t)
           << ",\"hyperparameters\":" << json_named(refits[i].hyperparameters) << "}";
    os << "],\n\"events\":[";
    const auto events = journal.events(run_id);
    for (std::size_t i = 0; i < events.size(); ++i)
        os << (i ? ",\n" : "\n") << "{\"t\":" << json_number(events[i].t)
           << ",\"state\":" << json_string(events[i].state)
           << ",\"message\":" << json_string(events[i].message) << "}";
    os << "]}\n";
    return os.str();
}

}  // namespace alignd::daemon
