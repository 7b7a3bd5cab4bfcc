// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "opencv2/ts/perf_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace perf {

SampleStats computeStats(const std::vector<double>& samplesMs)
{
    SampleStats s;
    s.samples = samplesMs.size();
    if (samplesMs.empty())
        return s;
    std::vector<double> sorted(samplesMs);
    std::sort(sorted.begin(), sorted.end());
    const size_t n = sorted.size();
    s.min = sorted.front();
    s.max = sorted.back();
    s.median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    double sum = 0;
    for (double v : sorted)
        sum += v;
    s.mean = sum / n;
    double sq = 0;
    for (double v : sorted)
        sq += (v - s.mean) * (v - s.mean);
    s.stddev = std::sqrt(sq / n);
    return s;
}

std::string formatMs(double ms)
{
    // Four significant digits in fixed notation: "12.34", "0.03947", "1094".
    // A fixed %.3f would print 0.000 for sub-microsecond bodies, %g would switch to 8e-05.
    int decimals = 0;
    if (ms > 0 && ms < 1000)
        decimals = std::min(6, 3 - static_cast<int>(std::floor(std::log10(ms))));
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, ms);
    return buf;
}

std::string formatPerfStat(const SampleStats& s)
{
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.1f%%", s.mean > 0 ? 100.0 * s.stddev / s.mean : 0.0);
    return "(samples=" + std::to_string(s.samples) + "   mean=" + formatMs(s.mean) +
           "   median=" + formatMs(s.median) + "   min=" + formatMs(s.min) +
           "   stddev=" + formatMs(s.stddev) + " (" + pct + "))";
}

}  // namespace perf
