// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Shared bits of the tstdepth_ts self-test.
#ifndef TSTDEPTH_TS_SELFTEST_COMMON_HPP
#define TSTDEPTH_TS_SELFTEST_COMMON_HPP

#include <filesystem>
#include <string>

namespace tsselftest {

// Set by the init statement passed to CV_TEST_MAIN, to prove it ran.
extern bool initStatementRan;
void markInitRan();

// A fresh directory under the system temp dir, removed with the object.
class TempDir
{
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::string file(const std::string& name) const { return (path_ / name).string(); }

private:
    std::filesystem::path path_;
};

// Sets an environment variable for the lifetime of the object, then restores it.
class ScopedEnv
{
public:
    ScopedEnv(const char* name, const std::string& value);
    ~ScopedEnv();
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
    std::string name_, old_;
    bool hadOld_;
};

}  // namespace tsselftest

#endif
