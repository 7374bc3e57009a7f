#include "twin/server.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "epics/server.h"

namespace alignd::twin {

namespace ep = alignd::epics;

namespace {

using Clock = std::chrono::steady_clock;

// A SharedPV member that exists before it is built (SharedPV has no empty state).
struct PV : ep::SharedPV {
    PV() : ep::SharedPV(ep::NativeType::Double, 1, 0.0) {}
    PV(ep::SharedPV p) : ep::SharedPV(std::move(p)) {}
};

ep::Access read_only() {
    ep::Access a;
    a.read_only = true;
    return a;
}
ep::Metadata units(const std::string& u, std::int16_t precision) {
    ep::Metadata md;
    md.units = u;
    md.precision = precision;
    return md;
}

ep::SharedPV scalar(ep::NativeType type, ep::Value initial, ep::Metadata md = {}, bool writable = false) {
    ep::SharedPV pv(type, 1, std::move(initial), std::move(md));
    if (!writable) pv.set_access(read_only());
    return pv;
}
ep::SharedPV ro_double(double v, const std::string& unit = {}, std::int16_t precision = 4) {
    return scalar(ep::NativeType::Double, v, units(unit, precision));
}
ep::SharedPV rw_double(double v, const std::string& unit = {}, std::int16_t precision = 4) {
    return scalar(ep::NativeType::Double, v, units(unit, precision), true);
}
ep::SharedPV ro_short(int v) {
    return scalar(ep::NativeType::Short, static_cast<std::int32_t>(v));
}
ep::SharedPV rw_short(int v) {
    return scalar(ep::NativeType::Short, static_cast<std::int32_t>(v), {}, true);
}
ep::SharedPV ro_long(std::int32_t v) {
    return scalar(ep::NativeType::Long, v);
}
ep::SharedPV rw_long(std::int32_t v) {
    return scalar(ep::NativeType::Long, v, {}, true);
}
ep::SharedPV enum_pv(int v, std::vector<std::string> states, bool writable) {
    ep::Metadata md;
    md.enum_strings = std::move(states);
    return scalar(ep::NativeType::Enum, static_cast<std::int32_t>(v), std::move(md), writable);
}
ep::SharedPV ro_string(const std::string& s) {
    return scalar(ep::NativeType::String, s);
}

// Posts only when the value differs from the last one posted.
struct Cached {
    PV pv;
    double last = NAN;
    void post(double v) {
        if (v == last) return;
        last = v;
        pv.post(v);
    }
    void post_int(std::int32_t v) {
        if (static_cast<double>(v) == last) return;
        last = v;
        pv.post(v);
    }
};

struct MotorPVs {
    Cached val, rbv, dmov, movn, hls, lls, msta, lvio, element;
    PV stop, hlm, llm, velo, accl, bdst, rdbd, mres, egu, desc, stall, limit_fault;
    std::vector<ep::PutOperation> pending;  // put-callbacks on VAL waiting for DMOV
};

enum ImageMode { single = 0, multiple = 1, continuous = 2 };

}  // namespace

struct TwinServer::Impl {
    ServeOptions opt;
    Beamline bl;
    Clock::time_point t0 = Clock::now();
    std::unique_ptr<ep::Server> server;

    // Client writes arrive on the server's I/O thread and are queued as commands; the tick thread
    // owns every piece of simulation state and is the only one that posts, so a handler never
    // waits on the simulation and posts never race each other.
    std::mutex queue_mutex;
    std::condition_variable queue_cv;
    std::deque<std::function<void()>> queue;
    std::atomic<bool> quit{false};
    std::thread tick;

    std::vector<MotorPVs> motors;
    Cached acquire, acquire_rbv, counter, image_counter, fitness, flux, true_sx, true_sy, beam_dump, sim_time;
    PV acquire_time, acquire_time_rbv, image_mode, image_mode_rbv, num_images, num_images_rbv;
    PV size0, size1, data_type, color_mode, max_x, max_y, array_data;
    PV total, centroid_x, centroid_y, sigma_x, sigma_y, sigma_xy, max_value, threshold;
    PV camera_fault, disconnect, reconnect, time_scale;

    bool acquiring = false;
    double frame_due = 0.0, exposure = 0.05, stats_threshold = 0.0;
    int mode = single, num = 1, images_done = 0;
    std::int32_t frames = 0;
    std::vector<ep::PutOperation> acquire_pending;
    std::vector<double> last_elements;

