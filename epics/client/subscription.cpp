// Subscriptions: typed values with timestamp and alarm delivered on libca's threads.
#include <spdlog/spdlog.h>

#include "epics/client/dbr.h"
#include "epics/client/state.h"

namespace alignd::epics {

namespace detail {

namespace {

void subscription_callback(event_handler_args args) {
    CallbackScope scope;
    auto* s = static_cast<SubscriptionState*>(args.usr);
    if (!s) return;
    if (args.status != ca::ECA_NORMAL || !args.dbr) {
        spdlog::warn("CA monitor of '{}': {}", s->channel->name, ca_message(args.status));
        return;
    }
    try {
        s->deliver(args.type, args.count, args.dbr);
    } catch (const std::exception& e) {
        spdlog::error("CA monitor of '{}': callback threw: {}", s->channel->name, e.what());
    }
}

}  // namespace

SubscriptionState::~SubscriptionState() {
    if (!id) return;
    try {
        channel->attach();
    } catch (const std::exception& e) {
        spdlog::error("CA monitor of '{}': cannot cancel: {}", channel->name, e.what());
        return;
    }
    // Blocks while the callback runs on another libca thread, so `deliver` is not used after this.
    ca_clear_subscription(id);
    ca_flush_io();
}

}  // namespace detail

Subscription::Subscription(std::shared_ptr<detail::SubscriptionState> s) : state_(std::move(s)) {}
Subscription::~Subscription() = default;
Subscription::Subscription(Subscription&&) noexcept = default;
Subscription& Subscription::operator=(Subscription&&) noexcept = default;

template <class T>
Subscription Channel::subscribe(std::function<void(const Timed<T>&)> on_value, Events events) const {
    state_->attach();
    const short t = ca_field_type(state_->id);
    const FieldType native = (t >= 0 && t <= 6) ? static_cast<FieldType>(t) : FieldType::Unknown;
    const long type =
        ca::dbr_code(detail::request_base<typename detail::element_of<T>::type>(native), ca::FAMILY_TIME);
    auto s = std::make_shared<detail::SubscriptionState>();
    s->channel = state_;
    s->deliver = [fn = std::move(on_value)](long type, long count, const void* dbr) {
        Timed<T> v;
        detail::decode(type, count, dbr, v);
        fn(v);
    };
    // Count 0: the server's current length, re-evaluated on every update. libca installs the
    // subscription on connection and re-installs it after every reconnection.
    const unsigned long count = detail::is_vector<T>::value ? 0 : 1;
    const int rc = ca_create_subscription(type, count, state_->id, static_cast<long>(events),
                                          &detail::subscription_callback, s.get(), &s->id);
    if (rc != ca::ECA_NORMAL) {
        s->id = nullptr;
        throw CaError(state_->name, "subscribe", rc, "");
    }
    ca_flush_io();
    return Subscription(std::move(s));
}

#define ALIGND_CA_SUBSCRIBE(T) \
    template Subscription Channel::subscribe<T>(std::function<void(const Timed<T>&)>, Events) const;
ALIGND_CA_SUBSCRIBE(double)
ALIGND_CA_SUBSCRIBE(float)
ALIGND_CA_SUBSCRIBE(std::int32_t)
ALIGND_CA_SUBSCRIBE(std::int16_t)
ALIGND_CA_SUBSCRIBE(std::uint16_t)
ALIGND_CA_SUBSCRIBE(std::uint8_t)
ALIGND_CA_SUBSCRIBE(std::string)
ALIGND_CA_SUBSCRIBE(std::vector<double>)
ALIGND_CA_SUBSCRIBE(std::vector<float>)
ALIGND_CA_SUBSCRIBE(std::vector<std::int32_t>)
ALIGND_CA_SUBSCRIBE(std::vector<std::int16_t>)
ALIGND_CA_SUBSCRIBE(std::vector<std::uint16_t>)
ALIGND_CA_SUBSCRIBE(std::vector<std::uint8_t>)
#undef ALIGND_CA_SUBSCRIBE

}  // namespace alignd::epics
