#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "daemon/imageio/image_file.h"
#include "tests/support/subprocess.h"

using namespace alignd::daemon::imageio;
using alignd::imaging::PixelType;
using alignd::imaging::view;

namespace {

template <class T>
std::vector<T> ramp(int w, int h, double scale) {
    std::vector<T> v(static_cast<std::size_t>(w) * h);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<T>(std::fmod(i * scale, 60000.0));
    return v;
}

template <class T>
void check_same(const ImageFile& f, const std::vector<T>& want, int w, int h, PixelType type) {
    CHECK(f.width == w);
    CHECK(f.height == h);
    CHECK(f.type == type);
    REQUIRE(f.pixels.size() == want.size() * sizeof(T));
    CHECK(std::memcmp(f.pixels.data(), want.data(), f.pixels.size()) == 0);
}

}  // namespace

TEST_CASE("PNG, TIFF (none and LZW) and npy frames read back bit for bit, recognised by content") {
    const std::string dir = alignd::test::scratch_dir("imageio");
    const int w = 37, h = 23;  // odd sizes catch row-stride mistakes
    const auto u8 = ramp<std::uint8_t>(w, h, 0.7);
    const auto u16 = ramp<std::uint16_t>(w, h, 57.3);
    const auto u32 = ramp<std::uint32_t>(w, h, 1234.5);
    const auto f32 = ramp<float>(w, h, 0.37);
    const auto f64 = ramp<double>(w, h, 0.91);

    write_png(dir + "/a.png", view(u8.data(), w, h));
    check_same(read_image(dir + "/a.png"), u8, w, h, PixelType::u8);
    write_png(dir + "/b.png", view(u16.data(), w, h));
    check_same(read_image(dir + "/b.png"), u16, w, h, PixelType::u16);
    CHECK(read_image(dir + "/b.png").format == "png");

    for (auto c : {TiffCompression::none, TiffCompression::lzw}) {
        const std::string p = dir + (c == TiffCompression::lzw ? "/lzw" : "/raw");
        write_tiff(p + "8.tif", view(u8.data(), w, h), c);
        check_same(read_image(p + "8.tif"), u8, w, h, PixelType::u8);
        write_tiff(p + "16.tif", view(u16.data(), w, h), c);
        check_same(read_image(p + "16.tif"), u16, w, h, PixelType::u16);
        write_tiff(p + "32.tif", view(u32.data(), w, h), c);
        check_same(read_image(p + "32.tif"), u32, w, h, PixelType::u32);
        write_tiff(p + "f.tif", view(f32.data(), w, h), c);
        check_same(read_image(p + "f.tif"), f32, w, h, PixelType::f32);
    }
    write_npy(dir + "/a.npy", view(u16.data(), w, h));
    check_same(read_image(dir + "/a.npy"), u16, w, h, PixelType::u16);
    write_npy(dir + "/b.npy", view(f64.data(), w, h));
    check_same(read_image(dir + "/b.npy"), f64, w, h, PixelType::f64);
    CHECK(read_image(dir + "/b.npy").format == "npy");
}

TEST_CASE("Unreadable or unsupported image files are refused with the file name") {
    const std::string dir = alignd::test::scratch_dir("imageio_bad");
    { std::ofstream(dir + "/x.png") << "hello"; }
    CHECK_THROWS_WITH(read_image(dir + "/x.png"),
                      Catch::Contains("x.png") && Catch::Contains("not a PNG, TIFF"));
    CHECK_THROWS_AS(read_image(dir + "/missing.tif"), alignd::InvalidInput);
    {
        std::ofstream o(dir + "/f.npy", std::ios::binary);
        const std::string h = "{'descr': '<u2', 'fortran_order': True, 'shape': (2, 2), }";
        o << "\x93NUMPY" << '\x01' << '\x00' << static_cast<char>(h.size()) << '\x00' << h
          << std::string(8, '\0');
    }
    CHECK_THROWS_WITH(read_image(dir + "/f.npy"), Catch::Contains("Fortran-ordered"));
}