    std::map<std::string, ep::SharedPV> served;  // name without prefix -> PV
    std::set<std::string> removed;

    explicit Impl(ServeOptions o) : opt(std::move(o)), bl(opt.beamline) {}

    double now() const { return std::chrono::duration<double>(Clock::now() - t0).count() * opt.time_scale; }

    void enqueue(std::function<void()> cmd) {
        {
            std::lock_guard<std::mutex> lock(queue_mutex);
            queue.push_back(std::move(cmd));
        }
        queue_cv.notify_one();
    }

    // Registers a handler that runs `apply(op)` on the tick thread.
    void on_put(ep::SharedPV& pv, std::function<void(ep::PutOperation&)> apply) {
        pv.on_put([this, apply = std::move(apply)](ep::PutOperation op) mutable {
            enqueue([apply, op]() mutable { apply(op); });
        });
    }

    void serve(const std::string& name, const ep::SharedPV& pv) {
        served.emplace(name, pv);
        server->add(opt.prefix + name, pv);
    }

    void build_motor(std::size_t i) {
        const SimMotor& mo = bl.motor(i);
        const DofSpec& d = mo.spec();
        MotorPVs& p = motors[i];
        ep::Metadata vmd = units(d.egu, 5);
        vmd.control_low = vmd.display_low = mo.llm;
        vmd.control_high = vmd.display_high = mo.hlm;
        vmd.class_name = "motor";
        p.val.pv = scalar(ep::NativeType::Double, mo.val(), vmd, true);
        p.val.last = mo.val();
        p.rbv.pv = ro_double(mo.rbv(), d.egu, 5);
        p.dmov.pv = ro_short(1);
        p.movn.pv = ro_short(0);
        p.hls.pv = ro_short(0);
        p.lls.pv = ro_short(0);
        p.msta.pv = ro_long(static_cast<std::int32_t>(mo.msta()));
        p.lvio.pv = ro_short(0);
        p.element.pv = ro_double(mo.element(), d.egu, 6);
        p.stop = rw_short(0);
        p.hlm = rw_double(mo.hlm, d.egu);
        p.llm = rw_double(mo.llm, d.egu);
        p.velo = rw_double(mo.velo, d.egu + "/s");
        p.accl = rw_double(mo.accl, "s");
        p.bdst = rw_double(mo.bdst, d.egu);
        p.rdbd = rw_double(mo.rdbd, d.egu);
        p.mres = ro_double(d.mres, d.egu, 6);
        p.egu = ro_string(d.egu);
        p.desc = ro_string(d.desc);
        p.stall = rw_short(0);
        p.limit_fault = rw_short(0);

        on_put(p.val.pv, [this, i](ep::PutOperation& op) {
            MotorPVs& m = motors[i];
            SimMotor& mo = bl.motor(i);
            const double target = op.value().as_double();
            if (!mo.move(target, now())) {
                // The record refuses the target and restores VAL; the callback completes at once.
                m.val.last = NAN;
                m.val.post(mo.val());
                m.lvio.post_int(1);
                op.complete();
                return;
            }
            m.val.post(target);
            post_motor(i);
            if (op.wants_completion())
                m.pending.push_back(op);
            else
                op.complete();
        });
        on_put(p.stop, [this, i](ep::PutOperation& op) {
            if (op.value().as_int() != 0) bl.motor(i).stop(now());
            motors[i].stop.post(static_cast<std::int32_t>(0));
            op.complete();
            post_motor(i);
        });
        auto field = [this, i](ep::SharedPV& pv, double SimMotor::*member, bool limits) {
            on_put(pv, [this, i, member, limits, &pv](ep::PutOperation& op) {
                SimMotor& mo = bl.motor(i);
                mo.*member = op.value().as_double();
                pv.post(mo.*member);
                if (limits) {
                    ep::Metadata md = motors[i].val.pv.metadata();
                    md.control_low = md.display_low = mo.llm;
                    md.control_high = md.display_high = mo.hlm;
                    motors[i].val.pv.set_metadata(md);
                }
                op.complete();
            });
        };
        field(p.hlm, &SimMotor::hlm, true);
        field(p.llm, &SimMotor::llm, true);
        field(p.velo, &SimMotor::velo, false);
        field(p.accl, &SimMotor::accl, false);
        field(p.bdst, &SimMotor::bdst, false);
        field(p.rdbd, &SimMotor::rdbd, false);
        on_put(p.stall, [this, i](ep::PutOperation& op) {
            const int v = op.value().as_int() != 0;
            bl.motor(i).set_stall(v, now());
            motors[i].stall.post(static_cast<std::int32_t>(v));
            op.complete();
        });
        on_put(p.limit_fault, [this, i](ep::PutOperation& op) {
            const int v = std::clamp(op.value().as_int(), -1, 1);
            bl.motor(i).advance(now());
            bl.motor(i).set_limit_fault(v);
            motors[i].limit_fault.post(static_cast<std::int32_t>(v));
            op.complete();
            post_motor(i);
        });

        const std::string n = d.name;
        serve(n, p.val.pv);
        const std::pair<const char*, ep::SharedPV*> fields[] = {
            {".RBV", &p.rbv.pv}, {".DMOV", &p.dmov.pv}, {".MOVN", &p.movn.pv}, {".STOP", &p.stop},
            {".HLM", &p.hlm},    {".LLM", &p.llm},      {".HLS", &p.hls.pv},   {".LLS", &p.lls.pv},
            {".VELO", &p.velo},  {".ACCL", &p.accl},    {".BDST", &p.bdst},    {".RDBD", &p.rdbd},
            {".MRES", &p.mres},  {".MSTA", &p.msta.pv}, {".LVIO", &p.lvio.pv}, {".EGU", &p.egu},
            {".DESC", &p.desc}};
        for (const auto& [suffix, pv] : fields) serve(n + suffix, *pv);
        serve("twin:" + n + ":Element_RBV", p.element.pv);
        serve("twin:" + n + ":Stall", p.stall);
        serve("twin:" + n + ":LimitFault", p.limit_fault);
    }

