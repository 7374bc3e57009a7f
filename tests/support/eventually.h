// Polling wait for a condition another thread makes true (a monitor callback, a server thread).
#pragma once

#include <chrono>
#include <thread>

namespace alignd::test {

// Waits (polling every 5 ms) until pred() holds or `seconds` pass; returns pred().
template <class Pred>
bool eventually(Pred pred, double seconds = 5.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!pred()) {
        if (std::chrono::steady_clock::now() > end) return pred();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
}

}  // namespace alignd::test
