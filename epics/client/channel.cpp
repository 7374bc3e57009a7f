// Channel: one PV, its connection state, gets, puts and put-callbacks.
#include <spdlog/spdlog.h>

#include "epics/client/dbr.h"
#include "epics/client/state.h"

namespace alignd::epics {

namespace detail {

namespace {

using Clock = std::chrono::steady_clock;

void connection_callback(connection_handler_args args) {
    CallbackScope scope;
    auto* st = static_cast<ChannelState*>(ca_puser(args.chid));
    if (!st) return;
    const bool up = args.op == ca::CA_OP_CONN_UP;
    {
        std::lock_guard lk(st->m);
        st->connected = up;
    }
    st->cv.notify_all();
    if (up) {
        spdlog::debug("CA '{}' connected", st->name);
    } else {
        spdlog::info("CA '{}' disconnected; libca will reconnect it", st->name);
    }
    if (st->on_connection) {
        try {
            st->on_connection(up ? Connection::Connected : Connection::Disconnected);
        } catch (const std::exception& e) {
            spdlog::error("CA '{}': connection callback threw: {}", st->name, e.what());
        }
    }
}

void check_not_in_callback(const std::string& pv, const char* operation) {
    if (CallbackScope::active())
        throw CaError(pv, operation, ca::ECA_EVDISALLOW, "waiting on CA inside a CA callback would deadlock");
}

}  // namespace

bool Pending::wait_until(Clock::time_point deadline) {
    std::unique_lock lk(m);
    return cv.wait_until(lk, deadline, [&] { return done; });
}

void pending_callback(event_handler_args args) {
    CallbackScope scope;
    auto* ch = static_cast<ChannelState*>(ca_puser(args.chid));
    auto* raw = static_cast<Pending*>(args.usr);
    if (!ch || !raw) return;
    const std::shared_ptr<Pending> p = ch->take_pending(raw);
    if (!p) return;
    if (args.status == ca::ECA_NORMAL && args.dbr && p->on_reply)
        p->on_reply(args.type, args.count, args.dbr);
    // The caller's callback runs before waiters are released, so that a wait() that returned can
    // rely on everything the callback did (a waiter reading what the callback wrote was a data race).
    if (p->on_done) {
        try {
            p->on_done(args.status == ca::ECA_NORMAL, ca_message(args.status));
        } catch (const std::exception& e) {
            spdlog::error("CA '{}': completion callback threw: {}", ch->name, e.what());
        }
    }
    {
        std::lock_guard lk(p->m);
        p->done = true;
        p->status = args.status;
    }
    p->cv.notify_all();
}

ChannelState::ChannelState(std::shared_ptr<ContextState> c, std::string n, Channel::ConnectionCallback cb)
    : context(std::move(c)), name(std::move(n)), on_connection(std::move(cb)) {
    attach();
    const int st = ca_create_channel(name.c_str(), &connection_callback, this, ca::CA_PRIORITY_DEFAULT, &id);
    if (st != ca::ECA_NORMAL) throw CaError(name, "create channel", st, "");
    ca_flush_io();
}

ChannelState::~ChannelState() {
    try {
        attach();
    } catch (const std::exception& e) {
        spdlog::error("CA '{}': cannot clear the channel: {}", name, e.what());
        return;
    }
    // After ca_clear_channel returns, no callback of this channel runs any more (preemptive mode
    // takes libca's callback lock), so the pending operations can go.
    ca_clear_channel(id);
    ca_flush_io();
}

void ChannelState::wait_connected_until(Clock::time_point deadline, const char* operation) const {
    std::unique_lock lk(m);
    if (connected) return;
    lk.unlock();
    check_not_in_callback(name, operation);
    lk.lock();
    if (!cv.wait_until(lk, deadline, [&] { return connected; }))
        throw CaError(name, operation, ca::ECA_TIMEOUT, "channel not connected");
}

std::shared_ptr<Pending> ChannelState::add_pending() {
    auto p = std::make_shared<Pending>();
    std::lock_guard lk(m);
    pending.emplace(p.get(), p);
    return p;
}

std::shared_ptr<Pending> ChannelState::take_pending(Pending* p) {
    std::lock_guard lk(m);
    auto it = pending.find(p);
    if (it == pending.end()) return nullptr;
    auto owned = std::move(it->second);
    pending.erase(it);
    return owned;
}

}  // namespace detail

using detail::Clock;

namespace {

Clock::time_point deadline_after(double seconds) {
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// The bytes to send for a value of type T to a channel of native type `native`.
struct Encoded {
    long type = 0;
    unsigned long count = 0;
    std::vector<unsigned char> bytes;
};

template <class E>
void append(Encoded& out, const E& v, long base) {
    if constexpr (std::is_same_v<E, std::string>) {
        if (v.size() >= static_cast<std::size_t>(ca::MAX_STRING_SIZE))
            throw InvalidInput("a CA string holds at most 39 characters, got " + std::to_string(v.size()));
        unsigned char wire[ca::MAX_STRING_SIZE] = {};
        std::memcpy(wire, v.data(), v.size());
        out.bytes.insert(out.bytes.end(), wire, wire + sizeof wire);
    } else {
        auto put_as = [&](auto wire) {
            unsigned char b[sizeof wire];
            std::memcpy(b, &wire, sizeof wire);
            out.bytes.insert(out.bytes.end(), b, b + sizeof wire);
        };
        switch (base) {
            case ca::DBR_DOUBLE:
                put_as(static_cast<double>(v));
                break;
            case ca::DBR_FLOAT:
                put_as(static_cast<float>(v));
                break;
            case ca::DBR_LONG:
                put_as(static_cast<std::int32_t>(v));
                break;
            case ca::DBR_SHORT:
                put_as(static_cast<std::int16_t>(v));
                break;
            case ca::DBR_ENUM:
                put_as(static_cast<std::uint16_t>(v));
                break;
            case ca::DBR_CHAR:
                put_as(static_cast<std::uint8_t>(v));
                break;
            default:
                break;
        }
    }
}

template <class T>
Encoded encode(const T& value, FieldType native) {
    using E = typename detail::element_of<T>::type;
    Encoded out;
    out.type = detail::request_base<E>(native);
    if constexpr (detail::is_vector<T>::value) {
        out.count = value.size();
        if constexpr (detail::is_number_v<E>) {
            if (detail::same_layout<E>(out.type)) {  // a frame goes out in one copy
                out.bytes.resize(value.size() * sizeof(E));
                if (!value.empty()) std::memcpy(out.bytes.data(), value.data(), out.bytes.size());
                return out;
            }
        }
        out.bytes.reserve(value.size() * ca::dbr_value_size[out.type]);
        for (const auto& v : value) append(out, v, out.type);
    } else {
        out.count = 1;
        out.bytes.reserve(ca::MAX_STRING_SIZE);
        append(out, value, out.type);
    }
    return out;
}

FieldType field_type(chid id) {
    const short t = ca_field_type(id);
    return (t >= 0 && t <= 6) ? static_cast<FieldType>(t) : FieldType::Unknown;
}

}  // namespace

Channel::Channel(const Context& ctx, std::string name, ConnectionCallback on_connection)
    : state_(std::make_shared<detail::ChannelState>(ctx.state_, std::move(name), std::move(on_connection))) {}
Channel::~Channel() = default;
Channel::Channel(Channel&&) noexcept = default;
Channel& Channel::operator=(Channel&&) noexcept = default;

const std::string& Channel::name() const {
    return state_->name;
}

bool Channel::connected() const {
    std::lock_guard lk(state_->m);
    return state_->connected;
}

void Channel::wait_connected(double timeout) const {
    state_->wait_connected_until(deadline_after(timeout), "connect");
}
void Channel::wait_connected() const {
    wait_connected(state_->context->config.connect_timeout);
}

double Channel::default_timeout() const {
    return state_->context->config.io_timeout;
}

FieldType Channel::native_type() const {
    state_->attach();
    return connected() ? field_type(state_->id) : FieldType::Unknown;
}

std::size_t Channel::element_count() const {
    state_->attach();
    return connected() ? ca_element_count(state_->id) : 0;
}

bool Channel::read_access() const {
    state_->attach();
    return connected() && ca_read_access(state_->id) != 0;
}

bool Channel::write_access() const {
    state_->attach();
    return connected() && ca_write_access(state_->id) != 0;
}

std::string Channel::host() const {
    state_->attach();
    if (!connected()) return {};
    char buf[256] = {};
    ca_get_host_name(state_->id, buf, sizeof buf);
    return buf;
}

namespace {

// Issues one get-callback of `type`/`count` and waits for the reply, decoding it with `on_reply`.
void get_raw(const std::shared_ptr<detail::ChannelState>& st, long type, unsigned long count,
             std::function<void(long, long, const void*)> on_reply, Clock::time_point deadline) {
    auto p = st->add_pending();
    p->on_reply = std::move(on_reply);
    const int rc = ca_array_get_callback(type, count, st->id, &detail::pending_callback, p.get());
    if (rc != ca::ECA_NORMAL) {
        st->take_pending(p.get());
        throw CaError(st->name, "get", rc, "");
    }
    ca_flush_io();
    if (!p->wait_until(deadline)) throw CaError(st->name, "get", ca::ECA_TIMEOUT, "no reply in time");
    if (p->status != ca::ECA_NORMAL) throw CaError(st->name, "get", p->status, "");
}

}  // namespace

template <class T>
Timed<T> Channel::get_timed(double timeout) const {
    const auto deadline = deadline_after(timeout < 0 ? default_timeout() : timeout);
    state_->attach();
    state_->wait_connected_until(deadline, "get");
    detail::check_not_in_callback(state_->name, "get");
    const FieldType native = field_type(state_->id);
    long type;
    if constexpr (std::is_same_v<T, EnumValue>) {
        type = ca::dbr_code(ca::DBR_ENUM, ca::FAMILY_CTRL);
    } else {
        type =
            ca::dbr_code(detail::request_base<typename detail::element_of<T>::type>(native), ca::FAMILY_TIME);
    }
    // Count 0 asks for the server's current length (dynamic arrays, protocol minor >= 13).
    const unsigned long count = detail::is_vector<T>::value ? 0 : 1;
    auto result = std::make_shared<Timed<T>>();
    get_raw(
        state_, type, count,
        [result](long t, long n, const void* dbr) { detail::decode(t, n, dbr, *result); }, deadline);
    return std::move(*result);
}

Control Channel::control(double timeout) const {
    const auto deadline = deadline_after(timeout < 0 ? default_timeout() : timeout);
    state_->attach();
    state_->wait_connected_until(deadline, "get control");
    detail::check_not_in_callback(state_->name, "get control");
    const FieldType native = field_type(state_->id);
    const long base = native == FieldType::Unknown ? ca::DBR_DOUBLE : static_cast<long>(native);
    auto result = std::make_shared<Control>();
    result->type = native;
    get_raw(
        state_, ca::dbr_code(base, ca::FAMILY_CTRL), 1,
        [result, base](long, long, const void* dbr) {
            const auto* b = static_cast<const unsigned char*>(dbr);
            Control& c = *result;
            const auto head = detail::load<ca::dbr_head>(b);
            c.alarm_status = head.status;
            c.severity = static_cast<AlarmSeverity>(head.severity);
            auto units = [&](std::size_t at) {
                const char* s = reinterpret_cast<const char*>(b + at);
                c.units.assign(s, strnlen(s, ca::MAX_UNITS_SIZE));
            };
            // Limit order in every GR/CTRL struct: display hi, display lo, alarm hi, warning hi,
            // warning lo, alarm lo, control hi, control lo (facts B.4).
            auto limits = [&](auto tag, std::size_t at) {
                using L = decltype(tag);
                double* dst[8] = {&c.display_high, &c.display_low, &c.alarm_high,   &c.warning_high,
                                  &c.warning_low,  &c.alarm_low,   &c.control_high, &c.control_low};
                for (int i = 0; i < 8; ++i)
                    *dst[i] = static_cast<double>(detail::load<L>(b + at + i * sizeof(L)));
            };
            switch (base) {
                case ca::DBR_DOUBLE:
                    c.precision = detail::load<std::int16_t>(b + 4);
                    units(8);
                    limits(double{}, 16);
                    break;
                case ca::DBR_FLOAT:
                    c.precision = detail::load<std::int16_t>(b + 4);
                    units(8);
                    limits(float{}, 16);
                    break;
                case ca::DBR_SHORT:
                    units(4);
                    limits(std::int16_t{}, 12);
                    break;
                case ca::DBR_LONG:
                    units(4);
                    limits(std::int32_t{}, 12);
                    break;
                case ca::DBR_CHAR:
                    units(4);
                    limits(std::uint8_t{}, 12);
                    break;
                case ca::DBR_ENUM: {
                    const int n = std::min<int>(detail::load<std::int16_t>(b + 4), ca::MAX_ENUM_STATES);
                    for (int i = 0; i < n; ++i) {
                        const char* s = reinterpret_cast<const char*>(b + 6 + i * ca::MAX_ENUM_STRING_SIZE);
                        c.enum_strings.emplace_back(s, strnlen(s, ca::MAX_ENUM_STRING_SIZE));
                    }
                    break;
                }
                default:
                    break;
            }
        },
        deadline);
    return std::move(*result);
}

template <class T>
void Channel::put(const T& value) const {
    state_->attach();
    if (!connected()) throw CaError(state_->name, "put", ca::ECA_DISCONN, "");
    const Encoded e = encode(value, field_type(state_->id));
    const int rc = ca_array_put(e.type, e.count, state_->id, e.bytes.data());
    if (rc != ca::ECA_NORMAL) throw CaError(state_->name, "put", rc, "");
    ca_flush_io();
}

template <class T>
PutCompletion Channel::put_callback(const T& value,
                                    std::function<void(bool, const std::string&)> done) const {
    state_->attach();
    if (!connected()) throw CaError(state_->name, "put-callback", ca::ECA_DISCONN, "");
    const Encoded e = encode(value, field_type(state_->id));
    auto p = state_->add_pending();
    p->on_done = std::move(done);
    const int rc = ca_array_put_callback(e.type, e.count, state_->id, e.bytes.data(),
                                         &detail::pending_callback, p.get());
    if (rc != ca::ECA_NORMAL) {
        state_->take_pending(p.get());
        throw CaError(state_->name, "put-callback", rc, "");
    }
    ca_flush_io();
    auto s = std::make_shared<detail::PutState>();
    s->channel = state_;
    s->pending = std::move(p);
    return PutCompletion(std::move(s));
}

PutCompletion::PutCompletion(std::shared_ptr<detail::PutState> s) : state_(std::move(s)) {}
PutCompletion::~PutCompletion() = default;
PutCompletion::PutCompletion(PutCompletion&&) noexcept = default;
PutCompletion& PutCompletion::operator=(PutCompletion&&) noexcept = default;

bool PutCompletion::done() const {
    if (!state_) return true;
    std::lock_guard lk(state_->pending->m);
    return state_->pending->done;
}

bool PutCompletion::wait(double timeout) const {
    if (!state_) return true;
    detail::check_not_in_callback(state_->channel->name, "put-callback wait");
    auto& p = *state_->pending;
    if (!p.wait_until(deadline_after(timeout))) return false;
    if (p.status != ca::ECA_NORMAL) throw CaError(state_->channel->name, "put-callback", p.status, "");
    return true;
}

void PutCompletion::wait_or_throw(double timeout) const {
    if (!wait(timeout))
        throw CaError(state_->channel->name, "put-callback", ca::ECA_TIMEOUT,
                      "not completed within " + std::to_string(timeout) + " s");
}

#define ALIGND_CA_VALUE_TYPE(T)                                                                              \
    template Timed<T> Channel::get_timed<T>(double) const;                                                   \
    template void Channel::put<T>(const T&) const;                                                           \
    template PutCompletion Channel::put_callback<T>(const T&, std::function<void(bool, const std::string&)>) \
        const;
ALIGND_CA_VALUE_TYPE(double)
ALIGND_CA_VALUE_TYPE(float)
ALIGND_CA_VALUE_TYPE(std::int32_t)
ALIGND_CA_VALUE_TYPE(std::int16_t)
ALIGND_CA_VALUE_TYPE(std::uint16_t)
ALIGND_CA_VALUE_TYPE(std::uint8_t)
ALIGND_CA_VALUE_TYPE(std::string)
ALIGND_CA_VALUE_TYPE(std::vector<double>)
ALIGND_CA_VALUE_TYPE(std::vector<float>)
ALIGND_CA_VALUE_TYPE(std::vector<std::int32_t>)
ALIGND_CA_VALUE_TYPE(std::vector<std::int16_t>)
ALIGND_CA_VALUE_TYPE(std::vector<std::uint16_t>)
ALIGND_CA_VALUE_TYPE(std::vector<std::uint8_t>)
#undef ALIGND_CA_VALUE_TYPE
template Timed<EnumValue> Channel::get_timed<EnumValue>(double) const;

}  // namespace alignd::epics