    void post_motor(std::size_t i) {
        MotorPVs& p = motors[i];
        const SimMotor& mo = bl.motor(i);
        p.rbv.post(mo.rbv());
        p.element.post(mo.element());
        p.movn.post_int(mo.movn());
        p.hls.post_int(mo.hls());
        p.lls.post_int(mo.lls());
        p.msta.post_int(static_cast<std::int32_t>(mo.msta()));
        p.lvio.post_int(mo.lvio());
        // DMOV last, then the callbacks: a client woken by either sees the final readback.
        p.dmov.post_int(mo.dmov());
        if (mo.dmov()) {
            for (auto& op : p.pending) op.complete();
            p.pending.clear();
        }
    }

    void build_camera() {
        const CameraModel& cam = bl.camera();
        const int w = cam.config().width, h = cam.config().height;
        acquire.pv = enum_pv(0, {"Done", "Acquire"}, true);
        acquire.last = 0;
        acquire_rbv.pv = enum_pv(0, {"Done", "Acquire"}, false);
        acquire_rbv.last = 0;
        acquire_time = rw_double(exposure, "s");
        acquire_time_rbv = ro_double(exposure, "s");
        image_mode = enum_pv(single, {"Single", "Multiple", "Continuous"}, true);
        image_mode_rbv = enum_pv(single, {"Single", "Multiple", "Continuous"}, false);
        num_images = rw_long(1);
        num_images_rbv = ro_long(1);
        counter.pv = ro_long(0);
        counter.last = 0;
        image_counter.pv = ro_long(0);
        image_counter.last = 0;
        size0 = ro_long(w);
        size1 = ro_long(h);
        data_type =
            enum_pv(3, {"Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Float32", "Float64"}, false);
        color_mode =
            enum_pv(0, {"Mono", "Bayer", "RGB1", "RGB2", "RGB3", "YUV444", "YUV422", "YUV421"}, false);
        max_x = ro_long(w);
        max_y = ro_long(h);
        array_data = ep::SharedPV(ep::NativeType::Short, static_cast<std::size_t>(w) * h,
                                  ep::Value(std::vector<std::uint16_t>(static_cast<std::size_t>(w) * h, 0)));
        array_data.set_access(read_only());
        total = ro_double(0);
        centroid_x = ro_double(0, "px");
        centroid_y = ro_double(0, "px");
        sigma_x = ro_double(0, "px");
        sigma_y = ro_double(0, "px");
        sigma_xy = ro_double(0);
        max_value = ro_double(0);
        stats_threshold = cam.background_threshold();
        threshold = rw_double(stats_threshold, "", 1);

        on_put(acquire.pv, [this](ep::PutOperation& op) {
            if (op.value().as_int() != 0) {
                if (!acquiring) {
                    acquiring = true;
                    images_done = 0;
                    frame_due = now() + exposure;
                    acquire.post_int(1);
                    acquire_rbv.post_int(1);
                }
                if (op.wants_completion())
                    acquire_pending.push_back(op);
                else
                    op.complete();
            } else {
                stop_acquisition();
                op.complete();
            }
        });
        on_put(acquire_time, [this](ep::PutOperation& op) {
            exposure = std::clamp(op.value().as_double(), 1e-4, 100.0);
            acquire_time.post(exposure);
            acquire_time_rbv.post(exposure);
            op.complete();
        });
        on_put(image_mode, [this](ep::PutOperation& op) {
            mode = std::clamp(op.value().as_int(), 0, 2);
            image_mode.post(static_cast<std::int32_t>(mode));
            image_mode_rbv.post(static_cast<std::int32_t>(mode));
            op.complete();
        });
        on_put(num_images, [this](ep::PutOperation& op) {
            num = std::max(1, op.value().as_int());
            num_images.post(static_cast<std::int32_t>(num));
            num_images_rbv.post(static_cast<std::int32_t>(num));
            op.complete();
        });
        on_put(threshold, [this](ep::PutOperation& op) {
            stats_threshold = op.value().as_double();
            threshold.post(stats_threshold);
            op.complete();
        });

        serve("cam1:Acquire", acquire.pv);
        serve("cam1:Acquire_RBV", acquire_rbv.pv);
        serve("cam1:AcquireTime", acquire_time);
        serve("cam1:AcquireTime_RBV", acquire_time_rbv);
        serve("cam1:ImageMode", image_mode);
        serve("cam1:ImageMode_RBV", image_mode_rbv);
        serve("cam1:NumImages", num_images);
        serve("cam1:NumImages_RBV", num_images_rbv);
        serve("cam1:ArrayCounter_RBV", counter.pv);
        serve("cam1:ArraySize0_RBV", size0);
        serve("cam1:ArraySize1_RBV", size1);
        serve("cam1:DataType_RBV", data_type);
        serve("cam1:ColorMode_RBV", color_mode);
        serve("cam1:MaxSizeX_RBV", max_x);
        serve("cam1:MaxSizeY_RBV", max_y);
        serve("image1:ArrayData", array_data);
        serve("image1:ArrayCounter_RBV", image_counter.pv);
        serve("Stats1:Total_RBV", total);
        serve("Stats1:CentroidX_RBV", centroid_x);
        serve("Stats1:CentroidY_RBV", centroid_y);
        serve("Stats1:SigmaX_RBV", sigma_x);
        serve("Stats1:SigmaY_RBV", sigma_y);
        serve("Stats1:SigmaXY_RBV", sigma_xy);
        serve("Stats1:MaxValue_RBV", max_value);
        serve("Stats1:CentroidThreshold", threshold);
    }

