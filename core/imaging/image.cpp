#include "core/imaging/image.h"

#include <cstdint>
#include <limits>

namespace alignd::imaging {

double type_full_scale(PixelType t) {
    switch (t) {
        case PixelType::u8:
            return std::numeric_limits<std::uint8_t>::max();
        case PixelType::u16:
            return std::numeric_limits<std::uint16_t>::max();
        case PixelType::i16:
            return std::numeric_limits<std::int16_t>::max();
        case PixelType::i32:
            return std::numeric_limits<std::int32_t>::max();
        case PixelType::u32:
            return std::numeric_limits<std::uint32_t>::max();
        case PixelType::f32:
        case PixelType::f64:
            return 0;
    }
    return 0;
}

std::string_view to_string(PixelType t) {
    switch (t) {
        case PixelType::u8:
            return "uint8";
        case PixelType::u16:
            return "uint16";
        case PixelType::i16:
            return "int16";
        case PixelType::i32:
            return "int32";
        case PixelType::u32:
            return "uint32";
        case PixelType::f32:
            return "float32";
        case PixelType::f64:
            return "float64";
    }
    return "?";
}

}  // namespace alignd::imaging
