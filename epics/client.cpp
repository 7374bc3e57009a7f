#include "epics/client.h"

#include "core/error.h"
#include "epics/ca_api.h"

namespace alignd::epics {

Context::Context() {
    // ca_context_create binds the new context to the calling thread; we keep the pointer and
    // detach so that the owning object, not the thread, decides its lifetime.
    const int st = ca_context_create(ca_enable_preemptive_callback);
    if (st != ca::ECA_NORMAL) throw Error(std::string("CA: cannot create a client context: ") + ca_message(st));
    ctx_ = ca_current_context();
    if (!ctx_) throw Error("CA: ca_context_create succeeded but no current context exists");
}

Context::~Context() {
    if (!ctx_) return;
    if (ca_current_context() != ctx_) {
        ca_detach_context();
        ca_attach_context(ctx_);
    }
    ca_context_destroy();
}

void Context::attach() const {
    if (ca_current_context() == ctx_) return;
    if (ca_current_context()) ca_detach_context();
    const int st = ca_attach_context(ctx_);
    if (st != ca::ECA_NORMAL) throw Error(std::string("CA: cannot attach to the client context: ") + ca_message(st));
}

std::string libca_version() { return ca_version(); }

}  // namespace alignd::epics
