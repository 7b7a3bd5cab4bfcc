// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What CV_TEST_MAIN / CV_PERF_TEST_MAIN do around RUN_ALL_TESTS().
#include "opencv2/ts/ts_main.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cstdio>
#include <iostream>

#include "opencv2/ts/perf_report.hpp"
#include "opencv2/ts/ts_data.hpp"

namespace cvtest { namespace detail {
namespace {

// Every test starts from the same cv::theRNG() state, so a test's random data
// does not depend on which tests ran before it (gtest_filter, shuffle).
class RngResetListener : public ::testing::EmptyTestEventListener
{
public:
    explicit RngResetListener(uint64_t seed) : seed_(seed) {}
    void OnTestStart(const ::testing::TestInfo&) override { cv::theRNG() = cv::RNG(seed_); }

private:
    uint64_t seed_;
};

}  // namespace

int initMain(int* argc, char** argv, MainKind kind, const char* name)
{
    Options& opts = options();
    std::string error;
    if (!applyEnvironment(&opts, &error) || !parseFlags(argc, argv, &opts, &error))
    {
        std::cerr << argv[0] << ": " << error << "\n";
        return 2;
    }
    if (kind == MainKind::Test && name)
        addDataSearchSubDirectory(name);

    ::testing::InitGoogleTest(argc, argv);
    if (opts.helpRequested)
    {
        printFlagsHelp(std::cout);
        return 0;
    }

    if (opts.perfThreads >= 0)
        cv::setNumThreads(opts.perfThreads);
    ::testing::UnitTest::GetInstance()->listeners().Append(new RngResetListener(opts.testSeed));

    std::printf("[ INFO     ] %s '%s': OpenCV %s, %d threads, seed %llu\n",
                kind == MainKind::Perf ? "perf module" : "test data subdir", name ? name : "", CV_VERSION,
                cv::getNumThreads(), static_cast<unsigned long long>(opts.testSeed));
    if (kind == MainKind::Perf)
        std::printf("[ INFO     ] perf: min_samples=%d max_samples=%d time_limit=%.3gs warmup=%d\n",
                    opts.perfMinSamples, opts.perfMaxSamples, opts.perfTimeLimit, opts.perfWarmup);
    std::fflush(stdout);
    return -1;
}

int runMain()
{
    int rc = RUN_ALL_TESTS();
    const std::vector<perf::detail::PerfRecord>& records = perf::detail::perfRecords();
    if (!records.empty())
        perf::detail::printSummaryTable(records, std::cout);
    const std::string& csv = options().perfCsvPath;
    if (!csv.empty())
    {
        std::string error;
        if (perf::detail::writeCsv(records, csv, &error))
        {
            std::cout << "[ PERFSTAT ] wrote " << records.size() << " rows to " << csv << "\n";
        }
        else
        {
            std::cerr << "error: " << error << "\n";
            if (rc == 0)
                rc = 1;
        }
    }
    return rc;
}

}  // namespace detail
}  // namespace cvtest
