// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Perf tests in OpenCV's style: perf::TestBase, PERF_TEST_P, TEST_CYCLE, declare.
//
//   typedef perf::TestBaseWithParam<std::tuple<cv::Size, perf::MatType>> Size_MatType;
//   PERF_TEST_P(Size_MatType, blur, testing::Combine(testing::Values(cv::Size(640, 480)),
//                                                    testing::Values(CV_8UC1, CV_32FC1))) {
//     cv::Size sz = std::get<0>(GetParam()); int type = std::get<1>(GetParam());
//     cv::Mat src(sz, type), dst(sz, type);
//     declare.in(src, WARMUP_RNG).out(dst);
//     TEST_CYCLE() cv::blur(src, dst, cv::Size(3, 3));
//     SANITY_CHECK(dst);
//   }
//
// Each test prints a "[ PERFSTAT ]" line; the run ends with a table of all of
// them (and a CSV with --perf_write_csv=PATH). Results are not compared with
// stored references: SANITY_CHECK only checks that values are finite.
#ifndef TSTDEPTH_OPENCV2_TS_TS_PERF_HPP
#define TSTDEPTH_OPENCV2_TS_TS_PERF_HPP

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <type_traits>
#include <utility>
#include <vector>

#include "opencv2/ts/perf_sampler.hpp"
#include "opencv2/ts/ts_print.hpp"

namespace perf {

// What declare.in/out do to an array before timing starts.
enum WarmUpType
{
    WARMUP_READ,  // nothing (OpenCV touches memory; the first, untimed iteration does that here)
    WARMUP_WRITE,  // zero-fill
    WARMUP_RNG,  // fill with uniform random values (ints over their range, floats in [-1, 1))
    WARMUP_NONE  // nothing
};

// Accepted for source compatibility with SANITY_CHECK(x, eps, ERROR_RELATIVE).
enum ERROR_TYPE
{
    ERROR_ABSOLUTE = 0,
    ERROR_RELATIVE = 1
};

class TestBase;

// The type of TestBase::declare (OpenCV's _declareHelper). Chainable:
//   declare.in(a, b, WARMUP_RNG).out(c).time(0.5).iterations(20);
class Declare
{
public:
    // Arrays (cv::Mat, std::vector, cv::UMat, ...) optionally followed by a
    // WarmUpType; the default for in() and out() is WARMUP_READ.
    template <class... Args>
    Declare& in(Args&&... args)
    {
        applyWarmup(pickWarmup(args...), std::forward<Args>(args)...);
        return *this;
    }
    template <class... Args>
    Declare& out(Args&&... args)
    {
        applyWarmup(pickWarmup(args...), std::forward<Args>(args)...);
        return *this;
    }
    // Exactly n samples, regardless of --perf_min_samples / time budget.
    Declare& iterations(int n);
    // This test's time budget in seconds, instead of --perf_time_limit.
    Declare& time(double seconds);

private:
    friend class TestBase;
    explicit Declare(TestBase& owner) : owner_(owner) {}

    static WarmUpType pickWarmup() { return WARMUP_READ; }
    template <class First, class... Rest>
    static WarmUpType pickWarmup(const First& first, const Rest&... rest)
    {
        if constexpr (std::is_same_v<std::decay_t<First>, WarmUpType>)
        {
            return first;
        }
        else
        {
            return pickWarmup(rest...);
        }
    }
    template <class... Args>
    void applyWarmup(WarmUpType type, Args&&... args)
    {
        (applyOne(type, std::forward<Args>(args)), ...);
    }
    template <class A>
    void applyOne(WarmUpType type, A&& a)
    {
        if constexpr (!std::is_same_v<std::decay_t<A>, WarmUpType>)
            warmup(cv::_InputOutputArray(a), type);
    }
    void warmup(const cv::_InputOutputArray& a, WarmUpType type);

    TestBase& owner_;
};

// Base fixture of every perf test. Tests do not derive from it directly: the
// PERF_TEST* macros generate a subclass whose PerfTestBody() is the test body.
class TestBase : public ::testing::Test
{
public:
    TestBase();

protected:
    virtual void PerfTestBody() = 0;
    // Runs PerfTestBody(), then prints and records the statistics.
    void RunPerfTestBody();

    // The TEST_CYCLE protocol: for (; next() && startTimer(); stopTimer()) body;
    bool next();
    bool startTimer();
    void stopTimer();

    // Per-test RNG (seeded from --test_seed) used by WARMUP_RNG.
    cv::RNG& rng() { return rng_; }

    // The samples taken so far, in ms (not in OpenCV's API; lets a test check its own timing).
    const std::vector<double>& perfSamplesMs() const { return sampler_.samplesMs(); }

    Declare declare;

private:
    friend class Declare;
    void report();

