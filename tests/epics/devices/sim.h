// A small motor-record and areaDetector simulation on the project's CA server, for device tests
// that must not depend on alignd-twin: the same PV names and completion semantics.
#pragma once

#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "epics/server.h"

namespace alignd::test {

// A motor record: VAL starts a move at VELO; the put-callback completes when DMOV returns to 1.
// Mechanical backlash: the carriage ends `play` short of the target in the direction of travel,
// so where a motor settles depends on the direction it came from. Faults: stall (never moves,
// never completes), a high limit switch at `hls_at`.
class SimMotor {
public:
    double velocity = 1.0;  // EGU/s
    double play = 0.0;      // backlash play, EGU
    std::atomic<bool> stall{false};
    std::atomic<double> hls_at{1e300};

    SimMotor(epics::Server& server, const std::string& name, double position = 0, double velo = 1.0,
             double rdbd = 0.01)
        : velocity(velo), pos_(position), target_(position), motor_(position) {
        using epics::NativeType;
        auto d = [&](double v) { return epics::SharedPV(NativeType::Double, 1, v); };
        auto s = [&](int v) { return epics::SharedPV(NativeType::Short, 1, std::int32_t{v}); };
        val_ = d(position);
        rbv_ = d(position);
        dmov_ = s(1);
        movn_ = s(0);
        stop_ = s(0);
        hls_ = s(0);
        lls_ = s(0);
        msta_ = d(2);
        server.add(name, val_);
        server.add(name + ".RBV", rbv_);
        server.add(name + ".DMOV", dmov_);
        server.add(name + ".MOVN", movn_);
        server.add(name + ".STOP", stop_);
        server.add(name + ".HLS", hls_);
        server.add(name + ".LLS", lls_);
        server.add(name + ".MSTA", msta_);
        server.add(name + ".HLM", d(10));
        server.add(name + ".LLM", d(-10));
        server.add(name + ".VELO", d(velo));
        server.add(name + ".ACCL", d(0.1));
        server.add(name + ".BDST", d(0));
        server.add(name + ".MRES", d(0.0001));
        server.add(name + ".RDBD", d(rdbd));
        server.add(name + ".EGU", epics::SharedPV(NativeType::String, 1, "mm"));
        val_.on_put([this](epics::PutOperation op) {
            std::lock_guard lk(m_);
            if (pending_) pending_->complete();  // a new target supersedes the old move
            pending_ = op;
            target_ = op.value().as_double();
            val_.post(target_);
            moving_ = true;
            dmov_.post(std::int32_t{0});
            movn_.post(std::int32_t{1});
            ++moves_;
        });
        stop_.on_put([this](epics::PutOperation op) {
            {
                std::lock_guard lk(m_);
                if (op.value().as_int() != 0 && moving_) {
                    target_ = motor_;
                    finish_locked();
                }
            }
            op.complete();
        });
        thread_ = std::thread([this] { run(); });
    }
    ~SimMotor() {
        quit_ = true;
        thread_.join();
        std::lock_guard lk(m_);
        if (pending_) pending_->complete();
    }
    double position() {
        std::lock_guard lk(m_);
        return pos_;
    }
    int moves() {
        std::lock_guard lk(m_);
        return moves_;
    }

private:
    void finish_locked() {
        moving_ = false;
        val_.post(target_);
        rbv_.post(pos_);
        movn_.post(std::int32_t{0});
        dmov_.post(std::int32_t{1});
        if (pending_) pending_->complete();
        pending_.reset();
    }
    void run() {
        const double dt = 0.002;
        while (!quit_) {
            std::this_thread::sleep_for(std::chrono::duration<double>(dt));
            std::lock_guard lk(m_);
            if (!moving_ || stall) continue;
            const double step = velocity * dt;
            if (std::abs(target_ - motor_) <= step) {
                if (target_ != motor_) dir_ = target_ > motor_ ? 1 : -1;
                motor_ = target_;
            } else {
                dir_ = target_ > motor_ ? 1 : -1;
                motor_ += dir_ * step;
            }
            // The load lags the motor by the play, on the side it was driven from.
            pos_ = motor_ - dir_ * play;
            if (pos_ >= hls_at) {
                hls_.post(std::int32_t{1});
                target_ = motor_;
                finish_locked();
                continue;
            }
            if (motor_ == target_) {
                finish_locked();
                continue;
            }
            rbv_.post(pos_);
        }
    }

