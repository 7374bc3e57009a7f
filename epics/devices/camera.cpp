// Camera: areaDetector acquisition, readout at the current size and type, averaging, dark frames.
#include "epics/camera.h"

#include <spdlog/spdlog.h>

#include <cstring>
#include <thread>

namespace alignd::epics {

namespace {

using Clock = std::chrono::steady_clock;

// NDDataType_t (DataType_RBV index): Int8 0, UInt8 1, Int16 2, UInt16 3, Int32 4, UInt32 5,
// Int64 6, UInt64 7, Float32 8, Float64 9.
imaging::PixelType pixel_type(int nd, const std::string& camera) {
    switch (nd) {
        case 0:  // Int8 travels as CA char; read as unsigned (imaging has no signed 8-bit type)
        case 1:
            return imaging::PixelType::u8;
        case 2:
            return imaging::PixelType::i16;
        case 3:
            return imaging::PixelType::u16;
        case 4:
            return imaging::PixelType::i32;
        case 5:
            return imaging::PixelType::u32;
        case 8:
            return imaging::PixelType::f32;
        case 9:
            return imaging::PixelType::f64;
        default:
            throw CameraError("camera '" + camera + "': DataType_RBV " + std::to_string(nd) +
                              " (64-bit integers) cannot travel over Channel Access");
    }
}

template <class T>
void store(Frame& f, std::vector<T>&& v) {
    f.bytes.resize(v.size() * sizeof(T));
    std::memcpy(f.bytes.data(), v.data(), f.bytes.size());
}

template <class T>
double sample(const Frame& f, std::size_t i) {
    T v;
    std::memcpy(&v, f.bytes.data() + i * sizeof(T), sizeof(T));
    return static_cast<double>(v);
}

Frame f64_frame(int w, int h) {
    Frame f;
    f.width = w;
    f.height = h;
    f.type = imaging::PixelType::f64;
    f.bytes.assign(f.pixels() * sizeof(double), 0);
    return f;
}

}  // namespace

double Frame::at(std::size_t i) const {
    switch (type) {
        case imaging::PixelType::u8:
            return bytes[i];
        case imaging::PixelType::u16:
            return sample<std::uint16_t>(*this, i);
        case imaging::PixelType::i16:
            return sample<std::int16_t>(*this, i);
        case imaging::PixelType::i32:
            return sample<std::int32_t>(*this, i);
        case imaging::PixelType::u32:
            return sample<std::uint32_t>(*this, i);
        case imaging::PixelType::f32:
            return sample<float>(*this, i);
        case imaging::PixelType::f64:
            return sample<double>(*this, i);
    }
    return 0;
}

Frame average(const std::vector<Frame>& frames) {
    if (frames.empty()) throw CameraError("average of no frames");
    Frame out = f64_frame(frames[0].width, frames[0].height);
    auto* acc = reinterpret_cast<double*>(out.bytes.data());
    for (const Frame& f : frames) {
        if (f.width != out.width || f.height != out.height)
            throw CameraError("cannot average frames of different sizes (" + std::to_string(f.width) + "x" +
                              std::to_string(f.height) + " and " + std::to_string(out.width) + "x" +
                              std::to_string(out.height) + ")");
        for (std::size_t i = 0; i < out.pixels(); ++i) acc[i] += f.at(i);
    }
    for (std::size_t i = 0; i < out.pixels(); ++i) acc[i] /= static_cast<double>(frames.size());
    out.counter = frames.back().counter;
    out.stamp = frames.back().stamp;
    out.averaged = static_cast<int>(frames.size());
    return out;
}

Frame subtract(const Frame& a, const Frame& b) {
    if (a.width != b.width || a.height != b.height)
        throw CameraError("dark frame size differs from the frame's");
    Frame out = f64_frame(a.width, a.height);
    auto* d = reinterpret_cast<double*>(out.bytes.data());
    for (std::size_t i = 0; i < out.pixels(); ++i) d[i] = a.at(i) - b.at(i);
    out.counter = a.counter;
    out.stamp = a.stamp;
    out.averaged = a.averaged;
    return out;
}

struct Camera::Impl {
    CameraConfig cfg;
    std::optional<Channel> acquire, counter, size0, size1, data_type, array;
    std::optional<Channel> shutter;
    std::optional<Frame> dark;

    std::string cam(const char* pv) const { return cfg.prefix + cfg.cam + pv; }
    [[noreturn]] void fail(const std::string& msg) const {
        throw CameraError("camera '" + cfg.name + "': " + msg);
    }

    std::int64_t read_counter() const { return counter->get<std::int32_t>(); }

