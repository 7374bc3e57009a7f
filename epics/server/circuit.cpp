// One TCP circuit: the request handlers of CA 4.13 (facts C.2) and the bounded send queue.
#include "epics/server/circuit.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>

#include "epics/server/dbr.h"
#include "epics/server/put_operation.h"
#include "epics/server/pv_impl.h"

namespace alignd::epics::server {

struct Channel : Listener {
    std::uint32_t cid = 0, sid = 0;
    std::string name;  // canonical
    SharedPV pv;
    std::uint8_t rights = 0;
    // Put-callbacks run one at a time per channel, as rsrv's putNotify does: a WRITE_NOTIFY that
    // arrives while one is in progress waits here (header and payload) until that one completes.
    bool put_busy = false;
    struct QueuedPut {
        wire::Header header;
        std::vector<std::uint8_t> payload;
    };
    std::deque<QueuedPut> queued_puts;
    explicit Channel(SharedPV p) : pv(std::move(p)) {}
};

struct Subscription : Listener {
    std::uint32_t subid = 0, sid = 0;
    std::uint16_t type = 0;
    std::uint32_t count = 0;
    bool queued = false;   // a lazy update for it waits in the send queue
    bool pending = false;  // changed while flow control (EVENTS_OFF) was on
    bool cancelled = false;
    bool sent_any = false;            // the first update always goes out
    std::uint64_t sent_sequence = 0;  // PvState::sequence of the last update sent
};

namespace {

constexpr std::size_t kSmall = 64 * 1024;  // replies below this share one queue buffer
constexpr std::size_t kRxChunk = 256 * 1024;
constexpr std::size_t kRxMinFree = 64 * 1024;
constexpr std::size_t kMaxQueuedPuts = 64;  // per channel; more get ECA_PUTCBINPROG

std::string payload_string(std::span<const std::uint8_t> p) {
    const auto* b = reinterpret_cast<const char*>(p.data());
    const void* z = std::memchr(b, 0, p.size());
    return std::string(b, z ? static_cast<const char*>(z) - b : p.size());
}

bool iequal(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

}  // namespace

Circuit::Circuit(std::shared_ptr<Notifier> notifier, const Registry& registry, CircuitLimits limits,
                 std::string peer)
    : notifier_(std::move(notifier)), registry_(registry), limits_(limits), peer_(std::move(peer)) {}

Circuit::~Circuit() {
    for (auto& [sid, ch] : channels_) ch->circuit = nullptr;
    for (auto& [id, s] : subs_) s->circuit = nullptr;
    for (auto& o : out_)
        if (o.lazy) o.lazy->circuit = nullptr;
}

bool Circuit::fail(std::string reason) {
    healthy_ = false;
    if (reason_.empty()) reason_ = std::move(reason);
    return false;
}

// ---- receive ---------------------------------------------------------------------------------

std::span<std::uint8_t> Circuit::rx_space() {
    // Grow geometrically in the bytes received, not per call (a large put arrives in pieces).
    if (rx_cap_ - rx_len_ < kRxMinFree) resize_rx(std::max(rx_cap_ * 2, rx_len_ + kRxChunk));
    return {rx_.get() + rx_len_, rx_cap_ - rx_len_};
}

void Circuit::resize_rx(std::size_t cap) {
    std::unique_ptr<std::uint8_t[]> next(new std::uint8_t[cap]);
    if (rx_len_ > 0) std::memcpy(next.get(), rx_.get(), rx_len_);
    rx_ = std::move(next);
    rx_cap_ = cap;
}

bool Circuit::rx_commit(std::size_t n) {
    rx_len_ += n;
    std::size_t pos = 0;
    bool ok = true;
    while (ok && healthy_) {
        const auto p = wire::parse_frame({rx_.get() + pos, rx_len_ - pos}, limits_.max_message);
        if (p.status == wire::Frame::Incomplete) break;
        if (p.status == wire::Frame::Malformed) {
            ok = fail("message with a payload size that is not a multiple of 8");
            break;
        }
        if (p.status == wire::Frame::TooLarge) {
            ok = fail("message of " + std::to_string(p.header.payload_size) + " bytes exceeds the limit");
            break;
        }
        ok = handle(p.header, p.payload);
        pos += p.consumed;
    }
    if (pos > 0) {
        std::memmove(rx_.get(), rx_.get() + pos, rx_len_ - pos);
        rx_len_ -= pos;
    }
    // Give back the memory a large put needed.
    if (rx_len_ < kRxChunk && rx_cap_ > 4 * kRxChunk) resize_rx(kRxChunk);
    return ok && healthy_;
}

bool Circuit::feed(std::span<const std::uint8_t> bytes) {
    while (!bytes.empty()) {
        auto space = rx_space();
        const std::size_t n = std::min(space.size(), bytes.size());
        std::memcpy(space.data(), bytes.data(), n);
        bytes = bytes.subspan(n);
        if (!rx_commit(n)) return false;
    }
    return true;
}

bool Circuit::handle(const wire::Header& h, std::span<const std::uint8_t> payload) {
    switch (h.command) {
        case wire::cmd::VERSION:
            client_minor_ = static_cast<std::uint16_t>(h.count);
            return true;
        case wire::cmd::CLIENT_NAME:
            user_ = payload_string(payload);
            return true;
        case wire::cmd::HOST_NAME:
            on_host_name(payload_string(payload));
            return true;
        case wire::cmd::SEARCH:
            on_search(h, payload);
            return true;
        case wire::cmd::CREATE_CHAN:
            on_create(h, payload);
            return true;
        case wire::cmd::CLEAR_CHANNEL:
            on_clear(h);
            return true;
        case wire::cmd::READ_NOTIFY:
        case wire::cmd::READ:
            on_read(h);
            return true;
        case wire::cmd::WRITE:
        case wire::cmd::WRITE_NOTIFY:
            on_write(h, payload);
            return true;
        case wire::cmd::EVENT_ADD:
            on_event_add(h, payload);
            return true;
        case wire::cmd::EVENT_CANCEL:
            on_event_cancel(h);
            return true;
        case wire::cmd::EVENTS_OFF:
            flow_off_ = true;
            return true;
        case wire::cmd::EVENTS_ON:
            flow_off_ = false;
            for (auto& [id, s] : subs_)
                if (s->pending) {
                    s->pending = false;
                    queue_update(s);
                }
            return true;
        case wire::cmd::ECHO:
            message(wire::cmd::ECHO, h.data_type, h.count, h.p1, h.p2, payload);
            return true;
        case wire::cmd::READ_SYNC:
            message(wire::cmd::READ_SYNC, h.data_type, h.count, h.p1, h.p2);
            return true;
        default:
            // rsrv answers unknown commands with ECA_INTERNAL and closes the circuit.
            error(h, 0xFFFFFFFFu, wire::eca::INTERNAL, "unknown command");
            return fail("unknown command " + std::to_string(h.command));
    }
}

void Circuit::on_host_name(std::string host) {
    host_ = std::move(host);
    for (auto& [sid, ch] : channels_) {
        const std::uint8_t r = rights(*ch);
        if (r != ch->rights) {
            ch->rights = r;
            message(wire::cmd::ACCESS_RIGHTS, 0, 0, ch->cid, r);
        }
    }
}

void Circuit::on_search(const wire::Header& h, std::span<const std::uint8_t> payload) {
    if (registry_.find(payload_string(payload))) {
        std::uint8_t minor[8] = {0, wire::kMinorVersion, 0, 0, 0, 0, 0, 0};
        message(wire::cmd::SEARCH, limits_.tcp_port, 0, 0xFFFFFFFFu, h.p2, minor);
    } else if (h.data_type == wire::DOREPLY) {
        message(wire::cmd::NOT_FOUND, h.data_type, h.count, h.p1, h.p2);
    }
}

std::uint8_t Circuit::rights(const Channel& ch) const {
    const Access a = ch.pv.impl()->access_rules();
    bool write = !a.read_only;
    if (write && !a.write_hosts.empty())
        write = std::any_of(a.write_hosts.begin(), a.write_hosts.end(),
                            [this](const std::string& w) { return iequal(w, host_); });
    return write ? 3 : 1;
}

Channel* Circuit::channel(std::uint32_t sid) {
    auto it = channels_.find(sid);
    return it == channels_.end() ? nullptr : it->second.get();
}

void Circuit::on_create(const wire::Header& h, std::span<const std::uint8_t> payload) {
    const std::string name = payload_string(payload);
    auto pv = registry_.find(name);
    if (!pv) {
        message(wire::cmd::CREATE_CH_FAIL, 0, 0, h.p1, 0);
        return;
    }
    while (channels_.count(next_sid_) || next_sid_ == 0) ++next_sid_;
    auto ch = std::make_shared<Channel>(*pv);
    ch->notifier = notifier_;
    ch->mask = kAccessChanged;
    ch->circuit = this;
    ch->cid = h.p1;
    ch->sid = next_sid_++;
    ch->name = std::string(canonical_name(name));
    ch->rights = rights(*ch);
    pv->impl()->attach(ch);
    // ACCESS_RIGHTS first, then the reply with native type and count (rsrv claim_ciu_reply).
    message(wire::cmd::ACCESS_RIGHTS, 0, 0, ch->cid, ch->rights);
    message(wire::cmd::CREATE_CHAN, static_cast<std::uint16_t>(pv->native_type()),
            static_cast<std::uint32_t>(pv->max_count()), ch->cid, ch->sid);
    channels_.emplace(ch->sid, std::move(ch));
    emptied_ = false;
}

void Circuit::on_clear(const wire::Header& h) {
    Channel* ch = channel(h.p1);
    if (!ch) {
        error(h, 0xFFFFFFFFu, wire::eca::BADCHID, "clear of an unknown channel");
        return;
    }
    std::vector<std::uint32_t> ids;
    for (auto& [id, s] : subs_)
        if (s->sid == ch->sid) ids.push_back(id);
    for (auto id : ids) remove_subscription(id);
    message(wire::cmd::CLEAR_CHANNEL, 0, 0, h.p1, h.p2);
    ch->circuit = nullptr;
    channels_.erase(h.p1);
    if (channels_.empty()) {
        emptied_ = true;
        emptied_at_ = std::chrono::steady_clock::now();
    }
}

void Circuit::on_read(const wire::Header& h) {
    const bool notify = h.command == wire::cmd::READ_NOTIFY;
    Channel* ch = channel(h.p1);
    if (!ch) {
        error(h, 0xFFFFFFFFu, wire::eca::BADCHID, "read of an unknown channel");
        return;
    }
    dbr_reply(h.command, h.data_type, h.count, *ch, h.p2, notify);
}

void Circuit::dbr_reply(std::uint16_t command, std::uint16_t type, std::uint32_t req_count, const Channel& ch,
                        std::uint32_t p2, bool status_in_p1) {
    const auto* impl = ch.pv.impl().get();
    auto fail_reply = [&](std::uint32_t status, const char* text) {
        if (status_in_p1 && command == wire::cmd::READ_NOTIFY) {
            message(command, type, req_count, status, p2);
        } else {
            wire::Header req;
            req.command = command;
            req.data_type = type;
            req.count = req_count;
            req.p1 = ch.sid;
            req.p2 = p2;
            error(req, ch.cid, status, text);
        }
    };
    if (!dbr::readable(type)) return fail_reply(wire::eca::BADTYPE, "unknown DBR type");
    if (req_count > impl->max_count) return fail_reply(wire::eca::BADCOUNT, "more elements than the PV has");
    const auto st = impl->snapshot();
    // Count 0 asks for the current count (dynamic array size, protocol 4.13).
    const std::uint32_t n = req_count == 0 ? static_cast<std::uint32_t>(st->value.count()) : req_count;
    const std::size_t padded = wire::align8(dbr::size_n(type, n));
    const std::size_t hs = wire::header_size_for(padded, n);
    std::uint8_t* p = reserve(hs + padded);
    const bool ok = dbr::encode(p + hs, type, n, *st, impl->type);
    const std::uint32_t p1 = status_in_p1 ? (ok ? wire::eca::NORMAL : wire::eca::GETFAIL) : ch.sid;
    wire::write_header(p, command, padded, type, n, p1, p2);
}

void Circuit::on_write(const wire::Header& h, std::span<const std::uint8_t> payload) {
    const bool notify = h.command == wire::cmd::WRITE_NOTIFY;
    Channel* ch = channel(h.p1);
    if (!ch) {
        error(h, 0xFFFFFFFFu, wire::eca::BADCHID, "write to an unknown channel");
        return;
    }
    auto reject = [&](std::uint32_t status, const std::string& text) {
        if (notify)
            message(wire::cmd::WRITE_NOTIFY, h.data_type, h.count, status, h.p2);
        else
            error(h, ch->cid, status, text);
    };
    if (notify && ch->put_busy) {
        if (ch->queued_puts.size() >= kMaxQueuedPuts)
            return reject(wire::eca::PUTCBINPROG, "too many put-callbacks waiting on " + ch->name);
        ch->queued_puts.push_back({h, {payload.begin(), payload.end()}});
        return;
    }
    if (!(rights(*ch) & 2)) return reject(wire::eca::NOWTACCESS, "write access denied to " + ch->name);
    auto* impl = ch->pv.impl().get();
    Value v;
    const std::uint32_t status = dbr::decode_put(h.data_type, h.count, payload, impl->type, impl->max_count,
                                                 *impl->snapshot()->meta, v);
    if (status != wire::eca::NORMAL) return reject(status, "cannot convert the value written to " + ch->name);

    auto s = std::make_shared<PutOperation::State>();
    s->value = std::move(v);
    s->host = host_;
    s->user = user_;
    s->pv_name = ch->name;
    s->notify = notify;
    s->circuit = weak_from_this();
    s->notifier = notifier_;
    s->sid = ch->sid;
    s->ioid = h.p2;
    s->count = h.count;
    s->command = h.command;
    s->data_type = h.data_type;
    if (notify) ch->put_busy = true;  // until put_done() for this channel's WRITE_NOTIFY
    PutOperation op(std::move(s));
    const auto handler = impl->put_handler();
    try {
        if (handler) {
            (*handler)(op);
        } else {
            ch->pv.post(op.value());
            op.complete();
        }
    } catch (const std::exception& e) {
        spdlog::warn("CA server: put handler of {} failed: {}", ch->name, e.what());
        op.reject(wire::eca::PUTFAIL, e.what());
    }
}

void Circuit::put_done(std::uint32_t sid, std::uint16_t command, std::uint16_t data_type, std::uint32_t count,
                       std::uint32_t ioid, std::uint32_t status, const std::string& text) {
    Channel* ch = channel(sid);
    if (!ch) return;  // channel cleared meanwhile: libca forgot the request too
    if (command == wire::cmd::WRITE_NOTIFY) {
        message(wire::cmd::WRITE_NOTIFY, data_type, count, status, ioid);
        // The next waiting put-callback starts now; one refused at once lets the next start.
        ch->put_busy = false;
        while (!ch->put_busy && !ch->queued_puts.empty()) {
            auto next = std::move(ch->queued_puts.front());
            ch->queued_puts.pop_front();
            on_write(next.header, next.payload);
        }
    } else if (status != wire::eca::NORMAL) {
        wire::Header req;
        req.command = command;
        req.data_type = data_type;
        req.count = count;
        req.p1 = sid;
        req.p2 = ioid;
        error(req, ch->cid, status, text);
    }
}

void Circuit::on_event_add(const wire::Header& h, std::span<const std::uint8_t> payload) {
    Channel* ch = channel(h.p1);
    if (!ch) {
        error(h, 0xFFFFFFFFu, wire::eca::BADCHID, "subscription on an unknown channel");
        return;
    }
    if (!dbr::readable(h.data_type)) return error(h, ch->cid, wire::eca::BADTYPE, "unknown DBR type");
    if (h.count > ch->pv.max_count())
        return error(h, ch->cid, wire::eca::BADCOUNT, "more elements than the PV has");
    const std::uint16_t mask =
        payload.size() >= 14 ? wire::get16(payload.data() + 12) : (DBE_VALUE | DBE_ALARM);
    remove_subscription(h.p2);  // a reused ID replaces the old subscription
    auto s = std::make_shared<Subscription>();
    s->notifier = notifier_;
    s->mask = mask & (DBE_VALUE | DBE_LOG | DBE_ALARM | DBE_PROPERTY);
    s->circuit = this;
    s->is_subscription = true;
    s->subid = h.p2;
    s->sid = ch->sid;
    s->type = h.data_type;
    s->count = h.count;
    ch->pv.impl()->attach(s);
    subs_.emplace(s->subid, s);
    queue_update(s);  // the first update goes out at once, as rsrv does
}

void Circuit::on_event_cancel(const wire::Header& h) {
    auto it = subs_.find(h.p2);
    if (it == subs_.end() || it->second->sid != h.p1) {
        error(h, 0xFFFFFFFFu, wire::eca::BADMONID, "cancel of an unknown subscription");
        return;
    }
    const std::uint32_t count = it->second->count;
    remove_subscription(h.p2);
    // The confirmation is an EVENT_ADD with no payload (facts C.2).
    message(wire::cmd::EVENT_ADD, h.data_type, count, h.p1, h.p2);
}

void Circuit::remove_subscription(std::uint32_t subid) {
    auto it = subs_.find(subid);
    if (it == subs_.end()) return;
    it->second->cancelled = true;
    it->second->circuit = nullptr;
    subs_.erase(it);
}

void Circuit::on_event(Listener& l, std::uint16_t events) {
    if (!l.is_subscription) {
        auto& ch = static_cast<Channel&>(l);
        const std::uint8_t r = rights(ch);
        if (r != ch.rights) {
            ch.rights = r;
            message(wire::cmd::ACCESS_RIGHTS, 0, 0, ch.cid, r);
        }
        return;
    }
    auto& s = static_cast<Subscription&>(l);
    if (s.cancelled || !(s.mask & events)) return;
    auto it = subs_.find(s.subid);
    if (it == subs_.end() || it->second.get() != &s) return;
    if (flow_off_) {
        s.pending = true;
        return;
    }
    queue_update(it->second);
}

void Circuit::queue_update(const std::shared_ptr<Subscription>& s) {
    // At most one update per subscription waits; it is encoded with the newest value when it
    // reaches the front, so a slow client sees fewer updates but never a stale one.
    if (s->queued) return;
    s->queued = true;
    Out o;
    o.lazy = s;
    out_.push_back(std::move(o));
}

void Circuit::encode_update(Out& o) {
    auto s = std::move(o.lazy);
    s->queued = false;
    Channel* ch = channel(s->sid);
    if (s->cancelled || !ch) return;
    const auto* impl = ch->pv.impl().get();
    const auto st = impl->snapshot();
    // A post stores its state before it notifies, so an update encoded in between already carries
    // that state and the notification queues a second update for it: send each state once.
    if (s->sent_any && st->sequence == s->sent_sequence) return;
    s->sent_any = true;
    s->sent_sequence = st->sequence;
    const std::uint32_t n = s->count == 0 ? static_cast<std::uint32_t>(st->value.count()) : s->count;
    const std::size_t padded = wire::align8(dbr::size_n(s->type, n));
    const std::size_t hs = wire::header_size_for(padded, n);
    const std::size_t total = hs + padded;
    if (spare_ && spare_cap_ >= total) {
        o.data = std::move(spare_);
        o.cap = spare_cap_;
        spare_cap_ = 0;
    } else {
        o.data.reset(new std::uint8_t[total]);
        o.cap = total;
    }
    o.size = total;
    const bool ok = dbr::encode(o.data.get() + hs, s->type, n, *st, impl->type);
    wire::write_header(o.data.get(), wire::cmd::EVENT_ADD, padded, s->type, n,
                       ok ? wire::eca::NORMAL : wire::eca::GETFAIL, s->subid);
}

void Circuit::disconnect_pv(const std::string& canonical) {
    std::vector<std::uint32_t> sids;
    for (auto& [sid, ch] : channels_)
        if (ch->name == canonical) sids.push_back(sid);
    for (auto sid : sids) {
        Channel* ch = channel(sid);
        std::vector<std::uint32_t> ids;
        for (auto& [id, s] : subs_)
            if (s->sid == sid) ids.push_back(id);
        for (auto id : ids) remove_subscription(id);
        message(wire::cmd::SERVER_DISCONN, 0, 0, ch->cid, 0);
        ch->circuit = nullptr;
        channels_.erase(sid);
        if (channels_.empty()) {
            emptied_ = true;
            emptied_at_ = std::chrono::steady_clock::now();
        }
    }
}

void Circuit::send_version() {
    message(wire::cmd::VERSION, 0, wire::kMinorVersion, 0, 0);
}

// ---- send queue ------------------------------------------------------------------------------

std::uint8_t* Circuit::reserve(std::size_t n) {
    queued_bytes_ += n;
    if (queued_bytes_ > limits_.max_send_queue)
        fail("send queue above " + std::to_string(limits_.max_send_queue) + " bytes: client too slow");
    if (n < kSmall && !out_.empty() && out_.back().counted && out_.back().cap - out_.back().size >= n) {
        Out& b = out_.back();
        std::uint8_t* p = b.data.get() + b.size;
        b.size += n;
        return p;
    }
    Out o;
    if (n >= kSmall && spare_ && spare_cap_ >= n) {
        o.data = std::move(spare_);
        o.cap = spare_cap_;
        spare_cap_ = 0;
    } else {
        o.cap = std::max(n, kSmall);
        o.data.reset(new std::uint8_t[o.cap]);
    }
    o.size = n;
    o.counted = true;
    out_.push_back(std::move(o));
    return out_.back().data.get();
}

void Circuit::message(std::uint16_t command, std::uint16_t data_type, std::uint32_t count, std::uint32_t p1,
                      std::uint32_t p2, std::span<const std::uint8_t> payload) {
    const std::size_t padded = wire::align8(payload.size());
    const std::size_t hs = wire::header_size_for(padded, count);
    std::uint8_t* p = reserve(hs + padded);
    wire::write_header(p, command, padded, data_type, count, p1, p2);
    if (!payload.empty()) std::memcpy(p + hs, payload.data(), payload.size());
    std::memset(p + hs + payload.size(), 0, padded - payload.size());
}

void Circuit::error(const wire::Header& req, std::uint32_t cid, std::uint32_t status, std::string_view text) {
    // Payload: the offending request's header, then the message text (facts C.2 CA_PROTO_ERROR).
    std::vector<std::uint8_t> payload(24 + std::min<std::size_t>(text.size(), 511) + 1, 0);
    const std::size_t hs = wire::write_header(payload.data(), req.command, req.payload_size, req.data_type,
                                              req.count, req.p1, req.p2);
    if (req.extended && hs == 16) {
        // Keep the client's extended form so that it recognizes its request.
        wire::put16(payload.data() + 2, 0xFFFF);
        wire::put16(payload.data() + 6, 0);
        wire::put32(payload.data() + 16, req.payload_size);
        wire::put32(payload.data() + 20, req.count);
    }
    const std::size_t hdr = (req.extended || hs == 24) ? 24 : 16;
    const std::size_t tlen = std::min<std::size_t>(text.size(), 511);
    std::memcpy(payload.data() + hdr, text.data(), tlen);
    payload.resize(hdr + tlen + 1);
    payload[hdr + tlen] = 0;
    message(wire::cmd::ERROR, 0, 0, cid, status, payload);
}

std::span<const std::uint8_t> Circuit::tx_front() {
    while (!out_.empty()) {
        Out& o = out_.front();
        if (o.lazy) {
            encode_update(o);
            if (o.size == 0) {
                out_.pop_front();
                continue;
            }
        }
        return {o.data.get() + o.sent, o.size - o.sent};
    }
    return {};
}

void Circuit::tx_consumed(std::size_t n) {
    while (n > 0 && !out_.empty()) {
        Out& o = out_.front();
        const std::size_t take = std::min(n, o.size - o.sent);
        o.sent += take;
        n -= take;
        if (o.sent == o.size) {
            // Queued bytes count only replies; lazy updates were encoded on demand.
            if (o.counted) queued_bytes_ -= std::min(queued_bytes_, o.size);
            if (o.cap >= kSmall * 4 && o.cap > spare_cap_) {
                spare_ = std::move(o.data);
                spare_cap_ = o.cap;
            }
            out_.pop_front();
        }
    }
}

}  // namespace alignd::epics::server
