#include "epics/server/notifier.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cstdint>

#include "epics/server.h"

namespace alignd::epics::server {

Notifier::Notifier() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
    if (fd_ < 0) throw ServerError("CA server: eventfd() failed");
}

Notifier::~Notifier() {
    ::close(fd_);
}

void Notifier::push(std::function<void()> job) {
    bool was_empty;
    {
        std::lock_guard lock(mu_);
        was_empty = jobs_.empty();
        jobs_.push_back(std::move(job));
    }
    if (was_empty) {
        const std::uint64_t one = 1;
        [[maybe_unused]] const auto n = ::write(fd_, &one, sizeof one);
    }
}

std::size_t Notifier::drain() {
    std::uint64_t counter;
    [[maybe_unused]] const auto n = ::read(fd_, &counter, sizeof counter);
    std::deque<std::function<void()>> jobs;
    {
        std::lock_guard lock(mu_);
        jobs.swap(jobs_);
    }
    for (auto& j : jobs) j();
    return jobs.size();
}

}  // namespace alignd::epics::server
