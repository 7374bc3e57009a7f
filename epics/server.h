// The project's own Channel Access server (protocol 4.13), in the spirit of pvxs's SharedPV:
//
//     epics::Server server(epics::ServerConfig::from_env().port(5064));
//     epics::SharedPV rbv(epics::NativeType::Double, 1, 0.0, {.units = "mm", .precision = 3});
//     rbv.set_access({.read_only = true});
//     server.add("M1.RBV", rbv);
//     rbv.post(1.25);                                   // monitors fire, from any thread
//
//     epics::SharedPV val(epics::NativeType::Double, 1, 0.0);
//     val.on_put([&](epics::PutOperation op) {          // runs on the server's I/O thread: be quick
//         start_move(op.value().as_double(), [op, val]() mutable { val.post(op.value()); op.complete(); });
//     });
//     server.add("M1", val);                            // "M1" and "M1.VAL" are the same PV
//
// Values are immutable and share their array storage, so posting a camera frame moves it in
// once and every client encodes straight from it. docs/ca-server.md describes the protocol
// coverage, conversions, access rules and limits.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/error.h"

namespace alignd::epics {

// A server that cannot start (port in use, bad interface) or a misuse of the API (duplicate name,
// value of the wrong shape). The message names the PV or the address involved.
class ServerError : public Error {
public:
    using Error::Error;
};

// The CA native field types (DBF/DBR base codes on the wire).
enum class NativeType : std::uint16_t {
    String = 0,
    Short = 1,
    Float = 2,
    Enum = 3,
    Char = 4,
    Long = 5,
    Double = 6
};

// An immutable value: a scalar double, int32 or string, or an array of one native element type.
// Arrays are held by shared pointer: copying a Value never copies the elements. uint16 arrays are
// carried bit for bit as CA shorts (areaDetector UInt16 images over FTVL=SHORT).
class Value {
public:
    enum class Kind {
        Double,
        Int32,
        String,
        DoubleArray,
        FloatArray,
        Int32Array,
        Int16Array,
        UInt16Array,
        UInt8Array,
        StringArray
    };

    Value() : v_(0.0) {}
    Value(double v) : v_(v) {}
    Value(std::int32_t v) : v_(v) {}
    Value(std::string v) : v_(std::move(v)) {}
    Value(const char* v) : v_(std::string(v)) {}
    Value(std::vector<double> v);
    Value(std::vector<float> v);
    Value(std::vector<std::int32_t> v);
    Value(std::vector<std::int16_t> v);
    Value(std::vector<std::uint16_t> v);
    Value(std::vector<std::uint8_t> v);
    Value(std::vector<std::string> v);

    Kind kind() const { return static_cast<Kind>(v_.index()); }
    bool is_array() const { return v_.index() >= 3; }
    std::size_t count() const;  // 1 for a scalar

    // Element i converted (strings parsed with strtod; unparsable -> NaN / 0), and formatted.
    double as_double(std::size_t i = 0) const;
    std::int32_t as_int(std::size_t i = 0) const;
    std::string as_string(std::size_t i = 0) const;

    // The elements when T is the stored element type (a scalar is a span of one), else empty.
    template <class T>
    std::span<const T> elements() const;

