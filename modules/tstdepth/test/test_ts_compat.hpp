// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What the module's tests and perf tests use beyond what both test frameworks they build with
// have (OpenCV's ts in-tree, test/ts/ standalone): EXPECT_CV_ERROR, and GTEST_SKIP() where
// OpenCV's bundled GoogleTest predates it.
#ifndef OPENCV_TSTDEPTH_TEST_TS_COMPAT_HPP
#define OPENCV_TSTDEPTH_TEST_TS_COMPAT_HPP

#include "opencv2/ts.hpp"  // GoogleTest: OpenCV's bundled copy, or the shim's system one
#include <opencv2/core.hpp>

#include <sstream>
#include <string>

// Passes when `statement` throws a cv::Exception whose message (cv::Exception::msg: the text plus
// OpenCV's file / function decoration) contains `fragment`; fails (non-fatally) when it throws
// nothing or a message without it. Other exception types propagate, as in EXPECT_THROW's callers.
#define EXPECT_CV_ERROR(statement, fragment)                                                                 \
    do                                                                                                       \
    {                                                                                                        \
        try                                                                                                  \
        {                                                                                                    \
            statement;                                                                                       \
            ADD_FAILURE() << "no cv::Exception from: " #statement;                                           \
        }                                                                                                    \
        catch (const cv::Exception& cv_error_)                                                               \
        {                                                                                                    \
            EXPECT_NE(cv_error_.msg.find(fragment), std::string::npos)                                       \
                << "message of " #statement ": " << cv_error_.msg;                                           \
        }                                                                                                    \
    } while (0)

#ifndef GTEST_SKIP
namespace tstdepth_test {
// OpenCV 4.6's own copy of GoogleTest (the in-tree build's ts) predates GTEST_SKIP(): skip the
// way OpenCV's tests do, with cvtest::SkipTestException, thrown at the end of the statement
// `GTEST_SKIP() << "why";` once the message is complete.
struct SkipWithMessage
{
    std::ostringstream message;
    template <typename T>
    SkipWithMessage& operator<<(const T& part)
    {
        message << part;
        return *this;
    }
    ~SkipWithMessage() noexcept(false) { throw cvtest::SkipTestException(message.str()); }
};
}  // namespace tstdepth_test
#define GTEST_SKIP() ::tstdepth_test::SkipWithMessage()
#endif

#endif  // OPENCV_TSTDEPTH_TEST_TS_COMPAT_HPP
