// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Collects every perf test's result for the end-of-run table and CSV.
#ifndef TSTDEPTH_OPENCV2_TS_PERF_REPORT_HPP
#define TSTDEPTH_OPENCV2_TS_PERF_REPORT_HPP

#include <iosfwd>
#include <string>
#include <vector>

#include "opencv2/ts/perf_stats.hpp"

namespace perf { namespace detail {

struct PerfRecord
{
    std::string name;  // "Suite.test/3"
    std::string params;  // gtest's printout of GetParam(), "" if not parameterized
    SampleStats stats;
    bool failed = false;
};

// Process-wide list of results, appended to as perf tests finish.
std::vector<PerfRecord>& perfRecords();

void printSummaryTable(const std::vector<PerfRecord>& records, std::ostream& os);

// CSV with a header row; fields with commas/quotes are quoted. Times in ms.
std::string formatCsv(const std::vector<PerfRecord>& records);
bool writeCsv(const std::vector<PerfRecord>& records, const std::string& path, std::string* error);

}  // namespace detail
}  // namespace perf

#endif  // TSTDEPTH_OPENCV2_TS_PERF_REPORT_HPP
