// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Path and file helpers shared by the dataset, camera and model readers (std::filesystem behind
// one seam).
#ifndef OPENCV_TSTDEPTH_FILE_UTILS_HPP
#define OPENCV_TSTDEPTH_FILE_UTILS_HPP

#include <cstddef>
#include <istream>
#include <string>

namespace cv { namespace tstdepth { namespace detail {

bool fileExists(const std::string& path);
bool directoryExists(const std::string& path);
//! `relative` resolved against `base` (returned unchanged if absolute).
std::string joinPath(const std::string& base, const std::string& relative);
std::string parentPath(const std::string& path);
//! Lower-case extension with the dot (".png"), "" if none.
std::string lowerExtension(const std::string& path);
//! File name without folder and extension ("000000" for ".../velodyne/000000.bin").
std::string fileStem(const std::string& path);
//! `path` without its extension (keeps the folders).
std::string withoutExtension(const std::string& path);
//! Throws cv::Exception naming `what` and `path` if the file does not exist.
void requireFile(const std::string& path, const std::string& what);
//! Bytes from the stream's position to its end (the position is kept): what a header's declared
//! payload is checked against before anything is allocated for it.
long long bytesLeft(std::istream& in);
//! The whole file. `what` names it in messages ("model file"); a file larger than `maxBytes` is
//! refused before more of it is read ("<what> '<path>' is larger than <maxBytes> bytes<tooLargeHint>").
std::string readWholeFile(const std::string& path, const std::string& what, size_t maxBytes = ~(size_t)0,
                          const std::string& tooLargeHint = std::string());

}}}  // namespace cv::tstdepth::detail

#endif
