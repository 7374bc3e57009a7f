// Channel Access client: the public face of the libca wrapper. Nothing here exposes libca's API;
// epics/ca_api.h and the implementation files are the only places that see it.
//
//   Context ctx(Config::from_env().with_addr_list("127.0.0.1:5064").with_auto_addr_list(false));
//   Channel pv(ctx, "BL:m1.RBV");
//   pv.wait_connected(2.0);
//   double x = pv.get<double>();
//   pv.put_wait(1.5, 10.0);                       // put-callback, waits for completion
//   auto sub = pv.subscribe<double>([](const Timed<double>& v) { ... });
//
// Threads: callbacks (connection, subscription, put completion) run on libca's own threads
// (preemptive mode); they must not block for long and must not wait on other CA operations of the
// same context. Every Channel method attaches the calling thread to the channel's context first, so
// any thread may call them (but not from inside a callback, where libca forbids waiting).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"

namespace alignd::epics {

// A CA operation failed: carries the PV name, the operation and libca's message.
class CaError : public Error {
public:
    CaError(std::string pv, std::string operation, int status, const std::string& detail);
    const std::string& pv() const { return pv_; }
    int status() const { return status_; }  // the ECA code (0 when the failure is not libca's)
    bool timed_out() const;

private:
    std::string pv_;
    int status_;
};

// Client configuration, a value: built from the environment, overridable in code. libca reads its
// settings from the process environment when a context is created, so Context applies these values
// to the environment (setenv) right before ca_context_create.
struct Config {
    std::optional<std::string> addr_list;  // EPICS_CA_ADDR_LIST
    std::optional<bool> auto_addr_list;    // EPICS_CA_AUTO_ADDR_LIST
    // EPICS_CA_MAX_ARRAY_BYTES. When the environment does not set it, from_env() picks 128 MiB so that
    // a 4096x4096 frame of 32-bit pixels (64 MiB) fits with room to spare.
    std::size_t max_array_bytes = kDefaultMaxArrayBytes;
    double connect_timeout = 5.0;  // seconds; ALIGND_CA_CONNECT_TIMEOUT
    double io_timeout = 5.0;       // seconds, default for get/put; ALIGND_CA_IO_TIMEOUT

    static constexpr std::size_t kDefaultMaxArrayBytes = std::size_t{128} << 20;

    // Reads EPICS_CA_ADDR_LIST, EPICS_CA_AUTO_ADDR_LIST, EPICS_CA_MAX_ARRAY_BYTES and the two
    // ALIGND_CA_* timeouts; a malformed number throws InvalidInput naming the variable.
    static Config from_env();
    Config& with_addr_list(std::string list) {
        addr_list = std::move(list);
        return *this;
    }
    Config& with_auto_addr_list(bool on) {
        auto_addr_list = on;
        return *this;
    }
    Config& with_max_array_bytes(std::size_t bytes) {
        max_array_bytes = bytes;
        return *this;
    }
    Config& with_connect_timeout(double s) {
        connect_timeout = s;
        return *this;
    }
    Config& with_io_timeout(double s) {
        io_timeout = s;
        return *this;
    }
};

namespace detail {
struct ContextState;
struct ChannelState;
struct SubscriptionState;
struct PutState;
}  // namespace detail

// A libca client context with preemptive callbacks, owned by exactly one object. Channels keep
// its internals alive, so destroying the Context before its channels is safe (the libca context
// then goes away with the last channel).
class Context {
public:
    explicit Context(const Config& config = Config::from_env());
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    // Attaches the calling thread to this context (a no-op when already attached).
    void attach() const;
    const Config& config() const;
    // libca's own context pointer, for code that must compare identities.
    const void* native() const;

private:
    friend class Channel;
    std::shared_ptr<detail::ContextState> state_;
};

// libca's protocol version string, e.g. "4.13".
std::string libca_version();

enum class FieldType {
    Unknown = -1,
    String = 0,
    Short = 1,
    Float = 2,
    Enum = 3,
    Char = 4,
    Long = 5,
    Double = 6
};
std::string to_string(FieldType t);

enum class AlarmSeverity : std::int16_t { None = 0, Minor = 1, Major = 2, Invalid = 3 };

// Event selection of a subscription (caeventmask.h).
enum class Events : unsigned { Value = 1, Log = 2, Alarm = 4, Property = 8 };
constexpr Events operator|(Events a, Events b) {
    return static_cast<Events>(static_cast<unsigned>(a) | static_cast<unsigned>(b));
}

// An enum PV's state: its index and the state string the server defines for it.
struct EnumValue {
    std::uint16_t index = 0;
    std::string text;
};

// A value with the metadata of DBR_TIME: timestamp, alarm status and severity.
template <class T>
struct Timed {
    T value{};
    std::int16_t alarm_status = 0;  // alarm.h: NO_ALARM 0, READ 1, ... HWLIMIT 11, ... UDF 17
    AlarmSeverity severity = AlarmSeverity::None;
    std::chrono::system_clock::time_point stamp{};  // the server's timestamp (zero when it sends none)
};

// Control metadata (DBR_CTRL of the native type). Numeric limits are doubles whatever the type.
struct Control {
    FieldType type = FieldType::Unknown;
    std::string units;
    int precision = 0;  // floating-point types only
    double display_low = 0, display_high = 0;
    double alarm_low = 0, warning_low = 0, warning_high = 0, alarm_high = 0;
    double control_low = 0, control_high = 0;
    std::vector<std::string> enum_strings;  // enum PVs only
    std::int16_t alarm_status = 0;
    AlarmSeverity severity = AlarmSeverity::None;
};

enum class Connection { Connected, Disconnected };

// The pending completion of a put-callback. Its destructor does not wait; the completion (or a
// disconnect) is still delivered to the optional callback. done() and wait() report completion
// only after that callback has returned.
class PutCompletion {
public:
    PutCompletion() = default;
    ~PutCompletion();
    PutCompletion(PutCompletion&&) noexcept;
    PutCompletion& operator=(PutCompletion&&) noexcept;

