// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Reader for SGI images (.rgb / .sgi / .bw), the texture format of the TORCS race tracks and
// cars; OpenCV does not read it.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace synth {

// Decodes an 8-bit SGI image (verbatim or run-length encoded, 1-4 channels) to BGR (1 or 3
// channels) or BGRA (2 or 4 channels), top row first. Throws std::runtime_error naming `source`
// and what is wrong (no SGI magic, 16-bit channels, a size over 16384, a truncated file, run-length
// tables or runs that leave the file or the row).
cv::Mat decodeSgiImage(const std::vector<uint8_t>& bytes, const std::string& source = "SGI image");
// Reads and decodes a file; throws when it cannot be read.
cv::Mat readSgiImage(const std::string& path);

}  // namespace synth
