// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Command-line flags of our test and perf executables.
//
// They are parsed and removed from argv before GoogleTest sees the rest, so
// gtest never warns about them. Defaults follow OpenCV's ts where it has the
// same flag.
#ifndef TSTDEPTH_OPENCV2_TS_TS_OPTIONS_HPP
#define TSTDEPTH_OPENCV2_TS_TS_OPTIONS_HPP

#include <cstdint>
#include <iosfwd>
#include <string>

namespace cvtest {

struct Options
{
    int perfMinSamples = 10;  // --perf_min_samples, $OPENCV_PERF_MIN_SAMPLES
    int perfMaxSamples = 100;  // --perf_max_samples: cap when the time budget is not reached
    double perfTimeLimit = 3.0;  // --perf_time_limit, seconds per perf test
    int perfWarmup = 1;  // --perf_warmup: untimed iterations before sampling
    int perfThreads = -1;  // --perf_threads: cv::setNumThreads(N) if >= 0
    std::string perfCsvPath;  // --perf_write_csv: summary table as CSV
    uint64_t testSeed = 809564;  // --test_seed: cv::theRNG() state at each test start
    bool helpRequested = false;  // --help / -h / -? / --gtest_help seen (left in argv for gtest)
};

// The process-wide options, filled in by CV_TEST_MAIN / CV_PERF_TEST_MAIN.
// Tests that build their own main() get the defaults.
Options& options();

namespace detail {

// Applies environment overrides ($OPENCV_PERF_MIN_SAMPLES). False + *error on a bad value.
bool applyEnvironment(Options* opts, std::string* error);

// Parses our flags out of argv (compacting it and updating *argc). Flags
// with a malformed value, and unknown --perf_* / --test_* flags, make it
// return false with *error set; argv is then left partially compacted.
bool parseFlags(int* argc, char** argv, Options* opts, std::string* error);

void printFlagsHelp(std::ostream& os);

}  // namespace detail
}  // namespace cvtest

#endif  // TSTDEPTH_OPENCV2_TS_TS_OPTIONS_HPP
