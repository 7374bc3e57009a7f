// SharedPV: state, posting and the conversion of posted values to the native form.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "epics/server/circuit.h"
#include "epics/server/pv_impl.h"

namespace alignd::epics {
namespace server {
namespace {

bool parse(const std::string& s, double& out) {
    const char* b = s.c_str();
    char* end = nullptr;
    out = std::strtod(b, &end);
    if (end == b) return false;
    while (*end == ' ' || *end == '\t') ++end;
    return *end == '\0';
}

// Element i of v as a number for a PV with the given enum states (a state name is its index).
double number_of(const Value& v, std::size_t i, const Metadata& meta, const std::string& what) {
    if (v.kind() != Value::Kind::String && v.kind() != Value::Kind::StringArray) return v.as_double(i);
    const std::string s = v.as_string(i);
    const auto& st = meta.enum_strings;
    if (auto it = std::find(st.begin(), st.end(), s); it != st.end()) return double(it - st.begin());
    double d = 0;
    if (!parse(s, d)) throw ServerError("PV " + what + ": \"" + s + "\" is not a number");
    return d;
}

template <class D>
D clamp_to(double d) {
    if constexpr (std::is_integral_v<D>) {
        if (std::isnan(d)) return 0;
        if (d >= double(std::numeric_limits<D>::max())) return std::numeric_limits<D>::max();
        if (d <= double(std::numeric_limits<D>::min())) return std::numeric_limits<D>::min();
    } else if constexpr (std::is_same_v<D, float>) {
        // Beyond float's range the cast is undefined: saturate to infinity.
        if (d > std::numeric_limits<float>::max()) return std::numeric_limits<float>::infinity();
        if (d < -std::numeric_limits<float>::max()) return -std::numeric_limits<float>::infinity();
    }
    return static_cast<D>(d);
}

template <class D>
constexpr Value::Kind array_kind() {
    if constexpr (std::is_same_v<D, double>) return Value::Kind::DoubleArray;
    if constexpr (std::is_same_v<D, float>) return Value::Kind::FloatArray;
    if constexpr (std::is_same_v<D, std::int32_t>) return Value::Kind::Int32Array;
    if constexpr (std::is_same_v<D, std::int16_t>) return Value::Kind::Int16Array;
    if constexpr (std::is_same_v<D, std::uint16_t>) return Value::Kind::UInt16Array;
    return Value::Kind::UInt8Array;
}

template <class D>
Value numeric_array(const Value& v, const Metadata& meta, const std::string& what) {
    if (v.kind() == array_kind<D>()) return v;
    std::vector<D> out(v.count());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = clamp_to<D>(number_of(v, i, meta, what));
    return Value(std::move(out));
}

}  // namespace

Value to_native(NativeType type, std::size_t max_count, const Value& v, const Metadata& meta,
                const std::string& what) {
    if (v.count() > max_count)
        throw ServerError("PV " + what + ": " + std::to_string(v.count()) + " elements posted, at most " +
                          std::to_string(max_count) + " allowed");
    if (max_count == 1) {
        if (v.count() != 1) throw ServerError("PV " + what + ": a scalar PV needs exactly one element");
        switch (type) {
            case NativeType::String:
                return v.kind() == Value::Kind::String ? v : Value(v.as_string(0));
            case NativeType::Double:
            case NativeType::Float:
                return v.kind() == Value::Kind::Double ? v : Value(number_of(v, 0, meta, what));
            case NativeType::Enum:
            case NativeType::Short:
            case NativeType::Char:
            case NativeType::Long:
                if (v.kind() == Value::Kind::Int32) return v;
                return Value(clamp_to<std::int32_t>(number_of(v, 0, meta, what)));
        }
    }
    switch (type) {
        case NativeType::String: {
            if (v.kind() == Value::Kind::StringArray) return v;
            std::vector<std::string> s(v.count());
            for (std::size_t i = 0; i < s.size(); ++i) s[i] = v.as_string(i);
            return Value(std::move(s));
        }
        case NativeType::Double:
            return numeric_array<double>(v, meta, what);
        case NativeType::Float:
            return numeric_array<float>(v, meta, what);
        case NativeType::Long:
            return numeric_array<std::int32_t>(v, meta, what);
        case NativeType::Char:
            return numeric_array<std::uint8_t>(v, meta, what);
        case NativeType::Enum:
            return numeric_array<std::uint16_t>(v, meta, what);
        case NativeType::Short:
            if (v.kind() == Value::Kind::UInt16Array) return v;
            return numeric_array<std::int16_t>(v, meta, what);
    }
    return v;
}

}  // namespace server

void SharedPV::Impl::attach(const std::shared_ptr<server::Listener>& l) {
    std::lock_guard lock(mu);
    std::erase_if(listeners, [](const auto& w) { return w.expired(); });
    listeners.push_back(l);
}

void SharedPV::Impl::notify(std::uint16_t events) {
    std::vector<std::shared_ptr<server::Listener>> targets;
    {
        std::lock_guard lock(mu);
        for (const auto& w : listeners)
            if (auto l = w.lock(); l && (l->mask & events)) targets.push_back(std::move(l));
    }
    for (auto& l : targets) {
        std::weak_ptr<server::Listener> w = l;
        l->notifier->push([w, events] {
            if (auto s = w.lock(); s && s->circuit) s->circuit->on_event(*s, events);
        });
    }
}

SharedPV::SharedPV(NativeType type, std::size_t max_count, Value initial, Metadata metadata, Access access)
    : impl_(std::make_shared<Impl>()) {
    if (max_count == 0) throw ServerError("SharedPV: the element count must be at least 1");
    if (static_cast<unsigned>(type) > 6) throw ServerError("SharedPV: unknown native type");
    impl_->type = type;
    impl_->max_count = max_count;
    impl_->access = std::move(access);
    auto st = std::make_shared<server::PvState>();
    st->value = server::to_native(type, max_count, initial, metadata, "(new)");
    st->stamp = std::chrono::system_clock::now();
    st->meta = std::make_shared<const Metadata>(std::move(metadata));
    if (max_count == 1 && type != NativeType::String)
        impl_->last_value_event = impl_->last_log_event = st->value.as_double();
    impl_->state = std::move(st);
}

NativeType SharedPV::native_type() const {
    return impl_->type;
}
std::size_t SharedPV::max_count() const {
    return impl_->max_count;
}

void SharedPV::post(Value v) {
    const auto cur = impl_->snapshot();
    post(std::move(v), cur->alarm, std::chrono::system_clock::now());
}

void SharedPV::post(Value v, Alarm alarm, Timestamp stamp) {
    // Convert outside the lock (a frame may be large), then swap under it.
    Value native = server::to_native(impl_->type, impl_->max_count, v, *impl_->snapshot()->meta, "(posted)");
    const bool numeric_scalar = impl_->max_count == 1 && impl_->type != NativeType::String;
    const double x = numeric_scalar ? native.as_double() : 0.0;
    std::uint16_t ev = 0;
    {
        std::lock_guard lock(impl_->mu);
        // recGblCheckDeadband: an event when |x - last| is not within the deadband (NaN included).
        auto outside = [&](std::optional<double>& last, double band) {
            if (!numeric_scalar || band < 0 || !last || !(std::fabs(x - *last) <= band)) {
                last = x;
                return true;
            }
            return false;
        };
        if (outside(impl_->last_value_event, impl_->deadband.value)) ev |= server::DBE_VALUE;
        if (outside(impl_->last_log_event, impl_->deadband.archive)) ev |= server::DBE_LOG;
        auto st = std::make_shared<server::PvState>();
        st->value = std::move(native);
        st->alarm = alarm;
        st->stamp = stamp;
        st->meta = impl_->state->meta;
        st->sequence = impl_->state->sequence + 1;
        if (!(alarm == impl_->state->alarm)) ev |= server::DBE_ALARM;
        impl_->state = std::move(st);
    }
    if (ev) impl_->notify(ev);
}

void SharedPV::post_alarm(Alarm alarm) {
    {
        std::lock_guard lock(impl_->mu);
        auto st = std::make_shared<server::PvState>(*impl_->state);
        ++st->sequence;
        st->alarm = alarm;
        st->stamp = std::chrono::system_clock::now();
        impl_->state = std::move(st);
    }
    impl_->notify(server::DBE_ALARM);
}

void SharedPV::set_metadata(Metadata m) {
    auto meta = std::make_shared<const Metadata>(std::move(m));
    {
        std::lock_guard lock(impl_->mu);
        auto st = std::make_shared<server::PvState>(*impl_->state);
        ++st->sequence;
        st->meta = std::move(meta);
        impl_->state = std::move(st);
    }
    impl_->notify(server::DBE_PROPERTY);
}

void SharedPV::set_access(Access a) {
    {
        std::lock_guard lock(impl_->mu);
        impl_->access = std::move(a);
    }
    impl_->notify(server::kAccessChanged);
}

void SharedPV::set_deadband(Deadband d) {
    std::lock_guard lock(impl_->mu);
    impl_->deadband = d;
}

Deadband SharedPV::deadband() const {
    std::lock_guard lock(impl_->mu);
    return impl_->deadband;
}

Value SharedPV::value() const {
    return impl_->snapshot()->value;
}
Alarm SharedPV::alarm() const {
    return impl_->snapshot()->alarm;
}
Timestamp SharedPV::timestamp() const {
    return impl_->snapshot()->stamp;
}
Metadata SharedPV::metadata() const {
    return *impl_->snapshot()->meta;
}
Access SharedPV::access() const {
    return impl_->access_rules();
}

void SharedPV::on_put(PutHandler handler) {
    auto h = handler ? std::make_shared<const PutHandler>(std::move(handler)) : nullptr;
    std::lock_guard lock(impl_->mu);
    impl_->handler = std::move(h);
}

}  // namespace alignd::epics
