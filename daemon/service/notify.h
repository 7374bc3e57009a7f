// The sd_notify(3) protocol, written here over a datagram socket: the service manager passes
// $NOTIFY_SOCKET (a path, or "@name" for an abstract socket); each message is one datagram of
// newline-separated KEY=VALUE assignments (READY=1, STATUS=..., WATCHDOG=1, STOPPING=1).
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace alignd::daemon {

class Notifier {
public:
    // From $NOTIFY_SOCKET and $WATCHDOG_USEC; inactive when the variable is unset.
    static Notifier from_env();
    // `socket_path` "" means inactive. `watchdog` is systemd's WatchdogSec.
    explicit Notifier(std::string socket_path,
                      std::optional<std::chrono::microseconds> watchdog = std::nullopt);
    ~Notifier();
    Notifier(Notifier&& other) noexcept;
    Notifier& operator=(Notifier&&) = delete;
    Notifier(const Notifier&) = delete;
    Notifier& operator=(const Notifier&) = delete;

    bool active() const { return fd_ >= 0; }
    // Sends one datagram; returns false when inactive or the send failed (never throws:
    // notification is advisory and must not stop a run).
    bool send(const std::string& assignments);
    bool ready(const std::string& status) { return send("READY=1\nSTATUS=" + status); }
    bool status(const std::string& status) { return send("STATUS=" + status); }
    bool watchdog() { return send("WATCHDOG=1"); }
    bool stopping(const std::string& status) { return send("STOPPING=1\nSTATUS=" + status); }
    // How often to send WATCHDOG=1: half the watchdog period, as sd_watchdog_enabled(3) advises.
    std::optional<std::chrono::microseconds> watchdog_interval() const;

private:
    int fd_ = -1;
    std::string path_;
    std::optional<std::chrono::microseconds> watchdog_;
};

}  // namespace alignd::daemon
