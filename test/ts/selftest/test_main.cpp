// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Self-test main: also exercises CV_TEST_MAIN's extra init statement.
#include <opencv2/ts.hpp>

#include <cstdlib>
#include <random>
#include <unistd.h>

#include "selftest_common.hpp"

namespace tsselftest {

bool initStatementRan = false;
void markInitRan()
{
    initStatementRan = true;
}

TempDir::TempDir()
{
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("tstdepth_ts_selftest_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
}

TempDir::~TempDir()
{
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

ScopedEnv::ScopedEnv(const char* name, const std::string& value) : name_(name)
{
    const char* old = std::getenv(name);
    hadOld_ = old != nullptr;
    if (old)
        old_ = old;
    ::setenv(name, value.c_str(), 1);
}

ScopedEnv::~ScopedEnv()
{
    if (hadOld_)
        ::setenv(name_.c_str(), old_.c_str(), 1);
    else
        ::unsetenv(name_.c_str());
}

}  // namespace tsselftest

CV_TEST_MAIN("tsselftest", tsselftest::markInitRan())
