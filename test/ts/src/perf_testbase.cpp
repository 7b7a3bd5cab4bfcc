// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// perf::TestBase: wires the Sampler to GoogleTest and the options.
#include <cmath>
#include <cstdio>
#include <exception>

#include "opencv2/ts/perf_report.hpp"
#include "opencv2/ts/perf_stats.hpp"
#include "opencv2/ts/ts_options.hpp"
#include "opencv2/ts/ts_perf.hpp"

namespace perf {
namespace {

detail::LoopLimits limitsFromOptions(const cvtest::Options& o)
{
    detail::LoopLimits l;
    l.minSamples = o.perfMinSamples;
    l.maxSamples = o.perfMaxSamples;
    l.timeLimit = o.perfTimeLimit;
    l.warmup = o.perfWarmup;
    return l;
}

// Value ranges for WARMUP_RNG: integers over (most of) their range, floats in [-1, 1).
void rangeForDepth(int depth, double* lo, double* hi)
{
    switch (depth)
    {
    case CV_8U:
        *lo = 0;
        *hi = 256;
        break;
    case CV_8S:
        *lo = -128;
        *hi = 128;
        break;
    case CV_16U:
        *lo = 0;
        *hi = 65536;
        break;
    case CV_16S:
        *lo = -32768;
        *hi = 32768;
        break;
    case CV_32S:
        *lo = -(1 << 30);
        *hi = 1 << 30;
        break;
    default:
        *lo = -1;
        *hi = 1;
        break;
    }
}

}  // namespace

// --- Declare ---------------------------------------------------------------------

Declare& Declare::iterations(int n)
{
    owner_.sampler_.limits().exactIterations = n < 0 ? 0 : n;
    return *this;
}

Declare& Declare::time(double seconds)
{
    owner_.sampler_.limits().timeLimit = seconds;
    return *this;
}

void Declare::warmup(const cv::_InputOutputArray& a, WarmUpType type)
{
    if (a.empty())
        return;
    switch (type)
    {
    case WARMUP_WRITE: a.setTo(cv::Scalar::all(0)); break;
    case WARMUP_RNG: {
        double lo, hi;
        rangeForDepth(a.depth(), &lo, &hi);
        if (a.depth() == CV_16F)
        {  // RNG::fill has no half-float path
            cv::Mat tmp(a.dims(), a.getMat().size.p, CV_MAKETYPE(CV_32F, a.channels()));
            owner_.rng().fill(tmp, cv::RNG::UNIFORM, lo, hi);
            tmp.convertTo(a, CV_16F);
        }
        else
        {
            owner_.rng().fill(a, cv::RNG::UNIFORM, lo, hi);
        }
        break;
    }
    case WARMUP_READ:
    case WARMUP_NONE: break;
    }
}

// --- TestBase --------------------------------------------------------------------

TestBase::TestBase()
    : declare(*this), sampler_(limitsFromOptions(cvtest::options())), rng_(cvtest::options().testSeed)
{}

bool TestBase::next()
{
    // Stop sampling as soon as the body failed: more iterations only repeat the failure.
    if (HasFailure())
    {
        sampler_.finish();
        return false;
    }
    return sampler_.next(detail::Sampler::Clock::now());
}

bool TestBase::startTimer()
{
    if (!sampler_.start(detail::Sampler::Clock::now()))
        ADD_FAILURE() << "startTimer() called while the timer is already running";
    return true;
}

void TestBase::stopTimer()
{
    if (!sampler_.stop(detail::Sampler::Clock::now()))
        ADD_FAILURE() << "stopTimer() called without a matching startTimer()";
}

void TestBase::RunPerfTestBody()
{
    // Catch here rather than let gtest do it, so a throwing test still gets reported.
    try
    {
        PerfTestBody();
    }
    catch (const std::exception& e)
    {
        ADD_FAILURE() << "PerfTestBody() threw: " << e.what();
    }
    catch (...)
    {
        ADD_FAILURE() << "PerfTestBody() threw a non-std exception";
    }
    sampler_.finish();
    report();
}

void TestBase::report()
{
    if (IsSkipped())
        return;
    const SampleStats stats = computeStats(sampler_.samplesMs());
    if (stats.samples == 0 && !HasFailure())
        ADD_FAILURE() << "perf test took no samples: is the measured code inside TEST_CYCLE()?";

    std::printf("[ PERFSTAT ]    %s\n", formatPerfStat(stats).c_str());
    std::fflush(stdout);

    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    detail::PerfRecord rec;
    rec.name = std::string(info->test_suite_name()) + "." + info->name();
    rec.params = info->value_param() ? info->value_param() : "";
    rec.stats = stats;
    rec.failed = HasFailure();
    detail::perfRecords().push_back(rec);

    // Also lands in --gtest_output=xml/json reports.
    RecordProperty("perf_samples", static_cast<int>(stats.samples));
    RecordProperty("perf_median_ms", cv::format("%.9g", stats.median));
    RecordProperty("perf_mean_ms", cv::format("%.9g", stats.mean));
    RecordProperty("perf_min_ms", cv::format("%.9g", stats.min));
}

// --- SANITY_CHECK ------------------------------------------------------------------

namespace detail {

void checkFiniteScalar(const char* name, double value)
{
    if (!std::isfinite(value))
        ADD_FAILURE() << "SANITY_CHECK(" << name << "): value is " << value;
}

void checkFiniteArray(const char* name, cv::InputArray value)
{
    std::vector<cv::Mat> mats;
    if (value.kind() == cv::_InputArray::STD_VECTOR_MAT || value.kind() == cv::_InputArray::STD_VECTOR_UMAT ||
        value.kind() == cv::_InputArray::STD_ARRAY_MAT)
    {
        value.getMatVector(mats);
    }
    else
    {
        mats.push_back(value.getMat());
    }
    for (size_t i = 0; i < mats.size(); ++i)
    {
        const int depth = mats[i].depth();
        if (mats[i].empty() || (depth != CV_32F && depth != CV_64F && depth != CV_16F))
            continue;
        cv::Mat m = mats[i];
        if (depth == CV_16F)
            mats[i].convertTo(m, CV_32F);
        cv::Point where;
        if (!cv::checkRange(m, true, &where))
            ADD_FAILURE() << "SANITY_CHECK(" << name << "): non-finite value"
                          << (mats.size() > 1 ? cv::format(" in element %zu", i) : std::string())
                          << (m.dims <= 2 ? cv::format(" at (x=%d, y=%d)", where.x, where.y) : std::string());
    }
}

}  // namespace detail
}  // namespace perf
