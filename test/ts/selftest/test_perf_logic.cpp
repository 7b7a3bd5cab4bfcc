// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The perf machinery without real timing: sampling policy with a fake clock,
// statistics, and the summary/CSV formatting.
#include <opencv2/ts.hpp>
#include <opencv2/ts/perf_report.hpp>

#include <sstream>

namespace opencv_test { namespace {

using perf::detail::LoopLimits;
using perf::detail::Sampler;

LoopLimits limits(int minSamples, int maxSamples, double timeLimit, int warmup, int exact = -1)
{
    LoopLimits l;
    l.minSamples = minSamples;
    l.maxSamples = maxSamples;
    l.timeLimit = timeLimit;
    l.warmup = warmup;
    l.exactIterations = exact;
    return l;
}

// Drives a Sampler like TEST_CYCLE does, each iteration taking `iterMs` of fake
// time; returns the number of body executions (warm-up included).
int runLoop(Sampler& s, double iterMs, int safety = 10000)
{
    Sampler::Clock::time_point t{};
    const auto step = std::chrono::duration_cast<Sampler::Clock::duration>(
        std::chrono::duration<double, std::milli>(iterMs));
    int runs = 0;
    for (; s.next(t) && s.start(t); s.stop(t))
    {
        t += step;
        if (++runs > safety)
            break;
    }
    s.finish();
    return runs;
}

TEST(PerfPolicy, wantAnotherSample)
{
    const LoopLimits l = limits(10, 100, 3.0, 1);
    EXPECT_TRUE(perf::detail::wantAnotherSample(0, 100.0, l));  // below min: always
    EXPECT_TRUE(perf::detail::wantAnotherSample(9, 100.0, l));
    EXPECT_FALSE(perf::detail::wantAnotherSample(10, 3.0, l));  // min reached and budget spent
    EXPECT_TRUE(perf::detail::wantAnotherSample(10, 2.9, l));  // budget left
    EXPECT_FALSE(perf::detail::wantAnotherSample(100, 0.0, l));  // cap
    EXPECT_TRUE(perf::detail::wantAnotherSample(30, 0.0, limits(50, 20, 1, 0)));  // min beats a smaller cap
    EXPECT_FALSE(perf::detail::wantAnotherSample(3, 0.0, limits(10, 100, 3, 0, 3)));  // exact count
    EXPECT_TRUE(perf::detail::wantAnotherSample(2, 99.0, limits(10, 100, 3, 0, 3)));
}

TEST(PerfSampler, slowBodyStopsAtMinSamplesPlusWarmup)
{
    Sampler s(limits(10, 100, 3.0, 1));
    EXPECT_EQ(11, runLoop(s, 1000.0));  // 1 s per iteration: budget long gone, min wins
    EXPECT_EQ(10u, s.samplesMs().size());
    EXPECT_NEAR(1000.0, s.samplesMs()[0], 1e-6);
}

TEST(PerfSampler, budgetEndsSamplingOnceMinIsReached)
{
    Sampler s(limits(5, 1000, 1.0, 2));
    runLoop(s, 100.0);  // 100 ms per iteration, 1 s budget after warm-up
    EXPECT_EQ(10u, s.samplesMs().size());
}

TEST(PerfSampler, fastBodyStopsAtMaxSamples)
{
    Sampler s(limits(10, 100, 3.0, 1));
    runLoop(s, 0.01);
    EXPECT_EQ(100u, s.samplesMs().size());
}

TEST(PerfSampler, exactIterationsIgnoreMinAndBudget)
{
    Sampler s(limits(10, 100, 0.0, 1, 4));
    EXPECT_EQ(5, runLoop(s, 5000.0));
    EXPECT_EQ(4u, s.samplesMs().size());
    Sampler none(limits(10, 100, 3, 1, 0));
    EXPECT_EQ(0, runLoop(none, 1.0));
}

TEST(PerfSampler, pausedTimeIsExcludedFromTheSample)
{
    Sampler s(limits(3, 3, 3.0, 0));
    Sampler::Clock::time_point t{};
    using ms = std::chrono::milliseconds;
    for (; s.next(t) && s.start(t); s.stop(t))
    {
        t += ms(2);  // timed
        s.stop(t);
        t += ms(50);  // untimed setup
        s.start(t);
        t += ms(3);  // timed
    }
    ASSERT_EQ(3u, s.samplesMs().size());
    for (double v : s.samplesMs())
        EXPECT_NEAR(5.0, v, 1e-6);
}

TEST(PerfSampler, startStopOutsideALoopMakesOneSampleEach)
{
    Sampler s(limits(10, 100, 3.0, 1));
    Sampler::Clock::time_point t{};
    for (int i = 1; i <= 3; ++i)
    {
        EXPECT_TRUE(s.start(t));
        EXPECT_FALSE(s.start(t));  // already running
        t += std::chrono::milliseconds(i);
        EXPECT_TRUE(s.stop(t));
        EXPECT_FALSE(s.stop(t));  // not running
    }
    s.finish();
    EXPECT_EQ(std::vector<double>({1.0, 2.0, 3.0}), s.samplesMs());
}

TEST(PerfSampler, leavingTheLoopMidIterationDropsThatSample)
{
    Sampler s(limits(10, 100, 3.0, 0));
    Sampler::Clock::time_point t{};
    int runs = 0;
    for (; s.next(t) && s.start(t); s.stop(t))
    {
        t += std::chrono::milliseconds(1);
        if (++runs == 3)
            break;
    }
    s.finish();
    EXPECT_EQ(2u, s.samplesMs().size());
}

TEST(PerfStats, computesMedianMeanMinMaxStddev)
{
    perf::SampleStats s = perf::computeStats({4, 1, 3, 2});
    EXPECT_EQ(4u, s.samples);
    EXPECT_DOUBLE_EQ(2.5, s.median);
    EXPECT_DOUBLE_EQ(2.5, s.mean);
    EXPECT_DOUBLE_EQ(1, s.min);
    EXPECT_DOUBLE_EQ(4, s.max);
    EXPECT_DOUBLE_EQ(std::sqrt(1.25), s.stddev);
    EXPECT_DOUBLE_EQ(3, perf::computeStats({5, 3, 1}).median);
    EXPECT_EQ(0u, perf::computeStats({}).samples);
}

TEST(PerfStats, timesKeepFourSignificantDigits)
{
    EXPECT_EQ("12.34", perf::formatMs(12.344));
    EXPECT_EQ("0.03947", perf::formatMs(0.039471));
    EXPECT_EQ("0.000080", perf::formatMs(8e-5));
    EXPECT_EQ("1094", perf::formatMs(1094.4));
    EXPECT_EQ("123457", perf::formatMs(123456.7));
    EXPECT_EQ("0", perf::formatMs(0));
}

TEST(PerfStats, perfStatLine)
{
    perf::SampleStats s;
    s.samples = 10;
    s.mean = 12.34;
    s.median = 12.1;
    s.min = 11.9;
    s.stddev = 0.4;
    EXPECT_EQ("(samples=10   mean=12.34   median=12.10   min=11.90   stddev=0.4000 (3.2%))",
              perf::formatPerfStat(s));
}

std::vector<perf::detail::PerfRecord> someRecords()
{
    perf::detail::PerfRecord a;
    a.name = "Size_MatType_blur.blur/0";
    a.params = "(640x480, CV_8UC1)";
    a.stats = perf::computeStats({1, 2, 3});
    perf::detail::PerfRecord b;
    b.name = "Quote.\"odd\"";
    b.stats = perf::computeStats({0.5});
    b.failed = true;
    return {a, b};
}

TEST(PerfReport, csvQuotesFieldsThatNeedIt)
{
    EXPECT_EQ("name,params,samples,median_ms,mean_ms,min_ms,max_ms,stddev_ms,failed\n"
              "Size_MatType_blur.blur/0,\"(640x480, CV_8UC1)\",3,2,2,1,3,0.816496581,0\n"
              "\"Quote.\"\"odd\"\"\",,1,0.5,0.5,0.5,0.5,0,1\n",
              perf::detail::formatCsv(someRecords()));
}

TEST(PerfReport, summaryTableHasOneAlignedRowPerTest)
{
    std::ostringstream os;
    perf::detail::printSummaryTable(someRecords(), os);
    const std::string t = os.str();
    EXPECT_NE(std::string::npos, t.find("Summary of 2 perf test(s)")) << t;
    EXPECT_NE(std::string::npos,
              t.find("Name                      Params              Samples  Median ms  Mean ms  Min ms"))
        << t;
    EXPECT_NE(std::string::npos,
              t.find("Size_MatType_blur.blur/0  (640x480, CV_8UC1)        3      2.000    2.000   1.000"))
        << t;
    EXPECT_NE(std::string::npos, t.find("Quote.\"odd\" (FAILED)")) << t;
}

TEST(PerfReport, csvWriteFailureIsReported)
{
    std::string err;
    EXPECT_FALSE(perf::detail::writeCsv(someRecords(), "/nonexistent/dir/x.csv", &err));
    EXPECT_NE(std::string::npos, err.find("/nonexistent/dir/x.csv")) << err;
}

}  // namespace
}  // namespace opencv_test
