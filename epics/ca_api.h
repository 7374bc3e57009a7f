// The project's own declarations of the libca C API (Debian's libca-dev ships no headers).
// Layouts and values from ../shared/docs/channel-access-facts.md, section A, checked against
// Debian's libca.so.4.13.5. Only epics/client*.cpp may include this file.
#pragma once

extern "C" {

struct ca_client_context;

enum ca_preemptive_callback_select { ca_disable_preemptive_callback = 0, ca_enable_preemptive_callback = 1 };

int ca_context_create(enum ca_preemptive_callback_select select);
void ca_context_destroy(void);
int ca_attach_context(struct ca_client_context* context);
struct ca_client_context* ca_current_context(void);
void ca_detach_context(void);
const char* ca_message(long ca_status);
const char* ca_version(void);

}  // extern "C"

namespace alignd::epics::ca {
inline constexpr int ECA_NORMAL = 1;
inline constexpr int ECA_TIMEOUT = 80;
}  // namespace alignd::epics::ca
