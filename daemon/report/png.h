// Beam images as PNG (libpng), for the journal and the report.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace alignd::daemon {

// An 8-bit grey PNG of a frame of `width` x `height` pixel values (row-major), scaled linearly
// from the frame's minimum to its maximum so that a dim beam stays visible.
std::vector<unsigned char> encode_png(const std::vector<double>& pixels, int width, int height);
std::string base64(const std::vector<unsigned char>& bytes);

}  // namespace alignd::daemon
