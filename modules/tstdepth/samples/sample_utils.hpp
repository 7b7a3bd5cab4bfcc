// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Command-line helpers shared by the sample binaries.
#ifndef OPENCV_TSTDEPTH_SAMPLE_UTILS_HPP
#define OPENCV_TSTDEPTH_SAMPLE_UTILS_HPP

#include <opencv2/core.hpp>
#include <opencv2/tstdepth/layers.hpp>
#include <cstdio>
#include <iostream>
#include <string>

namespace tstdepth_samples {

/** Parses "HxW" (height first, as the paper writes sizes: 480x640) into cv::Size(W, H).
 *  Throws a cv::Exception that names the option for anything else. */
inline cv::Size parseSizeHxW(const std::string& text, const char* option = "--size")
{
    int h = 0, w = 0;
    char x = 0, rest = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &h, &x, &w, &rest) != 3 || (x != 'x' && x != 'X') || h <= 0 ||
        w <= 0)
        CV_Error(cv::Error::StsBadArg, std::string(option) +
                                           ": expected HxW with positive integers "
                                           "(e.g. 480x640), got '" +
                                           text + "'");
    return cv::Size(w, h);
}

//! --precision: "fp32", "bf16" or "int8" -> cv::tstdepth::Precision (a clear error otherwise).
inline int parsePrecision(const std::string& text, const char* option = "--precision")
{
    if (text == "fp32")
        return cv::tstdepth::PRECISION_FP32;
    if (text == "bf16")
        return cv::tstdepth::PRECISION_BF16;
    if (text == "int8")
        return cv::tstdepth::PRECISION_INT8;
    CV_Error(cv::Error::StsBadArg, std::string(option) + ": expected fp32, bf16 or int8, got '" + text + "'");
}

/** cv::CommandLineParser reads an option's value only after '=': "--list FILE" sets --list to
 *  "true" and leaves FILE as an unnamed argument, so the tool would later fail on a file named
 *  "true". None of these tools takes unnamed arguments: print what to write instead for the first
 *  such word and return true (the caller exits with 2). */
inline bool reportSpaceSeparatedValue(int argc, const char* const* argv, const char* tool)
{
    for (int i = 1; i < argc; ++i)
    {
        const std::string word = argv[i];
        if (!word.empty() && word[0] == '-')
            continue;
        const std::string option = i > 1 ? argv[i - 1] : "";
        std::cerr << tool << ": unexpected argument '" << word << "': options take their value after '='";
        if (option.size() > 1 && option[0] == '-' && option.find('=') == std::string::npos)
            std::cerr << " (write " << option << "=" << word << ", not " << option << " " << word << ")";
        std::cerr << "; see --help\n";
        return true;
    }
    return false;
}

}  // namespace tstdepth_samples

#endif
