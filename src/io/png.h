#pragma once
/// PNG images of the session format: uint16 depth, 8/16-bit IR, 8-bit colour.
#include <string>

#include "io/types.h"

namespace breathcam {

/// Reads a single-channel 16-bit PNG. expected_width/height of 0 skip the size check.
DepthImage read_depth_png(const std::string& path, int expected_width = 0, int expected_height = 0);
/// Reads a single-channel 8- or 16-bit PNG.
GreyImage read_grey_png(const std::string& path, int expected_width = 0, int expected_height = 0);
/// Reads an 8-bit RGB PNG or JPEG.
ColorImage read_color_image(const std::string& path, int expected_width = 0,
                            int expected_height = 0);

/// compression: zlib level 0–9 (1 is fast and still about 2× smaller than raw).
/// The file appears whole or not at all (a temporary file renamed into place).
void write_depth_png(const std::string& path, const DepthImage& image, int compression = 1);
void write_grey_png(const std::string& path, const GreyImage& image, int compression = 1);
/// The bytes those write, for writers that place the file themselves.
std::string depth_png_bytes(const DepthImage& image, int compression = 1);
std::string grey_png_bytes(const GreyImage& image, int compression = 1);

}  // namespace breathcam