    bool operator==(const Value& other) const;

private:
    template <class T>
    using Arr = std::shared_ptr<const std::vector<T>>;
    std::variant<double, std::int32_t, std::string, Arr<double>, Arr<float>, Arr<std::int32_t>,
                 Arr<std::int16_t>, Arr<std::uint16_t>, Arr<std::uint8_t>, Arr<std::string>>
        v_;
};

enum class Severity : std::uint16_t { NoAlarm = 0, Minor = 1, Major = 2, Invalid = 3 };

// Alarm status codes are those of EPICS alarm.h (0 NO_ALARM, 3 HIHI, 4 HIGH, 7 STATE, 15 SOFT, 17 UDF ...).
struct Alarm {
    std::uint16_t status = 0;
    Severity severity = Severity::NoAlarm;
    bool operator==(const Alarm&) const = default;
};

using Timestamp = std::chrono::system_clock::time_point;

// What DBR_GR / DBR_CTRL / DBR_CLASS_NAME report. Limits are converted to the requested type.
struct Metadata {
    std::string units;  // at most 7 characters reach the client
    std::int16_t precision = 0;
    double display_low = 0, display_high = 0;
    double alarm_low = 0, warning_low = 0, warning_high = 0, alarm_high = 0;
    double control_low = 0, control_high = 0;
    std::vector<std::string> enum_strings;  // ENUM PVs: at most 16 states of 25 characters
    std::string class_name = "alignd";      // DBR_CLASS_NAME, e.g. "ai", "motor", "waveform"
    bool operator==(const Metadata&) const = default;
};

// Who may write. Reading is always allowed.
struct Access {
    bool read_only = false;
    // When not empty, only clients whose announced host name (CA_PROTO_HOST_NAME) matches one of
    // these, case-insensitively, may write.
    std::vector<std::string> write_hosts;
    bool operator==(const Access&) const = default;
};

// Monitor deadbands of a numeric scalar PV, like a record's MDEL and ADEL: a post raises
// DBE_VALUE only when the value moved by more than `value` since the last DBE_VALUE event, and
// DBE_LOG (DBE_ARCHIVE) only when it moved by more than `archive` since the last DBE_LOG event.
// Negative: every post raises the event (the default). 0: every change does, a repeat does not.
// Arrays and strings always raise both. Alarm changes raise DBE_ALARM whatever the deadbands.
struct Deadband {
    double value = -1;
    double archive = -1;
    bool operator==(const Deadband&) const = default;
};

class SharedPV;

// A client's write, handed to the PV's on_put handler. A cheap handle: copy it into a lambda to
// finish later from any thread. complete() or reject() ends it once (later calls do nothing).
// For WRITE_NOTIFY (put with callback) that sends the client its completion; for a plain WRITE
// complete() sends nothing and reject() sends a CA error. When the last copy is destroyed
// unfinished, the put is rejected with ECA_PUTFAIL.
class PutOperation {
public:
    const Value& value() const;       // the new value, already converted to the PV's native type
    const std::string& host() const;  // as announced by the client (may be empty)
    const std::string& user() const;
    const std::string& pv_name() const;
    bool wants_completion() const;  // true for a put with callback
    void complete();
    // status: an ECA code (376 ECA_NOWTACCESS, 160 ECA_PUTFAIL, 114 ECA_BADTYPE ...).
    void reject(std::uint32_t eca_status = 160, std::string message = {});

    struct State;
    explicit PutOperation(std::shared_ptr<State> s) : s_(std::move(s)) {}

private:
    std::shared_ptr<State> s_;
};

using PutHandler = std::function<void(PutOperation)>;

// A process variable: native type, maximum element count, current value with alarm and
// timestamp, metadata and access rules. A handle: copies refer to the same PV. Every method is
// thread-safe. The current element count of an array may be below `max_count` (clients asking
// for count 0 receive the current count).
class SharedPV {
public:
    SharedPV(NativeType type, std::size_t max_count, Value initial, Metadata metadata = {},
             Access access = {});

    NativeType native_type() const;
    std::size_t max_count() const;

    // Replaces the value (converted to the native type; throws ServerError if it does not fit)
    // and fires DBE_VALUE|DBE_LOG monitors (subject to the Deadband), plus DBE_ALARM when the
    // alarm changed.
    void post(Value v);
    void post(Value v, Alarm alarm, Timestamp stamp = std::chrono::system_clock::now());
    void post_alarm(Alarm alarm);   // DBE_ALARM monitors only
    void set_metadata(Metadata m);  // DBE_PROPERTY monitors
    void set_access(Access a);      // connected clients are told their new rights
    void set_deadband(Deadband d);  // applies from the next post

    Value value() const;
    Alarm alarm() const;
    Timestamp timestamp() const;
    Metadata metadata() const;
    Access access() const;
    Deadband deadband() const;

    // Called on the server's I/O thread for each client write the access rules allow. Without
    // a handler a write is posted as is and completed at once. The handler decides: usually it
    // posts op.value() (now or later) and calls op.complete().
    void on_put(PutHandler handler);