    bool done() const;
    // Waits up to `timeout` seconds; true when the server completed the put, false on timeout.
    // Throws CaError when the put completed with an error (or the channel disconnected).
    bool wait(double timeout) const;
    // Like wait(), but a timeout throws CaError naming the PV.
    void wait_or_throw(double timeout) const;

private:
    friend class Channel;
    explicit PutCompletion(std::shared_ptr<detail::PutState> s);
    std::shared_ptr<detail::PutState> state_;
};

// A subscription; the callback stops when this object is destroyed (it may still be running on a
// libca thread during the destructor, which waits for it).
class Subscription {
public:
    Subscription() = default;
    ~Subscription();
    Subscription(Subscription&&) noexcept;
    Subscription& operator=(Subscription&&) noexcept;
    explicit operator bool() const { return state_ != nullptr; }

private:
    friend class Channel;
    explicit Subscription(std::shared_ptr<detail::SubscriptionState> s);
    std::shared_ptr<detail::SubscriptionState> state_;
};

// A channel to one PV. libca reconnects it by itself after a drop; wait_connected() waits for that.
// Supported value types T: double, float, std::int32_t, std::int16_t, std::uint16_t, std::uint8_t,
// std::string, EnumValue (get only), and std::vector of the numeric ones (sized to the server's
// current element count).
class Channel {
public:
    // Runs on the libca thread just after connected() changed, so it sees the new state (and a
    // thread woken by wait_connected() may run before it returns).
    using ConnectionCallback = std::function<void(Connection)>;

    Channel(const Context& ctx, std::string name, ConnectionCallback on_connection = {});
    ~Channel();
    Channel(Channel&&) noexcept;
    Channel& operator=(Channel&&) noexcept;

    const std::string& name() const;
    bool connected() const;
    // Waits for the channel to be connected; throws CaError (timeout) naming the PV.
    void wait_connected(double timeout) const;
    void wait_connected() const;  // with the context's connect_timeout

    // Valid while connected (Unknown / 0 / false otherwise).
    FieldType native_type() const;
    std::size_t element_count() const;
    bool read_access() const;
    bool write_access() const;
    std::string host() const;  // "host:port" of the server, empty when not connected

    // Reads with DBR_TIME of the type matching T. timeout < 0 means the context's io_timeout.
    template <class T>
    Timed<T> get_timed(double timeout = -1) const;
    template <class T>
    T get(double timeout = -1) const {
        return get_timed<T>(timeout).value;
    }
    Control control(double timeout = -1) const;

    // Fire-and-forget write (errors from the server are logged by the context).
    template <class T>
    void put(const T& value) const;
    void put(const char* value) const { put(std::string(value)); }
    // Write with completion notification.
    template <class T>
    PutCompletion put_callback(const T& value,
                               std::function<void(bool ok, const std::string& message)> done = {}) const;
    // put_callback, then wait for its completion; a timeout or failure throws CaError.
    template <class T>
    void put_wait(const T& value, double timeout = -1) const {
        put_callback(value).wait_or_throw(timeout < 0 ? default_timeout() : timeout);
    }

    // Delivers typed values (first the current one, then on every event in `events`). Array
    // subscriptions use the server's current element count.
    template <class T>
    Subscription subscribe(std::function<void(const Timed<T>&)> on_value,
                           Events events = Events::Value | Events::Alarm) const;

private:
    double default_timeout() const;
    std::shared_ptr<detail::ChannelState> state_;
};

}  // namespace alignd::epics
