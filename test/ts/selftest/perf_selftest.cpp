// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Perf tests written the way OpenCV's are, exercising every perf macro.
#include <opencv2/imgproc.hpp>
#include <opencv2/ts.hpp>

#include <chrono>
#include <thread>

namespace opencv_test { namespace {

void sleepMs(int ms)
{
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

typedef perf::TestBaseWithParam<std::tuple<cv::Size, MatType>> Size_MatType;

PERF_TEST_P(Size_MatType, blur3x3,
            testing::Combine(testing::Values(cv::Size(320, 240), cv::Size(1280, 720)),
                             testing::Values(MatType(CV_8UC1), MatType(CV_32FC1))))
{
    const cv::Size sz = get<0>(GetParam());
    const int type = get<1>(GetParam());
    cv::Mat src(sz, type, cv::Scalar::all(0)), dst(sz, type);
    declare.in(src, WARMUP_RNG).out(dst);
    double lo, hi;
    cv::minMaxLoc(src, &lo, &hi);
    EXPECT_LT(lo, hi) << "WARMUP_RNG should have filled src";

    TEST_CYCLE() cv::blur(src, dst, cv::Size(3, 3));

    SANITY_CHECK(dst, 1e-6, ERROR_RELATIVE);
}

// Exact sample count, whatever --perf_min_samples / --perf_time_limit say.
PERF_TEST(TsSelftest, cycleN)
{
    int runs = 0;
    TEST_CYCLE_N(4)
    {
        ++runs;
        sleepMs(1);
    }
    EXPECT_EQ(4 + cvtest::options().perfWarmup, runs);
    EXPECT_EQ(4u, perfSamplesMs().size());
    SANITY_CHECK_NOTHING();
}

// A 50 ms budget with 10 ms iterations: min samples still win if larger.
PERF_TEST(TsSelftest, timeBudget)
{
    declare.time(0.05);
    TEST_CYCLE() sleepMs(10);
    const size_t expected = std::max<size_t>(cvtest::options().perfMinSamples, 5);
    EXPECT_GE(perfSamplesMs().size(), expected - 1);  // sleep overshoot may cost one sample
    EXPECT_LE(perfSamplesMs().size(), expected);
    SANITY_CHECK_NOTHING();
}

// Setup inside the loop, excluded from the samples by pausing the timer.
PERF_TEST(TsSelftest, sampleWithUntimedSetup)
{
    declare.iterations(3);
    PERF_SAMPLE_BEGIN()
    stopTimer();
    sleepMs(20);  // untimed
    startTimer();
    sleepMs(1);
    PERF_SAMPLE_END()
    for (double ms : perfSamplesMs())
        EXPECT_LT(ms, 15.0);
    SANITY_CHECK_NOTHING();
}

// declare.in with several arrays and WARMUP_NONE / WARMUP_WRITE.
PERF_TEST(TsSelftest, declareWarmupKinds)
{
    cv::Mat a(8, 8, CV_32F, cv::Scalar(5)), b(8, 8, CV_16U, cv::Scalar(5)), c(8, 8, CV_8U, cv::Scalar(5));
    std::vector<float> v(16, 5.f);
    declare.in(a, b, WARMUP_NONE).out(c, v, WARMUP_WRITE).iterations(2);
    EXPECT_EQ(5.0, cv::sum(a)[0] / 64);
    EXPECT_EQ(5.0, cv::sum(b)[0] / 64);
    EXPECT_EQ(0, cv::countNonZero(c));
    EXPECT_EQ(std::vector<float>(16, 0.f), v);
    double scalar = 0;
    TEST_CYCLE() scalar = cv::sum(a)[0];
    SANITY_CHECK(scalar);
}

class CustomFixture : public perf::TestBase
{
protected:
    void SetUp() override { input = cv::Mat(64, 64, CV_32F, cv::Scalar(1)); }
    cv::Mat input;
};

PERF_TEST_F(CustomFixture, usesFixtureMembers)
{
    cv::Mat out;
    TEST_CYCLE_N(3) cv::GaussianBlur(input, out, cv::Size(5, 5), 0);
    EXPECT_EQ(input.size(), out.size());
    SANITY_CHECK(out);
}

// A second test on the same fixture: gtest must see one fixture type per suite.
PERF_TEST_F(CustomFixture, secondTestSameFixture)
{
    double total = 0;
    TEST_CYCLE_N(2) total = cv::sum(input)[0];
    EXPECT_EQ(64.0 * 64.0, total);
    SANITY_CHECK(total);
}

}  // namespace
}  // namespace opencv_test
