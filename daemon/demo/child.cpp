#include "daemon/demo/child.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.h"

extern char** environ;

namespace alignd::daemon {

ChildProcess::ChildProcess(std::vector<std::string> argv, const std::map<std::string, std::string>& env,
                           const std::string& log_path)
    : log_path_(log_path) {
    std::map<std::string, std::string> merged;
    for (char** e = environ; *e; ++e) {
        const std::string kv = *e;
        const auto eq = kv.find('=');
        if (eq != std::string::npos) merged[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    for (const auto& [k, v] : env) merged[k] = v;
    std::vector<std::string> envs;
    for (const auto& [k, v] : merged) envs.push_back(k + "=" + v);
    std::vector<char*> cargv, cenv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    for (auto& e : envs) cenv.push_back(e.data());
    cenv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ < 0) throw Error("cannot start " + argv.at(0));
    if (pid_ == 0) {
        // The parent blocks the service signals; the child starts with none blocked.
        sigset_t none;
        sigemptyset(&none);
        ::sigprocmask(SIG_SETMASK, &none, nullptr);
        const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            ::dup2(fd, 1);
            ::dup2(fd, 2);
            ::close(fd);
        }
        const int devnull = ::open("/dev/null", O_RDONLY);
        if (devnull >= 0) ::dup2(devnull, 0);
        ::execve(cargv[0], cargv.data(), cenv.data());
        ::_exit(127);
    }
}

ChildProcess::~ChildProcess() {
    terminate();
}

bool ChildProcess::running() {
    if (status_ >= 0 || pid_ <= 0) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return false;
    }
    return true;
}

int ChildProcess::terminate(std::chrono::milliseconds grace) {
    if (!running()) return status_;
    ::kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (running() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (running()) {
        ::kill(pid_, SIGKILL);
        int st = 0;
        ::waitpid(pid_, &st, 0);
        status_ = 128 + SIGKILL;
    }
    return status_;
}

std::string ChildProcess::log() const {
    std::ifstream in(log_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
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
