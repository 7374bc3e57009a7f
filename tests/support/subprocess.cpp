#include "tests/support/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace alignd::test {

Subprocess::Subprocess(std::vector<std::string> argv, std::map<std::string, std::string> env,
                       std::string log_path)
    : log_path_(std::move(log_path)) {
    if (argv.empty()) throw std::invalid_argument("Subprocess: empty argv");
    std::map<std::string, std::string> merged;
    for (char** e = environ; *e; ++e) {
        std::string kv = *e;
        auto eq = kv.find('=');
        if (eq != std::string::npos) merged[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    for (auto& [k, v] : env) merged[k] = v;
    std::vector<std::string> envs;
    for (auto& [k, v] : merged) envs.push_back(k + "=" + v);
    std::vector<char*> cargv, cenv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    for (auto& e : envs) cenv.push_back(e.data());
    cenv.push_back(nullptr);

    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("Subprocess: fork failed for " + argv[0]);
    if (pid_ == 0) {
        ::setpgid(0, 0);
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

Subprocess::~Subprocess() {
    if (pid_ > 0 && status_ < 0) {
        ::kill(pid_, SIGKILL);
        int st = 0;
        ::waitpid(pid_, &st, 0);
    }
}

bool Subprocess::running() {
    if (status_ >= 0) return false;
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return false;
    }
    return true;
}

void Subprocess::signal(int sig) {
    if (status_ < 0) ::kill(pid_, sig);
}

int Subprocess::wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
        if (std::chrono::steady_clock::now() >= deadline) return -1;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status_;
}

int Subprocess::stop(std::chrono::milliseconds grace) {
    signal(SIGTERM);
    int r = wait(grace);
    if (r < 0) {
        signal(SIGKILL);
        r = wait(std::chrono::milliseconds(5000));
    }
    return r;
}

std::string Subprocess::log() const {
    if (log_path_.empty()) return {};
    std::ifstream in(log_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string binary(const std::string& relative) { return std::string(ALIGND_BINARY_DIR) + "/" + relative; }
std::string source(const std::string& relative) { return std::string(ALIGND_SOURCE_DIR) + "/" + relative; }

std::string scratch_dir(const std::string& name) {
    std::random_device rd;
    const auto dir = std::filesystem::path(ALIGND_BINARY_DIR) / "test-scratch" /
                     (name + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

}  // namespace alignd::test
