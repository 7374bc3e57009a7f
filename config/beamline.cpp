// Reading and validating a beamline definition. Every check reports into one list and carries
// on, so that the operator sees all problems of a file at once.
#include "config/beamline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "config/suggest.h"
#include "config/tree.h"
#include "core/imaging/options.h"

namespace alignd::config {
namespace fs = std::filesystem;
using detail::Node;

const std::vector<std::string>& camera_outputs() {
    static const std::vector<std::string> names{
        "flux",          "peak",     "centroid_x",  "centroid_y",  "sigma_x",        "sigma_y",
        "covariance_xy", "sigma_xy", "fit_sigma_x", "fit_sigma_y", "fit_centroid_x", "fit_centroid_y",
        "background",    "noise",    "snr",         "beam_pixels", "spots"};
    return names;
}

const std::vector<std::string>& acquisition_names() {
    static const std::vector<std::string> names{"ei", "logei", "pi", "ucb", "em"};
    return names;
}

namespace {

std::string join(const std::vector<std::string>& words, const std::string& sep = ", ") {
    std::string s;
    for (const auto& w : words) s += (s.empty() ? "" : sep) + w;
    return s;
}

bool is_identifier(const std::string& s) {
    if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
    return std::all_of(s.begin(), s.end(),
                       [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// Everything one load needs: where findings go and what mode we validate for.
struct Ctx {
    std::vector<Diagnostic>& diagnostics;
    LoadOptions::Mode mode;
    fs::path dir;  // of the main file, for relative paths
    void error(const Location& where, std::string message) {
        diagnostics.push_back({where, std::move(message)});
    }
    bool daemon() const { return mode == LoadOptions::Mode::daemon; }
};

// One YAML mapping being read: looks keys up, converts and checks their values, and at the
// end reports every key that no one asked for, with the nearest valid key as a suggestion.
class Fields {
public:
    Fields(Ctx& ctx, const Node& node, std::string what, std::vector<std::string> keys)
        : ctx_(ctx), node_(node), what_(std::move(what)), keys_(std::move(keys)) {}
    Fields(const Fields&) = delete;
    ~Fields() {
        if (!node_.is_map()) return;
        for (const auto& [key, value] : node_.entries) {
            if (std::find(keys_.begin(), keys_.end(), key.text) != keys_.end()) continue;
            const std::string near = detail::nearest(key.text, keys_);
            ctx_.error(key.where, "unknown key '" + key.text + "' in " + what_ + "; " +
                                      (near.empty() ? "the valid keys are " + join(keys_)
                                                    : "did you mean '" + near + "'?"));
        }
    }
    const std::string& what() const { return what_; }
    const Node& node() const { return node_; }
    void rename(std::string what) { what_ = std::move(what); }

    const Node* get(const std::string& key) const {
        const Node* n = node_.find(key);
        return n && !n->is_null() ? n : nullptr;
    }
    bool has(const std::string& key) const { return get(key) != nullptr; }
    // Reports a missing key with `hint`, the sentence saying what to add.
    const Node* require(const std::string& key, const std::string& hint) const {
        const Node* n = get(key);
        if (!n) ctx_.error(node_.where, what_ + " has no '" + key + "'; " + hint);
        return n;
    }
    std::string label(const std::string& key) const { return "'" + key + "' in " + what_; }

    std::optional<std::string> text(const std::string& key) const {
        const Node* n = get(key);
        if (!n) return std::nullopt;
        if (!n->is_scalar()) {
            ctx_.error(n->where,
                       label(key) + " must be text, not " + n->describe() + "; write " + key + ": VALUE");
            return std::nullopt;
        }
        return n->text;
    }
    std::optional<double> number(const std::string& key, const std::string& constraint = {}) const {
        const Node* n = get(key);
        return n ? to_number(*n, label(key), constraint) : std::nullopt;
    }
    std::optional<long long> integer(const std::string& key, long long min) const {
        const Node* n = get(key);
        return n ? to_integer(*n, label(key), min) : std::nullopt;
    }
    std::optional<bool> boolean(const std::string& key) const {
        const Node* n = get(key);
        if (!n) return std::nullopt;
        if (n->is_scalar() && !n->quoted) {
            if (n->text == "true" || n->text == "yes") return true;
            if (n->text == "false" || n->text == "no") return false;
        }
        ctx_.error(n->where, label(key) + " must be true or false, not " + n->describe());
        return std::nullopt;
    }
    std::optional<std::string> choice(const std::string& key, const std::vector<std::string>& options) const {
        const Node* n = get(key);
        if (!n) return std::nullopt;
        if (n->is_scalar() && std::find(options.begin(), options.end(), n->text) != options.end())
            return n->text;
        const std::string near = n->is_scalar() ? detail::nearest(n->text, options) : std::string();
        ctx_.error(n->where, label(key) + " must be one of " + join(options) + ", not " + n->describe() +
                                 (near.empty() ? "" : "; did you mean '" + near + "'?"));
        return std::nullopt;
    }
    // [low, high] with low < high; `infinite` admits .inf and -.inf for one-sided bounds.
    std::optional<Interval> interval(const std::string& key, bool infinite = false) const {
        const Node* n = get(key);
        return n ? to_interval(*n, label(key), infinite) : std::nullopt;
    }

    std::optional<double> to_number(const Node& n, const std::string& label,
                                    const std::string& constraint = {}, bool infinite = false) const {
        std::optional<double> v;
        if (n.is_scalar() && !n.quoted && !n.text.empty()) {
            const std::string& t = n.text;
            if (infinite && (t == ".inf" || t == "+.inf" || t == ".Inf"))
                v = HUGE_VAL;
            else if (infinite && (t == "-.inf" || t == "-.Inf"))
                v = -HUGE_VAL;
            else {
                char* end = nullptr;
                const double d = std::strtod(t.c_str(), &end);
                if (end == t.c_str() + t.size() && std::isfinite(d)) v = d;
            }
        }
        if (!v) {
            ctx_.error(n.where,
                       label + " must be a number, not " + n.describe() + "; write a plain number like 0.5");
            return std::nullopt;
        }
        if ((constraint == "positive" && !(*v > 0)) || (constraint == "non-negative" && !(*v >= 0))) {
            ctx_.error(n.where, label + " must be " + constraint + ", not " + n.text);
            return std::nullopt;
        }
        return v;
    }
    std::optional<long long> to_integer(const Node& n, const std::string& label, long long min) const {
        if (n.is_scalar() && !n.quoted && !n.text.empty()) {
            char* end = nullptr;
            const long long v = std::strtoll(n.text.c_str(), &end, 10);
            if (end == n.text.c_str() + n.text.size()) {
                if (v >= min) return v;
                ctx_.error(n.where, label + " must be at least " + std::to_string(min) + ", not " + n.text);
                return std::nullopt;
            }
        }
        ctx_.error(n.where, label + " must be a whole number, not " + n.describe());
        return std::nullopt;
    }
    std::optional<Interval> to_interval(const Node& n, const std::string& label, bool infinite) const {
        if (!n.is_sequence() || n.items.size() != 2) {
            ctx_.error(n.where,
                       label + " must be a list of two numbers [low, high], not " +
                           (n.is_sequence() ? "a list of " + std::to_string(n.items.size()) : n.describe()));
            return std::nullopt;
        }
        const auto lo = to_number(n.items[0], label + " (low end)", {}, infinite);
        const auto hi = to_number(n.items[1], label + " (high end)", {}, infinite);
        if (!lo || !hi) return std::nullopt;
        if (!(*lo < *hi)) {
            ctx_.error(n.where, label + " is [" + n.items[0].text + ", " + n.items[1].text +
                                    "], but its low end must be below its high end; swap or fix the numbers");
            return std::nullopt;
        }
        return Interval{*lo, *hi};
    }

private:
    Ctx& ctx_;
    const Node& node_;
    std::string what_;
    std::vector<std::string> keys_;
};

// A list section's elements, each of which must be a mapping.
std::vector<const Node*> mappings(Ctx& ctx, const Node* section, const std::string& name,
                                  const std::string& example) {
    std::vector<const Node*> out;
    if (!section) return out;
    if (!section->is_sequence()) {
        ctx.error(section->where, name + ": must be a list (each item starting with '- '), not " +
                                      section->describe() + "; write " + name + ":\n  - " + example);
        return out;
    }
    for (const auto& item : section->items) {
        if (item.is_map())
            out.push_back(&item);
        else
            ctx.error(item.where, "each item of " + name + ": must be a mapping like {" + example +
                                      "}, not " + item.describe());
    }
    return out;
}

// The name of a list item: required, an identifier, unique within `seen`.
std::string item_name(Ctx& ctx, Fields& f, const std::string& kind, std::size_t index,
                      std::map<std::string, Location>& seen) {
    f.rename(kind + " #" + std::to_string(index + 1));
    const Node* n = f.require("name", "give it name: NAME (letters, digits and _)");
    const auto name = f.text("name");
    if (!n || !name) return {};
    if (!is_identifier(*name)) {
        ctx.error(n->where,
                  kind + " name '" + *name +
                      "' must be letters, digits and _ and start with a letter (it names PVs and appears "
                      "in expressions); rename it");
    }
    if (auto it = seen.find(*name); it != seen.end()) {
        ctx.error(n->where, kind + " name '" + *name + "' is used twice (first at " + it->second.str() +
                                "); give each " + kind + " its own name");
    } else {
        seen[*name] = n->where;
    }
    f.rename(kind + " '" + *name + "'");
    return *name;
}

Dof read_dof(Ctx& ctx, const Node& node, std::size_t index, std::map<std::string, Location>& seen) {
    Fields f(ctx, node, "dof",
             {"name", "motor", "setpoint", "readback", "search", "limits", "units", "active", "group",
              "backlash", "approach", "max_step", "tolerance", "settle", "speed"});
    Dof d;
    d.where = node.where;
    d.name = item_name(ctx, f, "dof", index, seen);
    d.motor = f.text("motor").value_or("");
    d.setpoint = f.text("setpoint").value_or("");
    d.readback = f.text("readback").value_or("");
    if (f.has("motor") && (f.has("setpoint") || f.has("readback"))) {
        ctx.error(f.get("motor")->where,
                  f.what() +
                      " has both motor: and setpoint:/readback:; use motor: for a motor "
                      "record or setpoint:/readback: for plain PVs, not both");
    } else if (f.has("readback") && !f.has("setpoint")) {
        ctx.error(f.get("readback")->where, f.what() +
                                                " has readback: but no setpoint:; add setpoint: PV (the PV "
                                                "written to move it)");
    } else if (ctx.daemon() && !f.has("motor") && !f.has("setpoint")) {
        ctx.error(node.where, f.what() +
                                  " has no PV; add motor: RECORD (a motor record) or setpoint: PV and "
                                  "readback: PV");
    }
    f.require("search", "add search: [low, high], the range the optimizer may explore, in the DOF's units");
    const auto search = f.interval("search");
    if (search) d.search = *search;
    if (ctx.daemon()) f.require("limits", "add limits: [low, high], the hard limits no move may exceed");
    const auto limits = f.interval("limits");
    d.limits = limits.value_or(d.search);
    if (search && limits && !limits->contains(*search)) {
        ctx.error(f.get("search")->where,
                  "search [" + f.get("search")->items[0].text + ", " + f.get("search")->items[1].text +
                      "] of " + f.what() + " reaches outside its limits [" + f.get("limits")->items[0].text +
                      ", " + f.get("limits")->items[1].text + "]; narrow search: or widen limits:");
    }
    d.units = f.text("units").value_or("");
    d.active = f.boolean("active").value_or(true);
    if (auto g = f.text("group")) {
        if (!is_identifier(*g))
            ctx.error(f.get("group")->where,
                      "'group' in " + f.what() + " is '" + *g +
                          "', but a group name must be letters, digits and _; rename it");
        d.group = *g;
    }
    d.backlash = f.number("backlash", "non-negative").value_or(0);
    if (auto a = f.choice("approach", {"positive", "negative"}))
        d.approach = *a == "positive" ? Approach::positive : Approach::negative;
    d.max_step = f.number("max_step", "positive");
    d.tolerance = f.number("tolerance", "positive");
    d.settle = f.number("settle", "non-negative").value_or(0);
    d.speed = f.number("speed", "positive");
    if (search && d.backlash > 0 && d.backlash > (d.limits.hi - d.limits.lo))
        ctx.error(f.get("backlash")->where,
                  "'backlash' in " + f.what() +
                      " is wider than its whole limits range; it is an overshoot in the "
                      "DOF's units, so use a small value");
    return d;
}

void read_camera(Ctx& ctx, Fields& f, Camera& c) {
    if (auto p = f.text("camera")) c.prefix = *p;
    const std::string driver = c.prefix + f.text("driver").value_or("cam1:");
    const std::string plugin = c.prefix + f.text("plugin").value_or("image1:");
    if (!c.prefix.empty()) {
        c.pvs = {plugin + "ArrayData",    driver + "ArraySize0_RBV", driver + "ArraySize1_RBV",
                 driver + "DataType_RBV", driver + "Acquire",        plugin + "ArrayCounter_RBV"};
    } else if (f.has("driver") || f.has("plugin")) {
        ctx.error(f.get(f.has("driver") ? "driver" : "plugin")->where,
                  "driver: and plugin: in " + f.what() +
                      " complete a camera: prefix, which is missing; add camera: PREFIX");
    }
    if (const Node* pvs = f.get("pvs")) {
        Fields p(ctx, *pvs, "the pvs of " + f.what(),
                 {"array", "width", "height", "data_type", "acquire", "counter"});
        if (!pvs->is_map()) {
            ctx.error(pvs->where, "'pvs' in " + f.what() +
                                      " must be a mapping {array: PV, width: PV, height: PV, ...}, not " +
                                      pvs->describe());
            return;
        }
        const std::string hint = " (or give camera: PREFIX)";
        if (c.prefix.empty()) {
            p.require("array", "add array: PV, the image waveform" + hint);
            p.require("width", "add width: PV, the image width in pixels" + hint);
            p.require("height", "add height: PV, the image height in pixels" + hint);
        }
        auto set = [&](const char* key, std::string& pv) {
            if (auto v = p.text(key)) pv = *v;
        };
        set("array", c.pvs.array);
        set("width", c.pvs.width);
        set("height", c.pvs.height);
        set("data_type", c.pvs.data_type);
        set("acquire", c.pvs.acquire);
        set("counter", c.pvs.counter);
    }
    if (const Node* roi = f.get("roi")) {
        bool ok = roi->is_sequence() && roi->items.size() == 4;
        if (!ok) {
            ctx.error(roi->where, "'roi' in " + f.what() + " must be [x, y, width, height] in pixels, not " +
                                      (roi->is_sequence() ? "a list of " + std::to_string(roi->items.size())
                                                          : roi->describe()));
        } else {
            const char* parts[] = {"x", "y", "width", "height"};
            long long v[4] = {0, 0, 0, 0};
            for (int k = 0; k < 4; ++k) {
                auto x =
                    f.to_integer(roi->items[k], "the " + std::string(parts[k]) + " of 'roi' in " + f.what(),
                                 k < 2 ? 0 : 1);
                ok = ok && x;
                if (x) v[k] = *x;
            }
            if (ok) c.roi = Roi{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
        }
    }
    if (auto dark = f.text("dark")) {
        fs::path p(*dark);
        if (p.is_relative()) p = fs::path(f.get("dark")->where.file).parent_path() / p;
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) {
            ctx.error(f.get("dark")->where, "dark frame '" + *dark + "' of " + f.what() +
                                                " is not a file (looked for " + p.string() +
                                                "); fix the path (relative to this file) or remove dark:");
        }
        c.dark = fs::absolute(p, ec).lexically_normal().string();
    }
    c.average = int(f.integer("average", 1).value_or(1));
}

// The camera's `analysis:` section, applied over `c.analysis` (which already holds the label
// effects of validity.labels, so that a camera's on_<label> wins). Keys are imaging's own.
void read_analysis(Ctx& ctx, const Node& node, Camera& c) {
    const std::string what = "the analysis of detector '" + c.name + "'";
    if (!node.is_map()) {
        ctx.error(node.where, what + " must be a mapping of image-analysis options (docs/imaging.md), not " +
                                  node.describe());
        return;
    }
    std::vector<std::string> keys;
    for (const auto k : imaging::option_keys()) keys.emplace_back(k);
    for (const auto& [key, value] : node.entries) {
        if (key.text == "roi") {
            ctx.error(key.where, "give the ROI of detector '" + c.name +
                                     "' as roi: [x, y, width, height] next to "
                                     "camera:, not inside analysis:");
            continue;
        }
        if (std::find(keys.begin(), keys.end(), key.text) == keys.end()) {
            const std::string near = detail::nearest(key.text, keys);
            ctx.error(key.where,
                      "unknown key '" + key.text + "' in " + what + "; " +
                          (near.empty() ? "the image-analysis options are listed in docs/imaging.md"
                                        : "did you mean '" + near + "'?"));
            continue;
        }
        if (!value.is_scalar()) {
            ctx.error(value.where,
                      "'" + key.text + "' in " + what + " must be a plain value, not " + value.describe());
            continue;
        }
        try {
            imaging::set_option(c.analysis, key.text, value.text);
        } catch (const InvalidInput& e) {
            ctx.error(value.where, std::string(e.what()) + "; fix '" + key.text + "' in " + what);
        }
    }
    try {
        imaging::validate(c.analysis);
    } catch (const InvalidInput& e) {
        ctx.error(node.where, std::string(e.what()) + "; fix " + what);
    }
}

void read_detectors(Ctx& ctx, const Node* section, Beamline& b) {
    std::map<std::string, Location> seen;
    const auto items = mappings(ctx, section, "detectors", "name: cam, camera: \"PREFIX\"");
    for (std::size_t i = 0; i < items.size(); ++i) {
        const Node& node = *items[i];
        const bool is_camera = node.find("camera") || node.find("pvs");
        const bool is_scalar = node.find("pv") != nullptr;
        std::vector<std::string> keys{"name", "camera", "driver",  "plugin",  "pvs",
                                      "roi",  "dark",   "average", "analysis"};
        if (is_scalar && !is_camera) keys = {"name", "pv", "units", "average"};
        if (is_camera == is_scalar) keys.insert(keys.end(), {"pv", "units"});
        Fields f(ctx, node, "detector", keys);
        const std::string name = item_name(ctx, f, "detector", i, seen);
        if (is_camera && is_scalar) {
            ctx.error(node.find("pv")->where,
                      f.what() +
                          " has both a camera (camera:/pvs:) and pv:; a detector is either "
                          "a camera or a scalar, so split it into two detectors");
        }
        if (is_camera) {
            Camera c;
            c.name = name;
            c.where = node.where;
            read_camera(ctx, f, c);
            b.cameras.push_back(std::move(c));
        } else if (is_scalar) {
            ScalarDetector s;
            s.name = name;
            s.where = node.where;
            s.pv = f.text("pv").value_or("");
            s.units = f.text("units").value_or("");
            s.average = int(f.integer("average", 1).value_or(1));
            b.scalars.push_back(std::move(s));
        } else {
            ctx.error(node.where,
                      f.what() +
                          " is neither a camera nor a scalar detector; add camera: PREFIX (an "
                          "areaDetector camera), pvs: {...} (a camera's own PVs) or pv: PV (a scalar)");
        }
    }
}

// Where one reference of an objective's expression points.
struct Resolved {
    enum class Kind { camera_output, scalar, objective, external, unknown } kind = Kind::unknown;
    std::string message;  // for unknown
};

Resolved resolve(const Beamline& b, const std::string& ref, const std::string& self, bool daemon) {
    const auto dot = ref.find('.');
    std::vector<std::string> known;
    for (const auto& c : b.cameras)
        for (const auto& o : camera_outputs()) known.push_back(c.name + "." + o);
    for (const auto& s : b.scalars) known.push_back(s.name);
    for (const auto& o : b.objectives)
        if (o.name != self) known.push_back(o.name);
    auto unknown = [&](std::string why) {
        if (!daemon) return Resolved{Resolved::Kind::external, {}};
        const std::string near = detail::nearest(ref, known);
        why += near.empty() ? (known.empty() ? "; define a detector under detectors:"
                                             : "; the known outputs are " + join(known))
                            : "; did you mean '" + near + "'?";
        return Resolved{Resolved::Kind::unknown, why};
    };
    if (dot != std::string::npos) {
        const std::string det = ref.substr(0, dot), field = ref.substr(dot + 1);
        if (const Camera* c = b.camera(det)) {
            if (std::find(camera_outputs().begin(), camera_outputs().end(), field) != camera_outputs().end())
                return {Resolved::Kind::camera_output, {}};
            const std::string near = detail::nearest(field, camera_outputs());
            return {Resolved::Kind::unknown, "camera '" + c->name + "' has no output '" + field + "'; " +
                                                 (near.empty() ? "its outputs are " + join(camera_outputs())
                                                               : "did you mean '" + det + "." + near + "'?")};
        }
        if (b.scalar(det))
            return {Resolved::Kind::unknown,
                    "'" + det + "' is a scalar detector with one value; write " + det + " without ." + field};
        return unknown("no camera detector '" + det + "' is defined");
    }
    if (ref != self && b.objective(ref)) return {Resolved::Kind::objective, {}};
    if (b.scalar(ref)) return {Resolved::Kind::scalar, {}};
    if (b.camera(ref))
        return {Resolved::Kind::unknown,
                "'" + ref + "' is a camera; name one of its outputs, like " + ref + ".flux"};
    return unknown("'" + ref + "' is neither a detector nor another objective");
}

Location offset_in(const Node& n, std::size_t offset) {
    Location l = n.where;
    if (l.column > 0 && n.text.find('\n') == std::string::npos) l.column += int(offset) + (n.quoted ? 1 : 0);
    return l;
}

void read_objectives(Ctx& ctx, const Node* section, Beamline& b) {
    std::map<std::string, Location> seen;
    std::map<std::string, const Node*> from_nodes;
    const auto items = mappings(ctx, section, "objectives", "name: flux, from: cam.flux, target: max");
    for (std::size_t i = 0; i < items.size(); ++i) {
        Fields f(ctx, *items[i], "objective",
                 {"name", "from", "transform", "target", "weight", "constraint"});
        Objective o;
        o.where = items[i]->where;
        o.name = item_name(ctx, f, "objective", i, seen);
        if (ctx.daemon())
            f.require("from",
                      "add from: CAMERA.flux (a camera output), a scalar detector's name, or an expression");
        if (const Node* from = f.get("from")) {
            if (!from->is_scalar()) {
                ctx.error(from->where, "'from' in " + f.what() +
                                           " must be an output name or an expression, not " +
                                           from->describe());
            } else {
                try {
                    o.from = Expression::parse(from->text);
                    from_nodes[o.name] = from;
                } catch (const ExpressionError& e) {
                    ctx.error(offset_in(*from, e.offset()), "cannot read the expression '" + from->text +
                                                                "' of " + f.what() + ": " + e.what() +
                                                                "; fix the expression");
                }
            }
        } else if (!o.name.empty()) {
            o.from = Expression::parse(o.name);  // ask-tell: the driver reports the objective by name
        }
        if (auto t = f.choice("transform", {"none", "log"}))
            o.transform = *t == "log" ? Transform::log : Transform::none;
        if (const Node* t = f.get("target")) {
            if (t->is_sequence()) {
                if (auto iv = f.interval("target")) o.target = {Target::Kind::interval, *iv};
            } else if (auto k = f.choice("target", {"max", "min"})) {
                o.target.kind = *k == "max" ? Target::Kind::maximize : Target::Kind::minimize;
            }
        } else if (f.has("constraint")) {
            o.target.kind = Target::Kind::none;
        } else {
            ctx.error(items[i]->where,
                      f.what() +
                          " has no 'target'; add target: max, target: min or target: [low, high] "
                          "(or constraint: [low, high] for a constraint only)");
        }
        o.weight = f.number("weight", "positive").value_or(1);
        o.constraint = f.interval("constraint", true);
        b.objectives.push_back(std::move(o));
    }
    // References, once every objective is known.
    std::map<std::string, std::vector<std::string>> depends;
    for (const auto& o : b.objectives) {
        auto it = from_nodes.find(o.name);
        if (it == from_nodes.end()) continue;
        for (const auto& ref : o.from.references()) {
            const Resolved r = resolve(b, ref, o.name, ctx.daemon());
            if (r.kind == Resolved::Kind::objective) depends[o.name].push_back(ref);
            if (r.kind == Resolved::Kind::unknown) {
                const std::size_t at = it->second->text.find(ref);
                ctx.error(offset_in(*it->second, at == std::string::npos ? 0 : at),
                          "objective '" + o.name + "' takes its value from '" + ref + "', but " + r.message);
            }
        }
    }
    // Cycles among objectives computed from objectives: depth-first search, each cycle once.
    std::map<std::string, int> state;  // 0 new, 1 on the current path, 2 done
    std::vector<std::string> path;
    std::function<void(const std::string&)> visit = [&](const std::string& name) {
        state[name] = 1;
        path.push_back(name);
        for (const auto& next : depends[name]) {
            if (state[next] == 1) {
                const auto start = std::find(path.begin(), path.end(), next);
                std::vector<std::string> cycle(start, path.end());
                cycle.push_back(next);
                ctx.error(from_nodes[next]->where,
                          "objective '" + next + "' depends on itself (" + join(cycle, " -> ") +
                              "); take one of them from a detector instead of another objective");
            } else if (state[next] == 0) {
                visit(next);
            }
        }
        path.pop_back();
        state[name] = 2;
    };
    for (const auto& o : b.objectives)
        if (state[o.name] == 0) visit(o.name);
}

// The quality labels of imaging::Label, in enum order.
const std::vector<std::string>& label_names() {
    static const std::vector<std::string> names{"saturated", "clipped", "multiple_spots", "no_beam",
                                                "too_few_pixels"};
    return names;
}

using LabelEffects = std::array<imaging::LabelEffect, imaging::kLabelCount>;

// A mapping {label: invalid|warn|ignore} into `effects`.
void read_label_effects(Ctx& ctx, const Node& node, const std::string& what, LabelEffects& effects) {
    if (!node.is_map()) {
        ctx.error(node.where,
                  "'labels' in " + what + " must be a mapping like {clipped: warn}, not " + node.describe());
        return;
    }
    Fields f(ctx, node, "the labels of " + what, label_names());
    for (std::size_t k = 0; k < label_names().size(); ++k) {
        if (auto e = f.choice(label_names()[k], {"invalid", "warn", "ignore"}))
            effects[k] = *e == "invalid" ? imaging::LabelEffect::invalid
                         : *e == "warn"  ? imaging::LabelEffect::warn
                                         : imaging::LabelEffect::ignore;
    }
}

void read_validity(Ctx& ctx, const Node* section, Beamline& b, LabelEffects& effects) {
    if (!section) return;
    if (!section->is_map()) {
        ctx.error(section->where,
                  "validity: must be a mapping like {min_flux: 1000}, not " + section->describe());
        return;
    }
    Fields f(ctx, *section, "validity", {"min_flux", "labels", "model"});
    b.validity.min_flux = f.number("min_flux", "non-negative");
    if (b.validity.min_flux && b.cameras.empty() && ctx.daemon())
        ctx.error(f.get("min_flux")->where,
                  "validity.min_flux needs a camera detector to measure flux; add one or "
                  "remove min_flux:");
    if (const Node* l = f.get("labels")) read_label_effects(ctx, *l, "validity", effects);
    b.validity.model = f.boolean("model").value_or(true);
}

void read_agent(Ctx& ctx, const Node* section, Beamline& b) {
    if (!section) return;
    if (!section->is_map()) {
        ctx.error(section->where,
                  "agent: must be a mapping like {batch: 4, seed: 1}, not " + section->describe());
        return;
    }
    AgentSettings& a = b.agent;
    Fields f(ctx, *section, "agent",
             {"init", "acquisition", "beta", "batch", "batch_strategy", "kernel", "kernel_selection", "route",
              "cost_aware", "trust_region", "refit_every", "fit_restarts", "raw_candidates",
              "acquisition_restarts", "stop", "seed", "after"});
    std::vector<std::string> active;
    for (const auto& d : b.dofs)
        if (d.active) active.push_back(d.name);
    if (const Node* init = f.get("init")) {
        if (!init->is_map()) {
            ctx.error(init->where,
                      "'init' in agent must be a mapping like {points: 16}, not " + init->describe());
        } else {
            Fields g(ctx, *init, "agent.init", {"points", "current_first", "at"});
            a.init_points = int(g.integer("points", 1).value_or(0));
            a.current_first = g.boolean("current_first").value_or(true);
            if (const Node* at = g.get("at")) {
                if (!at->is_sequence())
                    ctx.error(at->where,
                              "'at' in agent.init must be a list of points [{dof: value, ...}, ...], not " +
                                  at->describe());
                for (const auto& p : at->is_sequence() ? at->items : std::vector<Node>{}) {
                    if (!p.is_map()) {
                        ctx.error(p.where,
                                  "each point of agent.init.at must be a mapping {dof: value, ...}, not " +
                                      p.describe());
                        continue;
                    }
                    std::map<std::string, double> point;
                    for (const auto& [key, value] : p.entries) {
                        const Dof* d = b.dof(key.text);
                        if (!d || !d->active) {
                            const std::string near = detail::nearest(key.text, active);
                            ctx.error(key.where, "'" + key.text +
                                                     "' in a point of agent.init.at is not an active dof; " +
                                                     (near.empty() ? "the active dofs are " + join(active)
                                                                   : "did you mean '" + near + "'?"));
                            continue;
                        }
                        auto v = g.to_number(value, "the value of " + key.text + " in agent.init.at");
                        if (v && !d->search.contains(*v))
                            ctx.error(value.where,
                                      "the value " + value.text + " of " + d->name +
                                          " in agent.init.at lies outside its search range; move the "
                                          "point inside search: or widen search:");
                        if (v) point[key.text] = *v;
                    }
                    for (const auto& name : active)
                        if (!p.find(name))
                            ctx.error(p.where, "a point of agent.init.at gives no value for dof '" + name +
                                                   "'; give every active dof a value");
                    a.init_at.push_back(std::move(point));
                }
            }
        }
    }
    const int initial = a.init_points > 0 ? a.init_points : int(2 * std::max<std::size_t>(1, active.size()));
    if (a.init_points > 0 && std::size_t(a.init_points) < a.init_at.size() + (a.current_first ? 1 : 0))
        ctx.error(f.get("init")->where,
                  "agent.init.points is " + std::to_string(a.init_points) +
                      ", fewer than the points given by at: (and current_first); raise points");
    if (auto acq = f.choice("acquisition", acquisition_names())) a.acquisition = *acq;
    a.beta = f.number("beta", "positive").value_or(a.beta);
    if (f.has("beta") && a.acquisition != "ucb")
        ctx.error(f.get("beta")->where,
                  "'beta' in agent applies to acquisition: ucb only; remove it or set "
                  "acquisition: ucb");
    a.batch = int(f.integer("batch", 1).value_or(1));
    if (auto s = f.choice("batch_strategy", {"joint", "sequential_greedy", "kriging_believer"}))
        a.batch_strategy = *s;
    if (auto k = f.choice("kernel", {"latent", "ard", "isotropic"})) a.kernel = *k;
    a.kernel_selection = f.boolean("kernel_selection").value_or(a.kernel_selection);
    if (f.has("kernel_selection") && a.kernel != "latent")
        ctx.error(
            f.get("kernel_selection")->where,
            "'kernel_selection' in agent applies to kernel: latent only; remove it or set kernel: latent");
    a.route = f.boolean("route").value_or(a.route);
    a.cost_aware = f.boolean("cost_aware").value_or(a.cost_aware);
    if (a.cost_aware && (a.batch > 1 || (a.acquisition != "ei" && a.acquisition != "logei")))
        ctx.error(f.get("cost_aware")->where,
                  "agent.cost_aware works with acquisition ei or logei and batch: 1 "
                  "only; change those or remove cost_aware:");
    a.trust_region = f.boolean("trust_region").value_or(a.trust_region);
    a.refit_every = int(f.integer("refit_every", 1).value_or(1));
    a.fit_restarts = int(f.integer("fit_restarts", 0).value_or(a.fit_restarts));
    a.raw_candidates = int(f.integer("raw_candidates", 1).value_or(a.raw_candidates));
    a.acquisition_restarts = int(f.integer("acquisition_restarts", 1).value_or(a.acquisition_restarts));
    // The L-BFGS starts are the best raw candidates, so there cannot be more starts than candidates.
    if (a.acquisition_restarts > a.raw_candidates)
        ctx.error(
            (f.get("acquisition_restarts") ? f.get("acquisition_restarts") : f.get("raw_candidates"))->where,
            "agent.acquisition_restarts (" + std::to_string(a.acquisition_restarts) +
                ") must not exceed agent.raw_candidates (" + std::to_string(a.raw_candidates) + ")");
    if (const Node* stop = f.get("stop")) {
        if (!stop->is_map()) {
            ctx.error(stop->where, "'stop' in agent must be a mapping like {max_evaluations: 100}, not " +
                                       stop->describe());
        } else {
            Fields s(ctx, *stop, "agent.stop", {"max_evaluations", "plateau", "exhausted", "wall_clock"});
            a.max_evaluations = int(s.integer("max_evaluations", 1).value_or(a.max_evaluations));
            if (const Node* p = s.get("plateau")) {
                Fields pf(ctx, *p, "agent.stop.plateau", {"batches", "tolerance"});
                if (!p->is_map()) {
                    ctx.error(p->where,
                              "'plateau' in agent.stop must be a mapping {batches: 5, tolerance: 0.01}, "
                              "not " +
                                  p->describe());
                } else {
                    pf.require("batches", "add batches: N, how many batches without improvement end the run");
                    a.plateau_batches = int(pf.integer("batches", 1).value_or(0));
                    a.plateau_tolerance =
                        pf.number("tolerance", "non-negative").value_or(a.plateau_tolerance);
                }
            }
            if (const Node* e = s.get("exhausted")) {
                Fields ef(ctx, *e, "agent.stop.exhausted", {"batches", "fraction"});
                if (!e->is_map()) {
                    ctx.error(e->where,
                              "'exhausted' in agent.stop must be a mapping {batches: 3, fraction: 0.1}, "
                              "not " +
                                  e->describe());
                } else {
                    ef.require("batches",
                               "add batches: N, how many asks with negligible expected improvement end "
                               "the run");
                    a.exhausted_batches = int(ef.integer("batches", 1).value_or(0));
                    a.exhausted_fraction = ef.number("fraction", "positive").value_or(a.exhausted_fraction);
                }
            }
            a.wall_clock = s.number("wall_clock", "positive").value_or(0);
        }
    }
    if (initial > a.max_evaluations)
        ctx.error(f.get("stop") ? f.get("stop")->where : section->where,
                  "agent.stop.max_evaluations (" + std::to_string(a.max_evaluations) +
                      ") is smaller than the " + std::to_string(initial) +
                      " initial points; raise max_evaluations or lower agent.init.points");
    if (auto seed = f.integer("seed", 0)) a.seed = std::uint64_t(*seed);
    if (auto after = f.choice("after", {"best", "start", "stay"}))
        a.after = *after == "best"    ? AfterConvergence::best
                  : *after == "start" ? AfterConvergence::start
                                      : AfterConvergence::stay;
}

Beamline read(Ctx& ctx, const Node& root, const std::string& file) {
    Beamline b;
    b.file = file;
    Fields f(ctx, root, "the top level",
             {"beamline", "prefix", "control", "dofs", "detectors", "objectives", "validity", "agent", "data",
              "macros", "include"});
    if (ctx.daemon()) {
        f.require("beamline", "add beamline: NAME, the beamline's name for logs and reports");
        f.require("prefix", "add prefix: \"BL:ALIGN:\", the prefix of the daemon's own PVs");
        f.require("detectors", "add detectors:, the cameras and scalar detectors that measure the beam");
    }
    f.require("dofs", "add dofs:, the list of motors the optimizer moves");
    f.require("objectives", "add objectives:, the list of what to optimize");
    f.require("agent", "add agent:, the optimizer's settings (an empty mapping {} takes every default)");
    b.name = f.text("beamline").value_or("");
    b.prefix = f.text("prefix").value_or("");
    if (const Node* c = f.get("control")) {
        Fields g(ctx, *c, "control", {"write_hosts", "trigger"});
        if (!c->is_map())
            ctx.error(c->where, "control: must be a mapping like {write_hosts: [host], trigger: PV}");
        if (const Node* h = g.get("write_hosts")) {
            if (!h->is_sequence()) {
                ctx.error(h->where,
                          "'write_hosts' in control must be a list of host names, not " + h->describe());
            } else {
                for (const auto& host : h->items) {
                    if (host.is_scalar())
                        b.control.write_hosts.push_back(host.text);
                    else
                        ctx.error(host.where,
                                  "each of control.write_hosts must be a host name, not " + host.describe());
                }
            }
        }
        b.control.trigger = g.text("trigger").value_or("");
    }
    if (b.control.write_hosts.empty()) b.control.write_hosts = {"localhost"};
    if (const Node* d = f.get("data")) {
        Fields g(ctx, *d, "data", {"dir"});
        if (!d->is_map())
            ctx.error(d->where, "data: must be a mapping like {dir: /var/lib/alignd}, not " + d->describe());
        else
            b.data_dir = g.text("dir").value_or(b.data_dir);
    }
    std::map<std::string, Location> seen;
    const auto dofs =
        mappings(ctx, f.get("dofs"), "dofs", "name: m1, motor: \"PV\", search: [-1, 1], limits: [-2, 2]");
    for (std::size_t i = 0; i < dofs.size(); ++i) b.dofs.push_back(read_dof(ctx, *dofs[i], i, seen));
    if (f.get("dofs") && f.get("dofs")->is_sequence()) {
        if (b.dofs.empty() && dofs.empty() && f.get("dofs")->items.empty())
            ctx.error(f.get("dofs")->where, "dofs: is empty; list at least one degree of freedom");
        else if (!b.dofs.empty() &&
                 std::none_of(b.dofs.begin(), b.dofs.end(), [](const Dof& d) { return d.active; }))
            ctx.error(f.get("dofs")->where, "no dof is active; set active: true on at least one");
    }
    read_detectors(ctx, f.get("detectors"), b);
    for (const auto& c : b.cameras)
        if (b.dof(c.name))
            ctx.error(c.where, "detector '" + c.name + "' has the name of a dof; rename one of them");
    for (const auto& s : b.scalars)
        if (b.dof(s.name))
            ctx.error(s.where, "detector '" + s.name + "' has the name of a dof; rename one of them");
    read_objectives(ctx, f.get("objectives"), b);
    if (const Node* o = f.get("objectives"); o && o->is_sequence() && o->items.empty())
        ctx.error(o->where,
                  "objectives: is empty; list at least one, like {name: flux, from: cam.flux, target: max}");
    if (!b.objectives.empty() &&
        std::all_of(b.objectives.begin(), b.objectives.end(),
                    [](const Objective& o) { return o.target.kind == Target::Kind::none; }))
        ctx.error(f.get("objectives")->where,
                  "every objective is a constraint only; give at least one a target:");
    LabelEffects effects = imaging::AnalysisOptions{}.effect;
    read_validity(ctx, f.get("validity"), b, effects);
    const Node* detectors = f.get("detectors");
    for (auto& c : b.cameras) {
        c.analysis.effect = effects;
        if (c.roi) c.analysis.roi = {c.roi->x, c.roi->y, c.roi->width, c.roi->height};
        for (const auto& item : detectors->items)
            if (const Node* name = item.find("name"); name && name->text == c.name && item.find("analysis"))
                read_analysis(ctx, *item.find("analysis"), c);
    }
    read_agent(ctx, f.get("agent"), b);
    return b;
}

Beamline finish(const std::optional<Node>& root, const std::string& file, const LoadOptions& options,
                std::vector<Diagnostic>& diagnostics) {
    Ctx ctx{diagnostics, options.mode, fs::path(file).parent_path()};
    Beamline b = root ? read(ctx, *root, file) : Beamline{};
    if (!diagnostics.empty()) {
        std::stable_sort(diagnostics.begin(), diagnostics.end(),
                         [](const Diagnostic& x, const Diagnostic& y) {
                             return std::tie(x.where.file, x.where.line, x.where.column) <
                                    std::tie(y.where.file, y.where.line, y.where.column);
                         });
        throw ConfigError(std::move(diagnostics));
    }
    return b;
}

detail::MacroSource macro_source(const LoadOptions& o) {
    return {o.macros, o.environment};
}

}  // namespace

const Dof* Beamline::dof(const std::string& n) const {
    for (const auto& d : dofs)
        if (d.name == n) return &d;
    return nullptr;
}
const Camera* Beamline::camera(const std::string& n) const {
    for (const auto& c : cameras)
        if (c.name == n) return &c;
    return nullptr;
}
const ScalarDetector* Beamline::scalar(const std::string& n) const {
    for (const auto& s : scalars)
        if (s.name == n) return &s;
    return nullptr;
}
const Objective* Beamline::objective(const std::string& n) const {
    for (const auto& o : objectives)
        if (o.name == n) return &o;
    return nullptr;
}

LoadOptions LoadOptions::from_env() {
    LoadOptions o;
    o.environment = [](const std::string& name) -> std::optional<std::string> {
        if (const char* v = std::getenv(name.c_str())) return std::string(v);
        return std::nullopt;
    };
    return o;
}

Beamline load_file(const std::string& path, const LoadOptions& options) {
    std::vector<Diagnostic> diagnostics;
    std::vector<SourceFile> sources;
    const auto root = detail::load_tree_file(path, macro_source(options), diagnostics, sources);
    Beamline b = finish(root, path, options, diagnostics);
    b.sources = std::move(sources);
    return b;
}

Beamline load_text(const std::string& text, const std::string& file, const LoadOptions& options) {
    std::vector<Diagnostic> diagnostics;
    std::vector<SourceFile> sources;
    const auto root = detail::load_tree_text(text, file, macro_source(options), diagnostics, sources);
    Beamline b = finish(root, file, options, diagnostics);
    b.sources = std::move(sources);
    return b;
}

void parse_macro_argument(const std::string& arg, std::map<std::string, std::string>& macros) {
    std::size_t start = 0;
    while (start <= arg.size()) {
        const std::size_t comma = arg.find(',', start);
        const std::string item =
            arg.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos || eq == 0 || !is_identifier(item.substr(0, eq)))
            throw InvalidInput("macro definition '" + item +
                               "' must look like NAME=VALUE (for example -m P=BL1:)");
        macros[item.substr(0, eq)] = item.substr(eq + 1);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
}

Assessment assess(const Beamline& b, const std::map<std::string, double>& outputs) {
    Assessment result;
    auto& values = result.values;
    // Objectives may refer to objectives (acyclic, checked at load): evaluated on demand.
    std::function<double(const Objective&)> value = [&](const Objective& o) -> double {
        if (auto it = values.find(o.name); it != values.end()) return it->second;
        if (auto it = outputs.find(o.name); it != outputs.end()) return values[o.name] = it->second;
        const double v = o.from.evaluate([&](const std::string& ref) {
            if (ref != o.name)
                if (const Objective* other = b.objective(ref)) return value(*other);
            auto it = outputs.find(ref);
            if (it == outputs.end())
                throw InvalidInput("objective '" + o.name + "' needs the output '" + ref +
                                   "', which was not given");
            return it->second;
        });
        return values[o.name] = v;
    };
    for (const auto& o : b.objectives) value(o);
    auto invalid = [&](const std::string& why) {
        result.valid = false;
        result.reason += (result.reason.empty() ? "" : "; ") + why;
    };
    if (b.validity.min_flux) {
        for (const auto& c : b.cameras) {
            auto it = outputs.find(c.name + ".flux");
            if (it != outputs.end() && !(it->second >= *b.validity.min_flux))
                invalid(c.name + ".flux " + std::to_string(it->second) + " is below validity.min_flux " +
                        std::to_string(*b.validity.min_flux));
        }
    }
    for (const auto& o : b.objectives) {
        if (!o.constraint) continue;
        const double v = values.at(o.name);
        if (!o.constraint->contains(v))
            invalid(o.name + " " + std::to_string(v) + " is outside its constraint [" +
                    std::to_string(o.constraint->lo) + ", " + std::to_string(o.constraint->hi) + "]");
    }
    return result;
}

}  // namespace alignd::config