    Frame read() const {
        Frame f;
        f.width = size0->get<std::int32_t>();
        f.height = size1->get<std::int32_t>();
        if (f.width <= 0 || f.height <= 0)
            fail("frame size " + std::to_string(f.width) + "x" + std::to_string(f.height) + " from " +
                 size0->name());
        f.type = pixel_type(data_type->get<std::uint16_t>(), cfg.name);
        const std::size_t n = f.pixels();
        auto check = [&](std::size_t got) {
            if (got < n)
                fail(array->name() + " holds " + std::to_string(got) + " elements, the frame needs " +
                     std::to_string(n) + " (" + std::to_string(f.width) + "x" + std::to_string(f.height) +
                     ")");
        };
        auto fetch = [&](auto tag) {
            using T = decltype(tag);
            auto v = array->get_timed<std::vector<T>>(cfg.timeout);
            check(v.value.size());
            v.value.resize(n);
            f.stamp = v.stamp;
            store(f, std::move(v.value));
        };
        switch (f.type) {
            case imaging::PixelType::u8:
                fetch(std::uint8_t{});
                break;
            case imaging::PixelType::u16:
                fetch(std::uint16_t{});
                break;
            case imaging::PixelType::i16:
                fetch(std::int16_t{});
                break;
            case imaging::PixelType::i32:
            case imaging::PixelType::u32:
                fetch(std::int32_t{});
                break;  // same bits
            case imaging::PixelType::f32:
                fetch(float{});
                break;
            case imaging::PixelType::f64:
                fetch(double{});
                break;
        }
        f.counter = read_counter();
        return f;
    }

    void wait_counter_above(std::int64_t c, const Clock::time_point deadline) const {
        while (read_counter() <= c) {
            if (Clock::now() > deadline)
                fail(counter->name() + " did not advance past " + std::to_string(c) + " within " +
                     std::to_string(cfg.timeout) + " s");
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    }

    Frame one() {
        const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(cfg.timeout));
        const std::int64_t before = read_counter();
        if (cfg.trigger == Trigger::Acquire) {
            PutCompletion done = acquire->put_callback(std::int16_t{1});
            if (!done.wait(cfg.timeout)) {
                try {
                    acquire->put(std::int16_t{0});
                } catch (const std::exception&) {
                }
                fail(acquire->name() + " did not complete within " + std::to_string(cfg.timeout) + " s");
            }
            // The array plugin may post the frame a moment after the driver says done.
            wait_counter_above(before, deadline);
        } else {
            wait_counter_above(before + cfg.skip_frames, deadline);
        }
        return read();
    }
};

Camera::Camera(const Context& ctx, CameraConfig config) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.cfg = std::move(config);
    m.acquire.emplace(ctx, m.cam("Acquire"));
    m.counter.emplace(ctx, m.cam("ArrayCounter_RBV"));
    m.size0.emplace(ctx, m.cam("ArraySize0_RBV"));
    m.size1.emplace(ctx, m.cam("ArraySize1_RBV"));
    m.data_type.emplace(ctx, m.cam("DataType_RBV"));
    m.array.emplace(ctx, m.cfg.prefix + m.cfg.image + "ArrayData");
    if (!m.cfg.shutter.empty()) m.shutter.emplace(ctx, m.cfg.shutter);
    try {
        for (auto* ch : {&m.acquire, &m.counter, &m.size0, &m.size1, &m.data_type, &m.array, &m.shutter})
            if (*ch) (*ch)->wait_connected(m.cfg.connect_timeout);
        if (m.cfg.trigger == Trigger::Acquire && m.cfg.single_mode) {
            Channel mode(ctx, m.cam("ImageMode"));
            mode.wait_connected(m.cfg.connect_timeout);
            mode.put_wait(std::uint16_t{0}, m.cfg.connect_timeout);
        }
    } catch (const CaError& e) {
        m.fail(std::string("cannot connect: ") + e.what());
    }
}

Camera::~Camera() = default;
Camera::Camera(Camera&&) noexcept = default;
Camera& Camera::operator=(Camera&&) noexcept = default;

const CameraConfig& Camera::config() const {
    return impl_->cfg;
}
Frame Camera::read() const {
    return impl_->read();
}
std::int64_t Camera::counter() const {
    return impl_->read_counter();
}
const std::optional<Frame>& Camera::dark() const {
    return impl_->dark;
}

Frame Camera::acquire(int n, bool subtract_dark) {
    if (n < 1)
        throw InvalidInput("camera '" + impl_->cfg.name + "': cannot average " + std::to_string(n) +
                           " frames");
    if (subtract_dark && !impl_->dark) impl_->fail("no dark frame was captured");
    Frame f;
    try {
        if (n == 1) {
            f = impl_->one();
        } else {
            std::vector<Frame> frames;
            for (int i = 0; i < n; ++i) frames.push_back(impl_->one());
            f = average(frames);
        }
    } catch (const CaError& e) {
        impl_->fail(e.what());
    }
    return subtract_dark ? subtract(f, *impl_->dark) : f;
}

const Frame& Camera::capture_dark(int n) {
    Impl& m = *impl_;
    if (m.shutter) m.shutter->put_wait(m.cfg.shutter_closed, m.cfg.timeout);
    std::optional<Frame> d;
    try {
        d = acquire(std::max(n, 1));
    } catch (...) {
        if (m.shutter) m.shutter->put_wait(m.cfg.shutter_open, m.cfg.timeout);
        throw;
    }
    if (m.shutter) m.shutter->put_wait(m.cfg.shutter_open, m.cfg.timeout);
    if (d->type != imaging::PixelType::f64) d = average({*d});
    m.dark = std::move(d);
    spdlog::info("camera '{}': dark frame of {} frame(s), {}x{}", m.cfg.name, m.dark->averaged, m.dark->width,
                 m.dark->height);
    return *m.dark;
}

}  // namespace alignd::epics
