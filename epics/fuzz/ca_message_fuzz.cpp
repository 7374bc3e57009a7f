// libFuzzer target for the server's message handling: the bytes of one input are a TCP stream
// fed to a fresh circuit (in chunks, to exercise reassembly) or one UDP search datagram.
// Every reply is drained, so the encoders run too. Build: -DALIGND_FUZZ=ON with clang.
//   first byte: bit 0 = UDP, bits 1..7 = TCP chunk size in units of 16 bytes (0 = all at once)
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "epics/server.h"
#include "epics/server/circuit.h"
#include "epics/server/udp.h"

using namespace alignd::epics;

namespace {

void fill_registry(server::Registry& r, std::vector<PutOperation>& held) {
    Metadata m;
    m.units = "mm";
    m.precision = 3;
    m.enum_strings = {"Off", "On"};
    r.add("D", SharedPV(NativeType::Double, 1, 1.5, m));
    r.add("F", SharedPV(NativeType::Float, 4, std::vector<float>{1, 2}, m));
    r.add("L", SharedPV(NativeType::Long, 1, std::int32_t{3}, m));
    r.add("S", SharedPV(NativeType::Short, 64, std::vector<std::uint16_t>(64, 7), m));
    r.add("C", SharedPV(NativeType::Char, 16, std::vector<std::uint8_t>{'a', 'b'}, m));
    r.add("E", SharedPV(NativeType::Enum, 1, std::int32_t{1}, m));
    r.add("T", SharedPV(NativeType::String, 2, std::vector<std::string>{"x", "1.5"}, m));
    Access ro;
    ro.read_only = true;
    r.add("RO", SharedPV(NativeType::Double, 1, 0.0, {}, ro));
    Access hosts;
    hosts.write_hosts = {"h"};
    r.add("H", SharedPV(NativeType::Double, 1, 0.0, {}, hosts));
    SharedPV late(NativeType::Double, 1, 0.0);
    late.on_put([&held](PutOperation op) { held.push_back(op); });
    r.add("P", late);
}

void drain(server::Circuit& c) {
    for (int k = 0; k < 100000; ++k) {
        const auto chunk = c.tx_front();
        if (chunk.empty()) return;
        c.tx_consumed(chunk.size());
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const std::uint8_t mode = data[0];
    std::span<const std::uint8_t> in(data + 1, size - 1);
    std::vector<PutOperation> held;
    server::Registry registry;
    fill_registry(registry, held);
    if (mode & 1) {
        (void)server::answer_search(in, registry, 5064);
        return 0;
    }
    auto notifier = std::make_shared<server::Notifier>();
    server::CircuitLimits lim;
    lim.max_message = 1 << 20;
    lim.max_send_queue = 4 << 20;
    lim.tcp_port = 5064;
    auto circuit = std::make_shared<server::Circuit>(notifier, registry, lim, "fuzz");
    circuit->send_version();
    const std::size_t chunk = (mode >> 1) ? std::size_t(mode >> 1) * 16 : in.size();
    bool ok = true;
    for (std::size_t pos = 0; ok && pos < in.size(); pos += chunk) {
        ok = circuit->feed(in.subspan(pos, std::min(chunk, in.size() - pos)));
        notifier->drain();
        drain(*circuit);
    }
    // Finish held put-callbacks (half completed, half dropped) and deliver their replies.
    for (std::size_t i = 0; i < held.size(); i += 2) held[i].complete();
    held.clear();
    notifier->drain();
    drain(*circuit);
    return 0;
}
