// Saved camera frames for `alignd analyze` (and PNG images in reports): PNG 8/16-bit grey (or RGB,
// analysed as luminance) via libpng, TIFF 8/16/32-bit integer and 32/64-bit float grey, strips,
// uncompressed or LZW (any compression libtiff decodes) via libtiff, NumPy .npy (2-D, or 3-D with
// 3 colour samples last, C order, little-endian).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/imaging/image.h"

namespace alignd::daemon::imageio {

// A frame read from a file: owns its pixels, in areaDetector order (x fastest).
struct ImageFile {
    std::string format;  // "png", "tiff", "npy"
    imaging::PixelType type = imaging::PixelType::u8;
    imaging::ColorMode color = imaging::ColorMode::mono;
    int width = 0, height = 0;
    std::vector<std::byte> pixels;

    imaging::ImageView view() const { return {pixels.data(), type, width, height, color}; }
};

// Reads by content (PNG signature, TIFF "II*"/"MM*", NumPy "\x93NUMPY"), not by extension.
// Throws alignd::InvalidInput naming the file and what is unsupported or broken.
ImageFile read_image(const std::string& path);

ImageFile read_png(const std::string& path);
ImageFile read_tiff(const std::string& path);
ImageFile read_npy(const std::string& path);

// Writers. PNG: mono uint8/uint16. TIFF: mono uint8/uint16/uint32/int32/float/double, strips,
// uncompressed or LZW. NPY: any mono or rgb1 view.
void write_png(const std::string& path, const imaging::ImageView& image);
enum class TiffCompression { none, lzw };
void write_tiff(const std::string& path, const imaging::ImageView& image,
                TiffCompression compression = TiffCompression::none);
void write_npy(const std::string& path, const imaging::ImageView& image);

}  // namespace alignd::daemon::imageio
