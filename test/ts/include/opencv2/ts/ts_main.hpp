// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// main() for test and perf executables: CV_TEST_MAIN and CV_PERF_TEST_MAIN.
//
// As in OpenCV, extra arguments are statements run before the tests start
// (after flags are parsed), e.g. CV_TEST_MAIN("depth", registerLayers()).
#ifndef TSTDEPTH_OPENCV2_TS_TS_MAIN_HPP
#define TSTDEPTH_OPENCV2_TS_TS_MAIN_HPP

#include "opencv2/ts/ts_options.hpp"

namespace cvtest { namespace detail {

enum class MainKind
{
    Test,
    Perf
};

// Parses flags, initialises GoogleTest and the process (threads, RNG seed
// per test, banner). `name` is the data sub-directory (tests) or the module
// name (perf). Returns -1 to go on running, else the exit code for main().
int initMain(int* argc, char** argv, MainKind kind, const char* name);

// RUN_ALL_TESTS(), then the perf summary table and CSV if there is any perf
// result or --perf_write_csv was given.
int runMain();

}  // namespace detail
}  // namespace cvtest

#define TSTDEPTH_TS_MAIN_BODY_(kind, name, ...)                                                              \
    {                                                                                                        \
        using namespace cvtest;                                                                              \
        const int tstdepthInitRc = ::cvtest::detail::initMain(&argc, argv, kind, name);                      \
        if (tstdepthInitRc >= 0)                                                                             \
            return tstdepthInitRc;                                                                           \
        __VA_ARGS__;                                                                                         \
        return ::cvtest::detail::runMain();                                                                  \
    }

// resourcesubdir: a string, the sub-directory of the data roots searched first.
#define CV_TEST_MAIN(resourcesubdir, ...)                                                                    \
    int main(int argc, char** argv)                                                                          \
        TSTDEPTH_TS_MAIN_BODY_(::cvtest::detail::MainKind::Test, resourcesubdir, __VA_ARGS__)

// modulename: an identifier, as in OpenCV (CV_PERF_TEST_MAIN(imgproc)).
#define CV_PERF_TEST_MAIN(modulename, ...)                                                                   \
    int main(int argc, char** argv)                                                                          \
        TSTDEPTH_TS_MAIN_BODY_(::cvtest::detail::MainKind::Perf, #modulename, __VA_ARGS__)

#endif  // TSTDEPTH_OPENCV2_TS_TS_MAIN_HPP
