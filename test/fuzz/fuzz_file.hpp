// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What the file-reader fuzz targets share: the library's readers take paths, so each input is
// written to a scratch file (named per process, so parallel jobs do not collide) first.
#ifndef TSTDEPTH_FUZZ_FILE_HPP
#define TSTDEPTH_FUZZ_FILE_HPP

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

// A path in /tmp unique to this fuzzer process: "/tmp/tstdepth_fuzz_<what>_<pid><ext>".
inline std::string fuzzScratchPath(const std::string& what, const std::string& ext)
{
    return "/tmp/tstdepth_fuzz_" + what + "_" + std::to_string((long)getpid()) + ext;
}

// Writes the bytes to `path`; false when the file cannot be written (the input is then skipped).
inline bool writeFuzzFile(const std::string& path, const uint8_t* data, size_t size)
{
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f)
        return false;
    const bool ok = size == 0 || std::fwrite(data, 1, size, f) == size;
    return std::fclose(f) == 0 && ok;
}

// The targets' common start: OpenCV's log silenced (errors are expected on every input) and one
// thread (the fuzzers run on shared cores).
inline void initFuzzTarget()
{
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    cv::setNumThreads(1);
}

// The readers' contract for a depth map: CV_32FC1 metres, finite and >= 0 (0 = invalid); a
// target aborts (a finding) on anything else.
inline void requireMetres(const cv::Mat& d)
{
    if (d.type() != CV_32FC1 || d.empty())
        std::abort();
    for (int y = 0; y < d.rows; y++)
    {
        const float* p = d.ptr<float>(y);
        for (int x = 0; x < d.cols; x++)
            if (!std::isfinite(p[x]) || p[x] < 0)
                std::abort();
    }
}

// TSTDEPTH_FUZZ_TRACE=1 makes a target print how its reader ended ("<target>: accepted" or
// "<target>: rejected: <message>"): test/fuzz/check_seeds.sh runs each seed so and requires "accepted",
// since a seed the reader rejects leaves everything after the rejecting check unfuzzed.
inline void fuzzTrace(const char* target, const std::string& outcome)
{
    static const bool on = std::getenv("TSTDEPTH_FUZZ_TRACE") != nullptr;
    if (on)
        std::fprintf(stderr, "%s: %s\n", target, outcome.c_str());
}

#endif
