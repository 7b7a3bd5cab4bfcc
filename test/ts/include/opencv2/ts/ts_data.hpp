// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Locating test data files (cvtest::findDataFile and friends).
//
// Search order, first hit wins:
//   1. each entry of $OPENCV_TEST_DATA_PATH (colon-separated, read at every call)
//   2. TSTDEPTH_TEST_DATA_DIR, a compile-time string the calling target may define
// Within each root, every registered sub-directory (CV_TEST_MAIN's first
// argument, addDataSearchSubDirectory) is tried before the root itself.
#ifndef TSTDEPTH_OPENCV2_TS_TS_DATA_HPP
#define TSTDEPTH_OPENCV2_TS_TS_DATA_HPP

#include <string>
#include <vector>

namespace cvtest {

// Registers "<root>/<subdir>" as a place to look in, ahead of "<root>" alone.
// Later registrations are searched first, as in OpenCV.
void addDataSearchSubDirectory(const std::string& subdir);

namespace detail {

// The roots findDataFile searches, in order; compiledDefault may be null.
std::vector<std::string> dataSearchRoots(const char* compiledDefault);

// Every candidate path for `relative`, in search order.
std::vector<std::string> dataSearchCandidates(const std::string& relative, const char* compiledDefault);

// Returns the first existing candidate. If none exists: throws cv::Exception
// (listing each path tried) when required, else returns "".
std::string findDataImpl(const std::string& relative, bool required, bool wantDirectory,
                         const char* compiledDefault);

}  // namespace detail

#ifdef TSTDEPTH_TEST_DATA_DIR
#define TSTDEPTH_TS_COMPILED_DATA_DIR_ TSTDEPTH_TEST_DATA_DIR
#else
#define TSTDEPTH_TS_COMPILED_DATA_DIR_ nullptr
#endif

// These are `static` on purpose: TSTDEPTH_TEST_DATA_DIR is a per-target
// definition, so each translation unit must see the value it was compiled
// with. Internal linkage keeps differing values from violating the ODR.

// Path of an existing data file. A relative path is resolved as described at
// the top of this header; an existing absolute path is returned unchanged.
// Not found: throws cv::Exception if required (the test fails with the list
// of paths tried), otherwise returns an empty string.
static inline std::string findDataFile(const std::string& relative, bool required = true)
{
    return detail::findDataImpl(relative, required, false, TSTDEPTH_TS_COMPILED_DATA_DIR_);
}

// Same as findDataFile, for a directory.
static inline std::string findDataDirectory(const std::string& relative, bool required = true)
{
    return detail::findDataImpl(relative, required, true, TSTDEPTH_TS_COMPILED_DATA_DIR_);
}

}  // namespace cvtest

#endif  // TSTDEPTH_OPENCV2_TS_TS_DATA_HPP
