// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// EXPECT_CV_ERROR (test_ts_compat.hpp), the tests' error-path assertion.
#include "test_precomp.hpp"

// EXPECT_NONFATAL_FAILURE comes from gtest-spi.h, which OpenCV's ts (its own copy of GoogleTest)
// does not export: the self-test builds with the shim (test/ts/) only.
#ifdef TSTDEPTH_TS_SHIM
#include <gtest/gtest-spi.h>

namespace opencv_test { namespace {

void throwBadArg()
{
    CV_Error(cv::Error::StsBadArg, "image must be 8-bit BGR");
}
void doNothing() {}

TEST(CvError, passesOnTheExpectedMessage)
{
    EXPECT_CV_ERROR(throwBadArg(), "must be 8-bit");
}

TEST(CvError, failsWhenNothingIsThrown)
{
    EXPECT_NONFATAL_FAILURE(EXPECT_CV_ERROR(doNothing(), "anything"), "no cv::Exception from: doNothing()");
}

TEST(CvError, failsOnAnotherMessage)
{
    EXPECT_NONFATAL_FAILURE(EXPECT_CV_ERROR(throwBadArg(), "16-bit"), "image must be 8-bit BGR");
}

}  // namespace
}  // namespace opencv_test
#endif  // TSTDEPTH_TS_SHIM
