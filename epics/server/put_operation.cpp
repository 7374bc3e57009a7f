// PutOperation: a client's write that may be completed later, from any thread.
#include "epics/server/put_operation.h"

#include "epics/server/circuit.h"
#include "epics/server/wire.h"

namespace alignd::epics {

void PutOperation::State::finish(std::uint32_t status, std::string message) {
    if (done.exchange(true)) return;
    // The reply is built on the I/O thread, after any monitor update posted before it.
    notifier->push([c = circuit, sid = sid, cmd = command, dt = data_type, n = count, io = ioid, status,
                    msg = std::move(message)] {
        if (auto circuit = c.lock()) circuit->put_done(sid, cmd, dt, n, io, status, msg);
    });
}

PutOperation::State::~State() {
    finish(server::wire::eca::PUTFAIL, "put dropped by the server without completion");
}

const Value& PutOperation::value() const {
    return s_->value;
}
const std::string& PutOperation::host() const {
    return s_->host;
}
const std::string& PutOperation::user() const {
    return s_->user;
}
const std::string& PutOperation::pv_name() const {
    return s_->pv_name;
}
bool PutOperation::wants_completion() const {
    return s_->notify;
}
void PutOperation::complete() {
    s_->finish(server::wire::eca::NORMAL, {});
}
void PutOperation::reject(std::uint32_t eca_status, std::string message) {
    s_->finish(eca_status == server::wire::eca::NORMAL ? server::wire::eca::PUTFAIL : eca_status,
               message.empty() ? "put rejected by " + s_->pv_name : std::move(message));
}

}  // namespace alignd::epics
