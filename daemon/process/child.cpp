#include "daemon/process/child.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.h"

extern char** environ;

namespace alignd::process {

Child::Child(std::vector<std::string> argv, SpawnOptions options) : log_path_(std::move(options.log_path)) {
    if (argv.empty()) throw Error("cannot start a process from an empty argv");
    std::map<std::string, std::string> merged;
    for (char** e = environ; *e; ++e) {
        const std::string kv = *e;
        const auto eq = kv.find('=');
        if (eq != std::string::npos) merged[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    for (const auto& [k, v] : options.env) merged[k] = v;
    std::vector<std::string> envs;
    for (const auto& [k, v] : merged) envs.push_back(k + "=" + v);
    // Built before fork(): the child only calls async-signal-safe functions.
    std::vector<char*> cargv, cenv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    for (auto& e : envs) cenv.push_back(e.data());
    cenv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ < 0) throw Error("cannot start " + argv[0] + ": fork failed");
    if (pid_ == 0) {
        if (options.new_process_group) ::setpgid(0, 0);
        // The daemon blocks its service signals in every thread; the child starts with none blocked.
        sigset_t none;
        sigemptyset(&none);
        ::sigprocmask(SIG_SETMASK, &none, nullptr);
        if (!log_path_.empty()) {
            const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd >= 0) {
                ::dup2(fd, 1);
                ::dup2(fd, 2);
                ::close(fd);
            }
        }
        const int devnull = ::open("/dev/null", O_RDONLY);
        if (devnull >= 0) ::dup2(devnull, 0);
        ::execve(cargv[0], cargv.data(), cenv.data());
        ::_exit(127);
    }
}

Child::~Child() {
    if (running()) {
        ::kill(pid_, SIGKILL);
        int st = 0;
        ::waitpid(pid_, &st, 0);
    }
}

bool Child::running() {
    if (status_ >= 0 || pid_ <= 0) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return false;
    }
    return true;
}

void Child::signal(int sig) {
    if (running()) ::kill(pid_, sig);
}

int Child::wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
        if (std::chrono::steady_clock::now() >= deadline) return -1;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status_;
}

int Child::terminate(std::chrono::milliseconds grace) {
    signal(SIGTERM);
    if (wait(grace) >= 0) return status_;
    signal(SIGKILL);
    return wait(std::chrono::milliseconds(5000));
}

std::string Child::log() const {
    if (log_path_.empty()) return {};
    std::ifstream in(log_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace alignd::process