    void stop_acquisition() {
        acquiring = false;
        acquire.post_int(0);
        acquire_rbv.post_int(0);
        for (auto& op : acquire_pending) op.complete();
        acquire_pending.clear();
    }

    void produce_frame() {
        Frame f = bl.acquire(exposure);
        const FrameStats st = frame_stats(f, stats_threshold, bl.camera().hot_pixel_indices());
        array_data.post(ep::Value(std::move(f.pixels)));
        total.post(st.total);
        centroid_x.post(st.centroid_x);
        centroid_y.post(st.centroid_y);
        sigma_x.post(st.sigma_x);
        sigma_y.post(st.sigma_y);
        sigma_xy.post(st.sigma_xy);
        max_value.post(st.max_value);
        ++frames;
        image_counter.post_int(frames);
        counter.post_int(frames);
        beam_dump.post_int(bl.dumped_frames_left());
    }

    void build_twin() {
        fitness.pv = ro_double(bl.fitness(), "", 6);
        const Beam b = bl.beam();
        flux.pv = ro_double(b.flux, "ph/s", 0);
        true_sx.pv = ro_double(b.sigma_x * 1e3, "um", 3);
        true_sy.pv = ro_double(b.sigma_y * 1e3, "um", 3);
        camera_fault = enum_pv(0, {"None", "Empty", "Saturated"}, true);
        beam_dump.pv = rw_long(0);
        beam_dump.last = 0;
        disconnect = scalar(ep::NativeType::String, std::string(), {}, true);
        reconnect = scalar(ep::NativeType::String, std::string(), {}, true);
        time_scale = ro_double(opt.time_scale);
        sim_time.pv = ro_double(0.0, "s", 3);
        on_put(camera_fault, [this](ep::PutOperation& op) {
            const int v = std::clamp(op.value().as_int(), 0, 2);
            bl.set_camera_fault(v == 1   ? FrameFault::empty
                                : v == 2 ? FrameFault::saturated
                                         : FrameFault::none);
            camera_fault.post(static_cast<std::int32_t>(v));
            op.complete();
        });
        on_put(beam_dump.pv, [this](ep::PutOperation& op) {
            bl.dump_beam(op.value().as_int());
            beam_dump.last = NAN;
            beam_dump.post_int(bl.dumped_frames_left());
            op.complete();
        });
        on_put(disconnect, [this](ep::PutOperation& op) {
            const std::string name = op.value().as_string();
            disconnect.post(name);
            op.complete();
            auto it = served.find(name);
            if (it == served.end() || removed.count(name) || name.rfind("twin:", 0) == 0) return;
            server->remove(opt.prefix + name);
            removed.insert(name);
        });
        on_put(reconnect, [this](ep::PutOperation& op) {
            const std::string name = op.value().as_string();
            reconnect.post(name);
            op.complete();
            for (auto it = removed.begin(); it != removed.end();) {
                if (name == "all" || *it == name) {
                    server->add(opt.prefix + *it, served.at(*it));
                    it = removed.erase(it);
                } else {
                    ++it;
                }
            }
        });
        serve("twin:Fitness_RBV", fitness.pv);
        serve("twin:Flux_RBV", flux.pv);
        serve("twin:SigmaX_RBV", true_sx.pv);
        serve("twin:SigmaY_RBV", true_sy.pv);
        serve("twin:CameraFault", camera_fault);
        serve("twin:BeamDump", beam_dump.pv);
        serve("twin:Disconnect", disconnect);
        serve("twin:Reconnect", reconnect);
        serve("twin:TimeScale_RBV", time_scale);
        serve("twin:SimTime_RBV", sim_time.pv);
        last_elements = bl.element_positions();
    }

