// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Summary statistics of one perf test's samples.
#ifndef TSTDEPTH_OPENCV2_TS_PERF_STATS_HPP
#define TSTDEPTH_OPENCV2_TS_PERF_STATS_HPP

#include <cstddef>
#include <string>
#include <vector>

namespace perf {

struct SampleStats
{  // all times in milliseconds
    std::size_t samples = 0;
    double mean = 0, median = 0, min = 0, max = 0, stddev = 0;
};

// Median of an even count is the mean of the two middle samples; stddev is the
// population standard deviation. No samples -> all zero.
SampleStats computeStats(const std::vector<double>& samplesMs);

// A time in ms with 4 significant digits, never in exponent notation.
std::string formatMs(double ms);

// "(samples=10   mean=12.34   median=12.10   min=11.90   stddev=0.4000 (3.2%))"
std::string formatPerfStat(const SampleStats& s);

}  // namespace perf

#endif  // TSTDEPTH_OPENCV2_TS_PERF_STATS_HPP