    detail::Sampler sampler_;
    cv::RNG rng_;
};

template <class T>
class TestBaseWithParam : public TestBase, public ::testing::WithParamInterface<T>
{};

namespace detail {

void checkFiniteScalar(const char* name, double value);
void checkFiniteArray(const char* name, cv::InputArray value);

template <class T, class... Ignored>
void sanityCheck(const char* name, const T& value, const Ignored&...)
{
    if constexpr (std::is_arithmetic_v<T>)
    {
        checkFiniteScalar(name, static_cast<double>(value));
    }
    else
    {
        checkFiniteArray(name, cv::InputArray(value));
    }
}

}  // namespace detail
}  // namespace perf

// --- timing loops -------------------------------------------------------------
#define TEST_CYCLE() for (; next() && startTimer(); stopTimer())
#define TEST_CYCLE_N(n) for (declare.iterations(n); next() && startTimer(); stopTimer())
// A sampled block with room for untimed setup: call stopTimer(); ...; startTimer(); inside.
#define PERF_SAMPLE_BEGIN()                                                                                  \
    for (; next() && startTimer(); stopTimer())                                                              \
    {
#define PERF_SAMPLE_END() }

// --- result checks (no stored references: only "is it finite") -----------------
// Extra arguments (eps, ERROR_RELATIVE) are accepted and ignored.
#define SANITY_CHECK(array, ...) ::perf::detail::sanityCheck(#array, array, ##__VA_ARGS__)
#define SANITY_CHECK_NOTHING() ((void)0)
#define SANITY_CHECK_KEYPOINTS(array, ...) ((void)(array))
#define SANITY_CHECK_MATCHES(array, ...) ((void)(array))

// --- test definitions -----------------------------------------------------------
// Parameterized: `fixture` is a perf::TestBaseWithParam<T> typedef; tests are
// named fixture_name.name/N, as in OpenCV.
#define PERF_TEST_P(fixture, name, params)                                                                   \
    class fixture##_##name : public fixture                                                                  \
    {                                                                                                        \
    public:                                                                                                  \
        fixture##_##name() {}                                                                                \
                                                                                                             \
    protected:                                                                                               \
        void PerfTestBody() override;                                                                        \
    };                                                                                                       \
    TEST_P(fixture##_##name, name)                                                                           \
    {                                                                                                        \
        RunPerfTestBody();                                                                                   \
    }                                                                                                        \
    INSTANTIATE_TEST_SUITE_P(, fixture##_##name, params);                                                    \
    void fixture##_##name::PerfTestBody()

// Non-parameterized. As in OpenCV, `test_case_name` is only a name (the fixture
// is perf::TestBase); use PERF_TEST_F for a fixture class of your own.
//
// Each test gets its own class in its own namespace (that is where its
// PerfTestBody lives), but gtest insists that all tests of one suite share a
// fixture type id. So these register through GTEST_TEST_ (what TEST_F
// expands to) with the id of the common base instead of the generated class.
#define TSTDEPTH_PERF_PROXY_NS_(test_case_name, test_name) test_case_name##_##test_name##_perf_proxy
#define PERF_TEST(test_case_name, test_name)                                                                 \
    namespace TSTDEPTH_PERF_PROXY_NS_(test_case_name, test_name)                                             \
    {                                                                                                        \
        class test_case_name : public ::perf::TestBase                                                       \
        {                                                                                                    \
        public:                                                                                              \
            test_case_name() {}                                                                              \
                                                                                                             \
        protected:                                                                                           \
            void PerfTestBody() override;                                                                    \
        };                                                                                                   \
        GTEST_TEST_(test_case_name, test_name, test_case_name,                                               \
                    ::testing::internal::GetTypeId<::perf::TestBase>())                                      \
        {                                                                                                    \
            RunPerfTestBody();                                                                               \
        }                                                                                                    \
    }                                                                                                        \
    void TSTDEPTH_PERF_PROXY_NS_(test_case_name, test_name)::test_case_name::PerfTestBody()

// Non-parameterized with a fixture class of your own, derived from perf::TestBase.
// The alias lets the generated class reuse the fixture's name as the suite name.
#define PERF_TEST_F(fixture, testname)                                                                       \
    namespace TSTDEPTH_PERF_PROXY_NS_(fixture, testname)                                                     \
    {                                                                                                        \
        using tstdepth_perf_fixture_base = fixture;                                                          \
        class fixture : public tstdepth_perf_fixture_base                                                    \
        {                                                                                                    \
        public:                                                                                              \
            fixture() {}                                                                                     \
                                                                                                             \
        protected:                                                                                           \
            void PerfTestBody() override;                                                                    \
        };                                                                                                   \
        GTEST_TEST_(fixture, testname, fixture,                                                              \
                    ::testing::internal::GetTypeId<tstdepth_perf_fixture_base>())                            \
        {                                                                                                    \
            RunPerfTestBody();                                                                               \
        }                                                                                                    \
    }                                                                                                        \
    void TSTDEPTH_PERF_PROXY_NS_(fixture, testname)::fixture::PerfTestBody()

#endif  // TSTDEPTH_OPENCV2_TS_TS_PERF_HPP