    void run() {
        auto last_time_post = Clock::now();
        while (!quit.load()) {
            std::deque<std::function<void()>> todo;
            {
                std::unique_lock<std::mutex> lock(queue_mutex);
                queue_cv.wait_for(lock, std::chrono::milliseconds(5),
                                  [this] { return !queue.empty() || quit.load(); });
                todo.swap(queue);
            }
            if (quit.load()) break;
            for (auto& cmd : todo) cmd();
            const double t = now();
            bl.advance(t);
            for (std::size_t i = 0; i < motors.size(); ++i) post_motor(i);
            const std::vector<double> e = bl.element_positions();
            if (e != last_elements) {
                last_elements = e;
                const Beam b = bl.beam();
                fitness.post(log_power_density(b));
                flux.post(b.flux);
                true_sx.post(b.sigma_x * 1e3);
                true_sy.post(b.sigma_y * 1e3);
            }
            if (acquiring && t >= frame_due) {
                produce_frame();
                ++images_done;
                if (mode == single || (mode == multiple && images_done >= num))
                    stop_acquisition();
                else
                    frame_due = now() + exposure;
            }
            if (Clock::now() - last_time_post > std::chrono::milliseconds(100)) {
                sim_time.post(t);
                last_time_post = Clock::now();
            }
        }
    }
};

TwinServer::TwinServer(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
    Impl& s = *impl_;
    if (!(s.opt.time_scale > 0.0)) throw InvalidInput("alignd-twin: the time scale must be positive");
    s.server = std::make_unique<ep::Server>(ep::ServerConfig::from_env().port(s.opt.port));
    s.motors.resize(s.bl.dim());
    for (std::size_t i = 0; i < s.bl.dim(); ++i) s.build_motor(i);
    s.build_camera();
    s.build_twin();
    s.tick = std::thread([&s] { s.run(); });
}

TwinServer::~TwinServer() {
    Impl& s = *impl_;
    s.quit.store(true);
    s.queue_cv.notify_one();
    if (s.tick.joinable()) s.tick.join();
    // Stop the I/O thread before the state its handlers refer to goes away.
    s.server.reset();
    s.queue.clear();
}

std::uint16_t TwinServer::port() const {
    return impl_->server->udp_port();
}

}  // namespace alignd::twin
