// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Our command-line flags: parsed, validated and removed before gtest sees argv.
#include <opencv2/ts.hpp>

#include <sstream>

#include "selftest_common.hpp"

namespace opencv_test { namespace {

using cvtest::Options;

// argv as main() gets it: mutable strings and a terminating null.
struct Argv
{
    explicit Argv(std::vector<std::string> args) : storage(std::move(args))
    {
        for (std::string& s : storage)
            ptrs.push_back(&s[0]);
        ptrs.push_back(nullptr);
        argc = static_cast<int>(storage.size());
    }
    std::vector<std::string> remaining() const
    {
        return std::vector<std::string>(ptrs.begin(), ptrs.begin() + argc);
    }
    std::vector<std::string> storage;
    std::vector<char*> ptrs;
    int argc;
};

TEST(Options, parsesAndRemovesOurFlagsKeepingOthers)
{
    Argv a({"prog", "--perf_min_samples=3", "--gtest_filter=X.*", "--perf_time_limit=0.25", "--perf_warmup=0",
            "--perf_threads=2", "--perf_max_samples=7", "--perf_write_csv=/tmp/o.csv", "--test_seed=0x10",
            "pos"});
    Options o;
    std::string err;
    ASSERT_TRUE(cvtest::detail::parseFlags(&a.argc, a.ptrs.data(), &o, &err)) << err;
    EXPECT_EQ(std::vector<std::string>({"prog", "--gtest_filter=X.*", "pos"}), a.remaining());
    EXPECT_EQ(nullptr, a.ptrs[a.argc]);
    EXPECT_EQ(3, o.perfMinSamples);
    EXPECT_EQ(7, o.perfMaxSamples);
    EXPECT_EQ(0.25, o.perfTimeLimit);
    EXPECT_EQ(0, o.perfWarmup);
    EXPECT_EQ(2, o.perfThreads);
    EXPECT_EQ("/tmp/o.csv", o.perfCsvPath);
    EXPECT_EQ(16u, o.testSeed);
    EXPECT_FALSE(o.helpRequested);
}

TEST(Options, defaultsMatchOpenCV)
{
    const Options o;
    EXPECT_EQ(10, o.perfMinSamples);
    EXPECT_EQ(3.0, o.perfTimeLimit);
    EXPECT_EQ(1, o.perfWarmup);
    EXPECT_EQ(-1, o.perfThreads);
}

TEST(Options, rejectsBadValuesAndUnknownFlags)
{
    const char* bad[][2] = {{"--perf_min_samples=abc", "bad value for --perf_min_samples: 'abc'"},
                            {"--perf_min_samples=0", "bad value for --perf_min_samples: '0'"},
                            {"--perf_min_samples", "expected --perf_min_samples=VALUE"},
                            {"--perf_time_limit=-1", "bad value for --perf_time_limit"},
                            {"--perf_warmup=2x", "bad value for --perf_warmup"},
                            {"--perf_write_csv=", "bad value for --perf_write_csv"},
                            {"--perf_min_sample=3", "unknown flag --perf_min_sample"}};
    for (const auto& c : bad)
    {
        SCOPED_TRACE(c[0]);
        Argv a({"prog", c[0]});
        Options o;
        std::string err;
        EXPECT_FALSE(cvtest::detail::parseFlags(&a.argc, a.ptrs.data(), &o, &err));
        EXPECT_NE(std::string::npos, err.find(c[1])) << err;
    }
}

TEST(Options, helpIsNoticedButLeftForGoogleTest)
{
    Argv a({"prog", "--help"});
    Options o;
    std::string err;
    ASSERT_TRUE(cvtest::detail::parseFlags(&a.argc, a.ptrs.data(), &o, &err));
    EXPECT_TRUE(o.helpRequested);
    EXPECT_EQ(std::vector<std::string>({"prog", "--help"}), a.remaining());
    std::ostringstream help;
    cvtest::detail::printFlagsHelp(help);
    for (const char* flag :
         {"--perf_min_samples=N", "--perf_time_limit=S", "--perf_warmup=N", "--perf_threads=N",
          "--perf_write_csv=PATH", "OPENCV_PERF_MIN_SAMPLES", "OPENCV_TEST_DATA_PATH"})
        EXPECT_NE(std::string::npos, help.str().find(flag)) << flag;
}

TEST(Options, environmentSetsMinSamplesAndFlagsOverrideIt)
{
    Options o;
    std::string err;
    {
        tsselftest::ScopedEnv env("OPENCV_PERF_MIN_SAMPLES", "4");
        ASSERT_TRUE(cvtest::detail::applyEnvironment(&o, &err)) << err;
    }
    EXPECT_EQ(4, o.perfMinSamples);
    Argv a({"prog", "--perf_min_samples=6"});
    ASSERT_TRUE(cvtest::detail::parseFlags(&a.argc, a.ptrs.data(), &o, &err));
    EXPECT_EQ(6, o.perfMinSamples);

    tsselftest::ScopedEnv bad("OPENCV_PERF_MIN_SAMPLES", "many");
    EXPECT_FALSE(cvtest::detail::applyEnvironment(&o, &err));
    EXPECT_NE(std::string::npos, err.find("OPENCV_PERF_MIN_SAMPLES")) << err;
}

}  // namespace
}  // namespace opencv_test
