// Internal: one client's TCP circuit, independent of the socket: bytes in, bytes out. The
// server's I/O thread moves bytes between it and the socket; the fuzz target drives it directly.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "epics/server.h"
#include "epics/server/notifier.h"
#include "epics/server/registry.h"
#include "epics/server/wire.h"

namespace alignd::epics::server {

struct CircuitLimits {
    std::size_t max_send_queue = 256u << 20;
    std::size_t max_message = 128u << 20;
    std::uint16_t tcp_port = 0;  // announced in replies to searches over TCP
};

struct Channel;
struct Subscription;

class Circuit : public std::enable_shared_from_this<Circuit> {
public:
    Circuit(std::shared_ptr<Notifier> notifier, const Registry& registry, CircuitLimits limits,
            std::string peer);
    ~Circuit();
    Circuit(const Circuit&) = delete;
    Circuit& operator=(const Circuit&) = delete;

    // Receive side: the socket reads into rx_space(), then rx_commit() parses and handles every
    // complete message. False means the circuit must be closed (reason()).
    std::span<std::uint8_t> rx_space();
    bool rx_commit(std::size_t n);
    bool feed(std::span<const std::uint8_t> bytes);  // rx_space + copy + rx_commit

    // Send side: the next bytes to write (empty when nothing waits), then how many went out.
    std::span<const std::uint8_t> tx_front();
    void tx_consumed(std::size_t n);
    bool tx_pending() const { return !out_.empty(); }
    // False when the reply backlog passed the limit: the client is too slow and is dropped.
    bool healthy() const { return healthy_; }
    const std::string& reason() const { return reason_; }
    const std::string& peer() const { return peer_; }

    // I/O-thread entry points for cross-thread work.
    void on_event(Listener& l, std::uint16_t events);
    void put_done(std::uint32_t sid, std::uint16_t command, std::uint16_t data_type, std::uint32_t count,
                  std::uint32_t ioid, std::uint32_t status, const std::string& message);
    void disconnect_pv(const std::string& canonical);  // CA_PROTO_SERVER_DISCONN
    void send_version();

    std::size_t channel_count() const { return channels_.size(); }
    // True when the client's last channel on this circuit was cleared (or disconnected by the
    // server) and none was created since: libca shuts such a circuit down at once.
    bool emptied() const { return emptied_ && channels_.empty(); }
    std::chrono::steady_clock::time_point emptied_at() const { return emptied_at_; }
    std::size_t subscription_count() const { return subs_.size(); }

private:
    struct Out {
        std::unique_ptr<std::uint8_t[]> data;
        std::size_t size = 0;
        std::size_t cap = 0;
        std::size_t sent = 0;
        bool counted = false;                // a reply counted against max_send_queue
        std::shared_ptr<Subscription> lazy;  // a monitor update, encoded when it reaches the front
    };

    bool handle(const wire::Header& h, std::span<const std::uint8_t> payload);
    void resize_rx(std::size_t cap);
    bool fail(std::string reason);

    void on_create(const wire::Header& h, std::span<const std::uint8_t> payload);
    void on_clear(const wire::Header& h);
    void on_read(const wire::Header& h);
    void on_write(const wire::Header& h, std::span<const std::uint8_t> payload);
    void on_event_add(const wire::Header& h, std::span<const std::uint8_t> payload);
    void on_event_cancel(const wire::Header& h);
    void on_search(const wire::Header& h, std::span<const std::uint8_t> payload);
    void on_host_name(std::string host);

    Channel* channel(std::uint32_t sid);
    std::uint8_t rights(const Channel& ch) const;
    void queue_update(const std::shared_ptr<Subscription>& s);
    void encode_update(Out& o);
    void remove_subscription(std::uint32_t subid);

    // Output helpers: header (+ payload) appended to the queue.
    std::uint8_t* reserve(std::size_t n);  // n bytes at the end of the queue (small or big item)
    void message(std::uint16_t command, std::uint16_t data_type, std::uint32_t count, std::uint32_t p1,
                 std::uint32_t p2, std::span<const std::uint8_t> payload = {});
    void error(const wire::Header& req, std::uint32_t cid, std::uint32_t status, std::string_view text);
    // A DBR reply (READ_NOTIFY, READ, EVENT_ADD): encodes straight into the queue.
    void dbr_reply(std::uint16_t command, std::uint16_t type, std::uint32_t req_count, const Channel& ch,
                   std::uint32_t p2, bool status_in_p1);

    std::shared_ptr<Notifier> notifier_;
    const Registry& registry_;
    CircuitLimits limits_;
    std::string peer_;
    std::string host_;
    std::string user_;
    std::uint16_t client_minor_ = 0;

    std::unique_ptr<std::uint8_t[]> rx_;  // uninitialized: a large put is not zeroed first
    std::size_t rx_cap_ = 0;
    std::size_t rx_len_ = 0;

    std::deque<Out> out_;
    std::size_t queued_bytes_ = 0;
    std::unique_ptr<std::uint8_t[]> spare_;  // a large buffer kept for the next large reply
    std::size_t spare_cap_ = 0;

    std::unordered_map<std::uint32_t, std::shared_ptr<Channel>> channels_;
    std::unordered_map<std::uint32_t, std::shared_ptr<Subscription>> subs_;
    std::uint32_t next_sid_ = 1;
    bool flow_off_ = false;
    bool emptied_ = false;
    std::chrono::steady_clock::time_point emptied_at_{};
    bool healthy_ = true;
    std::string reason_;
};

}  // namespace alignd::epics::server
