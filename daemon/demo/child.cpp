#include "daemon/demo/child.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <thread>

#include "core/error.h"

namespace alignd::daemon {

ChildProcess::ChildProcess(std::vector<std::string> argv, const std::map<std::string, std::string>& env,
                           const std::string& log_path)
    : Child(std::move(argv), {env, log_path, false}) {}

ChildProcess::~ChildProcess() {
    terminate();
}

bool ChildProcess::wait_for_log(const std::string& text, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (log().find(text) != std::string::npos) return true;
        if (!running()) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

std::uint16_t free_loopback_port() {
    for (int attempt = 0; attempt < 50; ++attempt) {
        const int t = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        std::uint16_t port = 0;
        if (::bind(t, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
            ::getsockname(t, reinterpret_cast<sockaddr*>(&a), &len) == 0)
            port = ntohs(a.sin_port);
        ::close(t);
        if (port == 0) continue;
        const int u = ::socket(AF_INET, SOCK_DGRAM, 0);
        a.sin_port = htons(port);
        const bool udp_ok = ::bind(u, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
        ::close(u);
        if (udp_ok) return port;
    }
    throw Error("no free loopback port");
}

#ifndef ALIGND_SOURCE_EXAMPLES
#define ALIGND_SOURCE_EXAMPLES ""
#endif
#ifndef ALIGND_INSTALLED_EXAMPLES
#define ALIGND_INSTALLED_EXAMPLES "/usr/share/alignd"
#endif

std::string examples_dir() {
    for (const char* dir : {ALIGND_SOURCE_EXAMPLES, ALIGND_INSTALLED_EXAMPLES})
        if (*dir && std::filesystem::exists(std::string(dir) + "/twin-kb4.yaml")) return dir;
    throw Error("cannot find the example configurations (looked in " ALIGND_SOURCE_EXAMPLES
                " and " ALIGND_INSTALLED_EXAMPLES ")");
}

std::string sibling_executable(const std::string& name) {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        for (const auto& candidate :
             {self.parent_path() / name, self.parent_path().parent_path() / "twin" / name,
              self.parent_path().parent_path() / "daemon" / name})
            if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
    if (const char* path = std::getenv("PATH")) {
        std::stringstream ss(path);
        std::string dir;
        while (std::getline(ss, dir, ':'))
            if (::access((dir + "/" + name).c_str(), X_OK) == 0) return dir + "/" + name;
    }
    throw Error("cannot find the executable " + name + " next to alignd or on PATH");
}

}  // namespace alignd::daemon
