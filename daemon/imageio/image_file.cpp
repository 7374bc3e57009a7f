#include "daemon/imageio/image_file.h"

#include <png.h>
#include <tiffio.h>

#include <array>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include "core/error.h"

namespace alignd::daemon::imageio {
namespace {

using imaging::ColorMode;
using imaging::PixelType;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
    throw InvalidInput(path + ": " + what);
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_file(const std::string& path, const char* mode) {
    File f(std::fopen(path.c_str(), mode));
    if (!f) fail(path, std::string("cannot open: ") + std::strerror(errno));
    return f;
}

struct TiffCloser {
    void operator()(TIFF* t) const { TIFFClose(t); }
};
using Tiff = std::unique_ptr<TIFF, TiffCloser>;

// libpng reports errors by longjmp; its message is kept here for the exception thrown afterwards.
struct PngError {
    char message[256] = "";
};
void png_error_fn(png_structp png, png_const_charp msg) {
    auto* e = static_cast<PngError*>(png_get_error_ptr(png));
    std::snprintf(e->message, sizeof e->message, "%s", msg);
    png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

// Reads the PNG into `out`; returns false (message in err) on a libpng error. No C++ object with a
// destructor lives between setjmp and longjmp here: `out` and `rows` are owned by the caller.
bool png_read_into(std::FILE* fp, ImageFile& out, std::vector<png_bytep>& rows, PngError& err) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        return false;
    }
    png_init_io(png, fp);
    png_read_info(png, info);
    const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    const int depth = png_get_bit_depth(png, info), ctype = png_get_color_type(png, info);
    if (ctype == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (ctype == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (ctype & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png), png_set_strip_alpha(png);
    if (depth == 16) png_set_swap(png);  // PNG is big-endian; the pixels here are host order
    png_read_update_info(png, info);
    const int channels = png_get_channels(png, info);
    out.width = static_cast<int>(w);
    out.height = static_cast<int>(h);
    out.type = depth == 16 ? PixelType::u16 : PixelType::u8;
    out.color = channels >= 3 ? ColorMode::rgb1 : ColorMode::mono;
    const std::size_t row_bytes = png_get_rowbytes(png, info);
    out.pixels.resize(row_bytes * h);
    rows.resize(h);
    for (png_uint_32 y = 0; y < h; ++y)
        rows[y] = reinterpret_cast<png_bytep>(out.pixels.data()) + y * row_bytes;
    png_read_image(png, rows.data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return row_bytes == static_cast<std::size_t>(w) * channels * (depth == 16 ? 2 : 1) && channels != 2;
}

bool png_write_from(std::FILE* fp, const imaging::ImageView& v, std::vector<png_bytep>& rows, PngError& err) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    const int depth = v.type == PixelType::u16 ? 16 : 8;
    png_init_io(png, fp);
    png_set_IHDR(png, info, static_cast<png_uint_32>(v.width), static_cast<png_uint_32>(v.height), depth,
                 PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (depth == 16) png_set_swap(png);
    const std::size_t row_bytes = static_cast<std::size_t>(v.width) * (depth / 8);
    rows.resize(static_cast<std::size_t>(v.height));
    auto* base = static_cast<png_bytep>(const_cast<void*>(v.data));
    for (int y = 0; y < v.height; ++y) rows[y] = base + static_cast<std::size_t>(y) * row_bytes;
    png_write_image(png, rows.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

struct NpyType {
    const char* descr;
    PixelType type;
};
constexpr std::array<NpyType, 9> kNpyTypes{{{"|u1", PixelType::u8},
                                            {"<u1", PixelType::u8},
                                            {"<u2", PixelType::u16},
                                            {"<i2", PixelType::i16},
                                            {"<i4", PixelType::i32},
                                            {"<u4", PixelType::u32},
                                            {"<f4", PixelType::f32},
                                            {"<f8", PixelType::f64},
                                            {"|b1", PixelType::u8}}};

// The value of key in the .npy header dict, e.g. 'descr': '<u2' -> <u2, 'shape': (480, 640) -> 480, 640.
std::string npy_field(const std::string& header, const std::string& key) {
    const auto k = header.find("'" + key + "'");
    if (k == std::string::npos) return {};
    auto p = header.find(':', k);
    if (p == std::string::npos) return {};
    ++p;
    while (p < header.size() && header[p] == ' ') ++p;
    if (p >= header.size()) return {};
    if (header[p] == '\'') {
        const auto e = header.find('\'', p + 1);
        return e == std::string::npos ? std::string{} : header.substr(p + 1, e - p - 1);
    }
    if (header[p] == '(') {
        const auto e = header.find(')', p);
        return e == std::string::npos ? std::string{} : header.substr(p + 1, e - p - 1);
    }
    const auto e = header.find_first_of(",}", p);
    return header.substr(p, e - p);
}

}  // namespace

ImageFile read_image(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open");
    unsigned char magic[8] = {};
    in.read(reinterpret_cast<char*>(magic), 8);
    if (in.gcount() >= 8 && png_sig_cmp(magic, 0, 8) == 0) return read_png(path);
    if (in.gcount() >= 4 && ((magic[0] == 'I' && magic[1] == 'I' && magic[2] == 42 && magic[3] == 0) ||
                             (magic[0] == 'M' && magic[1] == 'M' && magic[2] == 0 && magic[3] == 42)))
        return read_tiff(path);
    if (in.gcount() >= 6 && magic[0] == 0x93 && std::memcmp(magic + 1, "NUMPY", 5) == 0)
        return read_npy(path);
    fail(path, "not a PNG, TIFF or NumPy .npy file");
}

ImageFile read_png(const std::string& path) {
    File fp = open_file(path, "rb");
    ImageFile out;
    out.format = "png";
    std::vector<png_bytep> rows;
    PngError err;
    if (!png_read_into(fp.get(), out, rows, err))
        fail(path, std::string("unreadable PNG") + (err.message[0] ? std::string(": ") + err.message : ""));
    return out;
}

ImageFile read_tiff(const std::string& path) {
    Tiff tif(TIFFOpen(path.c_str(), "r"));
    if (!tif) fail(path, "unreadable TIFF");
    std::uint32_t w = 0, h = 0;
    std::uint16_t bits = 0, spp = 1, format = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
    TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h);
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
    if (TIFFIsTiled(tif.get())) fail(path, "tiled TIFF is not supported (strips only)");
    if (spp != 1 && !(spp == 3 && planar == PLANARCONFIG_CONTIG))
        fail(path, std::to_string(spp) + " samples per pixel: only grey or interleaved RGB");
    ImageFile out;
    out.format = "tiff";
    out.width = static_cast<int>(w);
    out.height = static_cast<int>(h);
    out.color = spp == 3 ? ColorMode::rgb1 : ColorMode::mono;
    if (format == SAMPLEFORMAT_UINT && bits == 8)
        out.type = PixelType::u8;
    else if (format == SAMPLEFORMAT_UINT && bits == 16)
        out.type = PixelType::u16;
    else if (format == SAMPLEFORMAT_UINT && bits == 32)
        out.type = PixelType::u32;
    else if (format == SAMPLEFORMAT_INT && bits == 16)
        out.type = PixelType::i16;
    else if (format == SAMPLEFORMAT_INT && bits == 32)
        out.type = PixelType::i32;
    else if (format == SAMPLEFORMAT_IEEEFP && bits == 32)
        out.type = PixelType::f32;
    else if (format == SAMPLEFORMAT_IEEEFP && bits == 64)
        out.type = PixelType::f64;
    else
        fail(path, std::to_string(bits) + "-bit samples of format " + std::to_string(format) +
                       " are not supported");
    const std::size_t row_bytes = static_cast<std::size_t>(w) * spp * imaging::bytes_per_sample(out.type);
    if (static_cast<std::size_t>(TIFFScanlineSize64(tif.get())) != row_bytes)
        fail(path, "unexpected scanline size");
    out.pixels.resize(row_bytes * h);
    for (std::uint32_t y = 0; y < h; ++y)
        if (TIFFReadScanline(tif.get(), out.pixels.data() + y * row_bytes, y, 0) < 0)
            fail(path, "TIFF read error at row " + std::to_string(y));
    return out;
}

ImageFile read_npy(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open");
    char pre[10];
    in.read(pre, 10);
    if (in.gcount() != 10 || static_cast<unsigned char>(pre[0]) != 0x93 ||
        std::memcmp(pre + 1, "NUMPY", 5) != 0)
        fail(path, "not a NumPy .npy file");
    const int major = static_cast<unsigned char>(pre[6]);
    std::size_t header_len = static_cast<unsigned char>(pre[8]) | (static_cast<unsigned char>(pre[9]) << 8);
    if (major >= 2) {
        char more[2];
        in.read(more, 2);
        header_len |= (static_cast<std::size_t>(static_cast<unsigned char>(more[0])) << 16) |
                      (static_cast<std::size_t>(static_cast<unsigned char>(more[1])) << 24);
    }
    if (header_len > (1u << 20)) fail(path, "implausible .npy header length");
    std::string header(header_len, '\0');
    in.read(header.data(), static_cast<std::streamsize>(header_len));
    const std::string descr = npy_field(header, "descr"), order = npy_field(header, "fortran_order"),
                      shape = npy_field(header, "shape");
    ImageFile out;
    out.format = "npy";
    bool known = false;
    for (const auto& t : kNpyTypes)
        if (descr == t.descr) out.type = t.type, known = true;
    if (!known)
        fail(path,
             "dtype '" + descr + "' is not supported (uint8/16/32, int16/32, float32/64, little-endian)");
    if (order != "False") fail(path, "Fortran-ordered arrays are not supported (save with order='C')");
    std::vector<long> dims;
    for (std::size_t p = 0; p < shape.size();) {
        while (p < shape.size() && (shape[p] == ' ' || shape[p] == ',')) ++p;
        if (p >= shape.size()) break;
        std::size_t used = 0;
        dims.push_back(std::stol(shape.substr(p), &used));
        p += used;
    }
    if (!(dims.size() == 2 || (dims.size() == 3 && dims[2] == 3)))
        fail(path, "shape (" + shape + ") is not (height, width) or (height, width, 3)");
    out.height = static_cast<int>(dims[0]);
    out.width = static_cast<int>(dims[1]);
    out.color = dims.size() == 3 ? ColorMode::rgb1 : ColorMode::mono;
    out.pixels.resize(imaging::byte_size(out.view()));
    in.read(reinterpret_cast<char*>(out.pixels.data()), static_cast<std::streamsize>(out.pixels.size()));
    if (static_cast<std::size_t>(in.gcount()) != out.pixels.size()) fail(path, "truncated .npy data");
    return out;
}

void write_png(const std::string& path, const imaging::ImageView& v) {
    if (v.color != ColorMode::mono || (v.type != PixelType::u8 && v.type != PixelType::u16))
        fail(path, "PNG output takes mono uint8 or uint16 frames");
    File fp = open_file(path, "wb");
    std::vector<png_bytep> rows;
    PngError err;
    if (!png_write_from(fp.get(), v, rows, err)) fail(path, std::string("PNG write failed: ") + err.message);
}

void write_tiff(const std::string& path, const imaging::ImageView& v, TiffCompression compression) {
    if (v.color != ColorMode::mono) fail(path, "TIFF output takes mono frames");
    Tiff tif(TIFFOpen(path.c_str(), "w"));
    if (!tif) fail(path, "cannot create TIFF");
    const std::uint16_t bits = static_cast<std::uint16_t>(8 * imaging::bytes_per_sample(v.type));
    const std::uint16_t format = (v.type == PixelType::f32 || v.type == PixelType::f64) ? SAMPLEFORMAT_IEEEFP
                                 : (v.type == PixelType::i16 || v.type == PixelType::i32) ? SAMPLEFORMAT_INT
                                                                                          : SAMPLEFORMAT_UINT;
    TIFFSetField(tif.get(), TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(v.width));
    TIFFSetField(tif.get(), TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(v.height));
    TIFFSetField(tif.get(), TIFFTAG_BITSPERSAMPLE, bits);
    TIFFSetField(tif.get(), TIFFTAG_SAMPLESPERPIXEL, static_cast<std::uint16_t>(1));
    TIFFSetField(tif.get(), TIFFTAG_SAMPLEFORMAT, format);
    TIFFSetField(tif.get(), TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif.get(), TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif.get(), TIFFTAG_COMPRESSION,
                 compression == TiffCompression::lzw ? COMPRESSION_LZW : COMPRESSION_NONE);
    TIFFSetField(tif.get(), TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tif.get(), 0));
    const std::size_t row_bytes = static_cast<std::size_t>(v.width) * imaging::bytes_per_sample(v.type);
    std::vector<std::byte> row(row_bytes);  // TIFFWriteScanline may modify its buffer
    for (int y = 0; y < v.height; ++y) {
        std::memcpy(row.data(),
                    static_cast<const std::byte*>(v.data) + static_cast<std::size_t>(y) * row_bytes,
                    row_bytes);
        if (TIFFWriteScanline(tif.get(), row.data(), static_cast<std::uint32_t>(y), 0) < 0)
            fail(path, "TIFF write error at row " + std::to_string(y));
    }
}

void write_npy(const std::string& path, const imaging::ImageView& v) {
    const char* descr = nullptr;
    for (const auto& t : kNpyTypes)
        if (t.type == v.type && !descr && std::string_view(t.descr) != "<u1") descr = t.descr;
    if (v.color != ColorMode::mono && v.color != ColorMode::rgb1)
        fail(path, "NPY output takes mono or rgb1 frames");
    std::string header = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" +
                         std::to_string(v.height) + ", " + std::to_string(v.width) +
                         (v.color == ColorMode::rgb1 ? ", 3" : "") + "), }";
    // Pad with spaces so that the data starts on a 64-byte boundary; the header ends in '\n'.
    const std::size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header += '\n';
    std::ofstream out(path, std::ios::binary);
    if (!out) fail(path, "cannot create");
    const char pre[8] = {'\x93', 'N', 'U', 'M', 'P', 'Y', 1, 0};
    out.write(pre, 8);
    const char len[2] = {static_cast<char>(header.size() & 0xff), static_cast<char>(header.size() >> 8)};
    out.write(len, 2);
    out << header;
    out.write(static_cast<const char*>(v.data), static_cast<std::streamsize>(imaging::byte_size(v)));
    if (!out) fail(path, "write failed");
}

}  // namespace alignd::daemon::imageio
