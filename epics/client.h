// Channel Access client: the public face of the libca wrapper.
#pragma once

#include <string>

struct ca_client_context;

namespace alignd::epics {

// A libca client context with preemptive callbacks, owned by exactly one object. Threads that
// use channels of this context call attach() first.
class Context {
public:
    Context();
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    void attach() const;
    ca_client_context* native() const { return ctx_; }

private:
    ca_client_context* ctx_ = nullptr;
};

// libca's protocol version string, e.g. "4.13".
std::string libca_version();

}  // namespace alignd::epics