    struct Impl;
    std::shared_ptr<Impl> impl() const { return impl_; }

private:
    std::shared_ptr<Impl> impl_;
};

// Server settings, a value object: from_env() reads the EPICS_CAS_* variables, setters override.
class ServerConfig {
public:
    // EPICS_CAS_SERVER_PORT (else EPICS_CA_SERVER_PORT, else 5064), EPICS_CAS_INTF_ADDR_LIST
    // (first address; else 0.0.0.0), EPICS_CAS_BEACON_PERIOD (else EPICS_CA_BEACON_PERIOD, else
    // 15 s), EPICS_CAS_BEACON_ADDR_LIST (else 127.0.0.1) with EPICS_CA_REPEATER_PORT (5065).
    static ServerConfig from_env();

    ServerConfig& port(std::uint16_t p) {
        port_ = p;
        return *this;
    }  // UDP search and TCP; 0 = any
    ServerConfig& interface(std::string addr) {
        interface_ = std::move(addr);
        return *this;
    }
    ServerConfig& beacon_period(std::chrono::milliseconds p) {
        beacon_period_ = p;
        return *this;
    }
    ServerConfig& beacon_addresses(std::vector<std::string> host_ports) {
        beacons_ = std::move(host_ports);
        return *this;
    }
    ServerConfig& max_clients(std::size_t n) {
        max_clients_ = n;
        return *this;
    }
    // A circuit whose queued replies exceed this is dropped (monitor updates coalesce instead).
    ServerConfig& max_send_queue_bytes(std::size_t n) {
        max_send_queue_ = n;
        return *this;
    }
    // Largest client message payload accepted (large puts); bigger closes the circuit.
    ServerConfig& max_message_bytes(std::size_t n) {
        max_message_ = n;
        return *this;
    }
    // A circuit that accepts no byte for this long while data waits is dropped.
    ServerConfig& send_timeout(std::chrono::milliseconds t) {
        send_timeout_ = t;
        return *this;
    }

    // Answer a client's searches a second time after its emptied circuit closed, so that libca
    // does not park the channel on the dying circuit (docs/ca-server.md, "Idle-circuit race").
    // On by default; off only to measure the race.
    ServerConfig& rescue_searches(bool on) {
        rescue_searches_ = on;
        return *this;
    }

    std::uint16_t port() const { return port_; }
    const std::string& interface() const { return interface_; }
    std::chrono::milliseconds beacon_period() const { return beacon_period_; }
    const std::vector<std::string>& beacon_addresses() const { return beacons_; }
    std::size_t max_clients() const { return max_clients_; }
    std::size_t max_send_queue_bytes() const { return max_send_queue_; }
    std::size_t max_message_bytes() const { return max_message_; }
    std::chrono::milliseconds send_timeout() const { return send_timeout_; }
    bool rescue_searches() const { return rescue_searches_; }

private:
    std::uint16_t port_ = 5064;
    std::string interface_ = "0.0.0.0";
    std::chrono::milliseconds beacon_period_{15000};
    std::vector<std::string> beacons_{"127.0.0.1:5065"};
    std::size_t max_clients_ = 256;
    std::size_t max_send_queue_ = 256u << 20;
    std::size_t max_message_ = 128u << 20;
    std::chrono::milliseconds send_timeout_{30000};
    bool rescue_searches_ = true;
};

struct ServerStats {
    std::size_t circuits = 0;  // connected TCP clients
    std::size_t channels = 0;
    std::size_t subscriptions = 0;
    std::uint64_t circuits_dropped = 0;  // slow, stuck or misbehaving clients disconnected
};

// A running CA server: binds in the constructor (throws ServerError), serves from its own I/O
// thread, and on destruction disconnects every client and joins the thread.
class Server {
public:
    explicit Server(ServerConfig config = ServerConfig::from_env());
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    // Serves `pv` as `name` (a trailing ".VAL" is dropped: NAME and NAME.VAL are one PV).
    // Throws ServerError when the name is taken. PVs may be added while clients are connected.
    void add(std::string name, SharedPV pv);
    // Stops serving `name`; connected clients get CA_PROTO_SERVER_DISCONN for it.
    void remove(const std::string& name);

    std::uint16_t udp_port() const;
    std::uint16_t tcp_port() const;  // equals udp_port() unless that TCP port was taken
    const ServerConfig& config() const;
    ServerStats stats() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace alignd::epics
