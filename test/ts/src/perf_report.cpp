// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// End-of-run perf summary: console table and CSV.
#include "opencv2/ts/perf_report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <ostream>

namespace perf { namespace detail {
namespace {

std::string fmt(const char* format, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n") == std::string::npos)
        return s;
    std::string out = "\"";
    for (char c : s)
        out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

}  // namespace

std::vector<PerfRecord>& perfRecords()
{
    static std::vector<PerfRecord> records;
    return records;
}

void printSummaryTable(const std::vector<PerfRecord>& records, std::ostream& os)
{
    const char* headers[] = {"Name", "Params", "Samples", "Median ms", "Mean ms", "Min ms"};
    std::vector<std::vector<std::string>> rows;
    for (const PerfRecord& r : records)
    {
        rows.push_back({r.name + (r.failed ? " (FAILED)" : ""), r.params.empty() ? "-" : r.params,
                        std::to_string(r.stats.samples), formatMs(r.stats.median), formatMs(r.stats.mean),
                        formatMs(r.stats.min)});
    }
    size_t width[6];
    for (int c = 0; c < 6; ++c)
    {
        width[c] = std::string(headers[c]).size();
        for (const auto& row : rows)
            width[c] = std::max(width[c], row[c].size());
    }
    // Text columns left-aligned, numbers right-aligned.
    const auto line = [&](const std::vector<std::string>& cells) {
        std::string out;
        for (int c = 0; c < 6; ++c)
        {
            const std::string pad(width[c] - cells[c].size(), ' ');
            out += c < 2 ? cells[c] + pad : pad + cells[c];
            out += c < 5 ? "  " : "";
        }
        return out;
    };
    os << "\n[ PERFSTAT ] Summary of " << records.size() << " perf test(s), times in ms:\n";
    os << line(std::vector<std::string>(headers, headers + 6)) << "\n";
    size_t total = 0;
    for (size_t w : width)
        total += w;
    os << std::string(total + 10, '-') << "\n";
    for (const auto& row : rows)
        os << line(row) << "\n";
    os.flush();
}

std::string formatCsv(const std::vector<PerfRecord>& records)
{
    std::string out = "name,params,samples,median_ms,mean_ms,min_ms,max_ms,stddev_ms,failed\n";
    for (const PerfRecord& r : records)
    {
        out += csvField(r.name) + "," + csvField(r.params) + "," + std::to_string(r.stats.samples);
        for (double v : {r.stats.median, r.stats.mean, r.stats.min, r.stats.max, r.stats.stddev})
            out += "," + fmt("%.9g", v);
        out += std::string(",") + (r.failed ? "1" : "0") + "\n";
    }
    return out;
}

bool writeCsv(const std::vector<PerfRecord>& records, const std::string& path, std::string* error)
{
    std::ofstream f(path, std::ios::binary);
    const std::string text = formatCsv(records);
    f << text;
    f.close();
    if (!f)
    {
        *error = "cannot write perf CSV to '" + path + "'";
        return false;
    }
    return true;
}

}  // namespace detail
}  // namespace perf
