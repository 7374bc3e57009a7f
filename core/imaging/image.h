// A frame as the camera delivered it: a non-owning view of width x height pixels in areaDetector
// order (x fastest, rows of `width` pixels one after another), never copied by the analysis.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace alignd::imaging {

// The element types areaDetector cameras publish (NDDataType), the ones the analysis accepts.
enum class PixelType { u8, u16, i16, i32, u32, f32, f64 };

// areaDetector NDColorMode: Mono, or RGB with the colour interleaved per pixel (RGB1,
// [x][colour]), per row (RGB2, each row is R row, G row, B row) or per plane (RGB3). Colour frames
// are analysed as luminance Y = 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601, as NDPluginColorConvert).
enum class ColorMode { mono, rgb1, rgb2, rgb3 };

struct ImageView {
    const void* data = nullptr;
    PixelType type = PixelType::u16;
    int width = 0;
    int height = 0;
    ColorMode color = ColorMode::mono;
};

constexpr std::size_t bytes_per_sample(PixelType t) {
    switch (t) {
        case PixelType::u8:
            return 1;
        case PixelType::u16:
        case PixelType::i16:
            return 2;
        case PixelType::i32:
        case PixelType::u32:
        case PixelType::f32:
            return 4;
        case PixelType::f64:
            return 8;
    }
    return 0;
}

constexpr int samples_per_pixel(ColorMode c) {
    return c == ColorMode::mono ? 1 : 3;
}

// Total bytes the view spans.
constexpr std::size_t byte_size(const ImageView& v) {
    return static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.height) *
           static_cast<std::size_t>(samples_per_pixel(v.color)) * bytes_per_sample(v.type);
}

// The largest value the type can hold (the saturation level of an integer camera); 0 for floating
// types, which have no intrinsic full scale.
double type_full_scale(PixelType t);

std::string_view to_string(PixelType t);

template <class T>
constexpr PixelType pixel_type_of();
template <>
constexpr PixelType pixel_type_of<std::uint8_t>() {
    return PixelType::u8;
}
template <>
constexpr PixelType pixel_type_of<std::uint16_t>() {
    return PixelType::u16;
}
template <>
constexpr PixelType pixel_type_of<std::int16_t>() {
    return PixelType::i16;
}
template <>
constexpr PixelType pixel_type_of<std::int32_t>() {
    return PixelType::i32;
}
template <>
constexpr PixelType pixel_type_of<std::uint32_t>() {
    return PixelType::u32;
}
template <>
constexpr PixelType pixel_type_of<float>() {
    return PixelType::f32;
}
template <>
constexpr PixelType pixel_type_of<double>() {
    return PixelType::f64;
}

// A mono view of typed memory: view(ptr, w, h).
template <class T>
ImageView view(const T* data, int width, int height, ColorMode color = ColorMode::mono) {
    return ImageView{data, pixel_type_of<T>(), width, height, color};
}

}  // namespace alignd::imaging
