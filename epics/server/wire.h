// Channel Access wire format (protocol 4.13): command codes, ECA status codes, big-endian
// helpers and the message framing shared by the TCP circuit, the UDP search responder and the
// fuzz target. Facts from ../shared/docs/channel-access-facts.md, section C.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace alignd::epics::server::wire {

inline constexpr std::uint16_t kMinorVersion = 13;

namespace cmd {
inline constexpr std::uint16_t VERSION = 0, EVENT_ADD = 1, EVENT_CANCEL = 2, READ = 3, WRITE = 4, SEARCH = 6,
                               EVENTS_OFF = 8, EVENTS_ON = 9, READ_SYNC = 10, ERROR = 11, CLEAR_CHANNEL = 12,
                               RSRV_IS_UP = 13, NOT_FOUND = 14, READ_NOTIFY = 15, CREATE_CHAN = 18,
                               WRITE_NOTIFY = 19, CLIENT_NAME = 20, HOST_NAME = 21, ACCESS_RIGHTS = 22,
                               ECHO = 23, CREATE_CH_FAIL = 26, SERVER_DISCONN = 27;
}

namespace eca {
inline constexpr std::uint32_t NORMAL = 1, ALLOCMEM = 48, TOLARGE = 72, BADTYPE = 114, INTERNAL = 142,
                               GETFAIL = 152, PUTFAIL = 160, BADCOUNT = 176, BADSTR = 186, BADMONID = 242,
                               NORDACCESS = 368, NOWTACCESS = 376, BADCHID = 410, PUTCBINPROG = 362;
}

inline constexpr std::uint16_t DOREPLY = 10;

inline std::uint16_t get16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
inline std::uint32_t get32(const std::uint8_t* p) {
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}
inline void put16(std::uint8_t* p, std::uint16_t v) {
    p[0] = std::uint8_t(v >> 8);
    p[1] = std::uint8_t(v);
}
inline void put32(std::uint8_t* p, std::uint32_t v) {
    p[0] = std::uint8_t(v >> 24);
    p[1] = std::uint8_t(v >> 16);
    p[2] = std::uint8_t(v >> 8);
    p[3] = std::uint8_t(v);
}

inline constexpr std::size_t align8(std::size_t n) {
    return (n + 7) & ~std::size_t(7);
}

// A decoded header. `payload_size` and `count` are the real values (extended form resolved).
struct Header {
    std::uint16_t command = 0;
    std::uint16_t data_type = 0;
    std::uint32_t payload_size = 0;
    std::uint32_t count = 0;
    std::uint32_t p1 = 0;
    std::uint32_t p2 = 0;
    bool extended = false;
    std::size_t header_size() const { return extended ? 24 : 16; }
};

enum class Frame { Incomplete, Ok, Malformed, TooLarge };

struct Parsed {
    Frame status = Frame::Incomplete;
    Header header;
    std::span<const std::uint8_t> payload;  // valid while the input buffer is
    std::size_t consumed = 0;               // bytes of header + payload
};

// Extracts the first message of `in`. A payload that is not a multiple of 8 is Malformed (rsrv
// drops such circuits, C.1); one above `max_payload` is TooLarge. `aligned` is false for UDP,
// where old clients sent unpadded search names.
inline Parsed parse_frame(std::span<const std::uint8_t> in, std::size_t max_payload, bool aligned = true) {
    Parsed r;
    if (in.size() < 16) return r;
    const std::uint8_t* p = in.data();
    Header& h = r.header;
    h.command = get16(p);
    const std::uint16_t postsize = get16(p + 2);
    h.data_type = get16(p + 4);
    const std::uint16_t count16 = get16(p + 6);
    h.p1 = get32(p + 8);
    h.p2 = get32(p + 12);
    if (postsize == 0xFFFF && count16 == 0) {
        if (in.size() < 24) return r;
        h.extended = true;
        h.payload_size = get32(p + 16);
        h.count = get32(p + 20);
    } else {
        h.payload_size = postsize;
        h.count = count16;
    }
    if (h.payload_size > max_payload) {
        r.status = Frame::TooLarge;
        return r;
    }
    if (aligned && (h.payload_size & 7u) != 0) {
        r.status = Frame::Malformed;
        return r;
    }
    const std::size_t total = h.header_size() + h.payload_size;
    if (in.size() < total) return r;
    r.payload = in.subspan(h.header_size(), h.payload_size);
    r.consumed = total;
    r.status = Frame::Ok;
    return r;
}

// Writes a header for a payload of `payload_size` bytes (already padded) and `count` elements,
// using the extended form when either does not fit 16 bits (what rsrv does, C.1). Returns the
// header size (16 or 24); `out` must have room for 24 bytes.
inline std::size_t write_header(std::uint8_t* out, std::uint16_t command, std::size_t payload_size,
                                std::uint16_t data_type, std::uint32_t count, std::uint32_t p1,
                                std::uint32_t p2) {
    put16(out, command);
    put16(out + 4, data_type);
    put32(out + 8, p1);
    put32(out + 12, p2);
    if (payload_size >= 0xFFFF || count >= 0xFFFF) {
        put16(out + 2, 0xFFFF);
        put16(out + 6, 0);
        put32(out + 16, static_cast<std::uint32_t>(payload_size));
        put32(out + 20, count);
        return 24;
    }
    put16(out + 2, static_cast<std::uint16_t>(payload_size));
    put16(out + 6, static_cast<std::uint16_t>(count));
    return 16;
}

// A plain 16-byte header (fields that always fit: UDP replies, beacons).
inline void write_header16(std::uint8_t* out, std::uint16_t command, std::uint16_t payload_size,
                           std::uint16_t data_type, std::uint16_t count, std::uint32_t p1, std::uint32_t p2) {
    put16(out, command);
    put16(out + 2, payload_size);
    put16(out + 4, data_type);
    put16(out + 6, count);
    put32(out + 8, p1);
    put32(out + 12, p2);
}

inline std::size_t header_size_for(std::size_t payload_size, std::uint32_t count) {
    return (payload_size >= 0xFFFF || count >= 0xFFFF) ? 24 : 16;
}

}  // namespace alignd::epics::server::wire