    std::mutex m_;
    epics::SharedPV val_{epics::NativeType::Double, 1, 0.0},
        rbv_ = val_, dmov_ = val_, movn_ = val_, stop_ = val_, hls_ = val_, lls_ = val_, msta_ = val_;
    std::optional<epics::PutOperation> pending_;
    double pos_ = 0, target_ = 0, motor_ = 0, dir_ = 0;
    bool moving_ = false;
    int moves_ = 0;
    std::atomic<bool> quit_{false};
    std::thread thread_;
};

// An areaDetector-like camera: Acquire's put-callback completes after `exposure` seconds with a
// new frame in image1:ArrayData: a Gaussian spot of `peak` counts at (cx, cy) on a pedestal,
// plus the frame number (so that averages are checkable exactly).
class SimCamera {
public:
    int width = 64, height = 48;
    double cx = 30, cy = 20, sigma = 4, peak = 1000, pedestal = 100;
    double exposure = 0.02;

    SimCamera(epics::Server& server, const std::string& prefix) {
        using epics::NativeType;
        epics::Metadata dt;
        dt.enum_strings = {"Int8",   "UInt8", "Int16",  "UInt16",  "Int32",
                           "UInt32", "Int64", "UInt64", "Float32", "Float64"};
        epics::Metadata acq;
        acq.enum_strings = {"Done", "Acquire"};
        acquire_ = epics::SharedPV(NativeType::Enum, 1, std::int32_t{0}, acq);
        counter_ = epics::SharedPV(NativeType::Long, 1, std::int32_t{0});
        array_ = epics::SharedPV(NativeType::Short, 4096 * 4096, std::vector<std::uint16_t>{});
        epics::Metadata modes;
        modes.enum_strings = {"Single", "Multiple", "Continuous"};
        server.add(prefix + "cam1:ImageMode", epics::SharedPV(NativeType::Enum, 1, std::int32_t{2}, modes));
        server.add(prefix + "cam1:Acquire", acquire_);
        server.add(prefix + "cam1:ArrayCounter_RBV", counter_);
        server.add(prefix + "cam1:ArraySize0_RBV", epics::SharedPV(NativeType::Long, 1, std::int32_t{width}));
        server.add(prefix + "cam1:ArraySize1_RBV",
                   epics::SharedPV(NativeType::Long, 1, std::int32_t{height}));
        server.add(prefix + "cam1:DataType_RBV", epics::SharedPV(NativeType::Enum, 1, std::int32_t{3}, dt));
        server.add(prefix + "image1:ArrayData", array_);
        acquire_.on_put([this](epics::PutOperation op) {
            if (op.value().as_int() == 0) {
                op.complete();
                return;
            }
            acquire_.post(std::int32_t{1});
            std::lock_guard lk(m_);
            workers_.emplace_back([this, op]() mutable {
                std::this_thread::sleep_for(std::chrono::duration<double>(exposure));
                std::lock_guard lk2(m_);
                ++frames_;
                array_.post(model(frames_));
                counter_.post(std::int32_t{frames_});
                acquire_.post(std::int32_t{0});
                op.complete();
            });
        });
    }
    ~SimCamera() {
        std::vector<std::thread> w;
        {
            std::lock_guard lk(m_);
            w.swap(workers_);
        }
        for (auto& t : w) t.join();
    }
    // The frame number `n` the camera produces, pixel for pixel.
    std::vector<std::uint16_t> model(int n) const {
        std::vector<std::uint16_t> f(static_cast<std::size_t>(width * height));
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sigma * sigma);
                f[static_cast<std::size_t>(y * width + x)] =
                    static_cast<std::uint16_t>(std::lround(pedestal + n + peak * std::exp(-r2)));
            }
        return f;
    }

private:
    std::mutex m_;
    epics::SharedPV acquire_{epics::NativeType::Enum, 1, std::int32_t{0}}, counter_ = acquire_,
                                                                           array_ = acquire_;
    int frames_ = 0;
    std::vector<std::thread> workers_;
};

}  // namespace alignd::test
