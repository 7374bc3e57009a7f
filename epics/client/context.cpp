// Context, Config and CaError: the libca client context with preemptive callbacks.
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <stdexcept>

#include "epics/client/state.h"

namespace alignd::epics {

namespace {

std::string describe(const std::string& pv, const std::string& operation, int status,
                     const std::string& detail) {
    std::string s = "CA " + operation + " of '" + pv + "': ";
    s += status != 0 ? std::string(ca_message(status)) : std::string("failed");
    if (!detail.empty()) s += " (" + detail + ")";
    return s;
}

std::optional<std::string> env(const char* name) {
    const char* v = std::getenv(name);
    if (!v) return std::nullopt;
    return std::string(v);
}

double env_seconds(const char* name, double fallback) {
    const auto v = env(name);
    if (!v || v->empty()) return fallback;
    try {
        std::size_t used = 0;
        const double s = std::stod(*v, &used);
        if (used != v->size() || !(s > 0)) throw std::invalid_argument("not positive");
        return s;
    } catch (const std::exception&) {
        throw InvalidInput(std::string(name) + "='" + *v + "' is not a positive number of seconds");
    }
}

thread_local int callback_depth = 0;

// libca's default exception handler prints to stderr; ours logs one line with the PV involved.
void exception_handler(exception_handler_args args) {
    const char* pv = args.chid ? ca_name(args.chid) : "(no channel)";
    spdlog::warn("CA exception on '{}': {} ({})", pv ? pv : "?", ca_message(args.stat),
                 args.ctx ? args.ctx : "");
}

}  // namespace

CaError::CaError(std::string pv, std::string operation, int status, const std::string& detail)
    : Error(describe(pv, operation, status, detail)), pv_(std::move(pv)), status_(status) {}

bool CaError::timed_out() const {
    return status_ == ca::ECA_TIMEOUT;
}

Config Config::from_env() {
    Config c;
    c.addr_list = env("EPICS_CA_ADDR_LIST");
    if (const auto a = env("EPICS_CA_AUTO_ADDR_LIST")) {
        // libca's own rule: anything containing "no" (either case) disables the automatic list.
        c.auto_addr_list = !(a->find("NO") != std::string::npos || a->find("no") != std::string::npos);
    }
    if (const auto m = env("EPICS_CA_MAX_ARRAY_BYTES"); m && !m->empty()) {
        try {
            std::size_t used = 0;
            const unsigned long long b = std::stoull(*m, &used);
            if (used != m->size() || b == 0) throw std::invalid_argument("zero");
            c.max_array_bytes = static_cast<std::size_t>(b);
        } catch (const std::exception&) {
            throw InvalidInput("EPICS_CA_MAX_ARRAY_BYTES='" + *m + "' is not a positive byte count");
        }
    }
    c.connect_timeout = env_seconds("ALIGND_CA_CONNECT_TIMEOUT", c.connect_timeout);
    c.io_timeout = env_seconds("ALIGND_CA_IO_TIMEOUT", c.io_timeout);
    return c;
}

namespace detail {

CallbackScope::CallbackScope() {
    ++callback_depth;
}
CallbackScope::~CallbackScope() {
    --callback_depth;
}
bool CallbackScope::active() {
    return callback_depth > 0;
}

ContextState::ContextState(const Config& cfg) : config(cfg) {
    // libca reads its configuration from the environment when the context is created; this is the
    // only way to hand it ours. (setenv is not thread-safe against concurrent getenv: contexts are
    // created at start-up, before threads that read the environment.)
    if (config.addr_list) setenv("EPICS_CA_ADDR_LIST", config.addr_list->c_str(), 1);
    if (config.auto_addr_list) setenv("EPICS_CA_AUTO_ADDR_LIST", *config.auto_addr_list ? "YES" : "NO", 1);
    setenv("EPICS_CA_MAX_ARRAY_BYTES", std::to_string(config.max_array_bytes).c_str(), 1);

    // A thread may still point at a context destroyed elsewhere; ca_context_create would reuse it.
    if (ca_current_context()) ca_detach_context();
    const int st = ca_context_create(ca_enable_preemptive_callback);
    if (st != ca::ECA_NORMAL)
        throw Error(std::string("CA: cannot create a client context: ") + ca_message(st));
    ctx = ca_current_context();
    if (!ctx) throw Error("CA: ca_context_create succeeded but no current context exists");
    ca_add_exception_event(&exception_handler, nullptr);
}

ContextState::~ContextState() {
    try {
        attach();
    } catch (const std::exception& e) {
        spdlog::error("CA: cannot destroy the client context: {}", e.what());
        return;
    }
    ca_context_destroy();
}

void ContextState::attach() const {
    if (ca_current_context() == ctx) return;
    if (ca_current_context()) ca_detach_context();
    const int st = ca_attach_context(ctx);
    if (st != ca::ECA_NORMAL)
        throw Error(std::string("CA: cannot attach to the client context: ") + ca_message(st));
}

}  // namespace detail

Context::Context(const Config& config) : state_(std::make_shared<detail::ContextState>(config)) {}
Context::~Context() = default;
void Context::attach() const {
    state_->attach();
}
const Config& Context::config() const {
    return state_->config;
}
const void* Context::native() const {
    return state_->ctx;
}

std::string libca_version() {
    return ca_version();
}

std::string to_string(FieldType t) {
    switch (t) {
        case FieldType::String:
            return "string";
        case FieldType::Short:
            return "short";
        case FieldType::Float:
            return "float";
        case FieldType::Enum:
            return "enum";
        case FieldType::Char:
            return "char";
        case FieldType::Long:
            return "long";
        case FieldType::Double:
            return "double";
        default:
            return "unknown";
    }
}

}  // namespace alignd::epics
