// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Matrix comparison assertions and random fill helpers.
#ifndef TSTDEPTH_OPENCV2_TS_TS_MAT_HPP
#define TSTDEPTH_OPENCV2_TS_TS_MAT_HPP

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace cvtest {

// Predicate-formatter behind EXPECT_MAT_NEAR: passes when a and b have the same
// type and shape (dims, sizes, channels) and max |a - b| <= eps over every
// element and channel. NaN equals NaN at the same position; NaN against a
// number counts as an infinite difference. Two empty arrays are equal. On
// failure the message names the worst element's index and both values.
::testing::AssertionResult assertMatNear(const char* aExpr, const char* bExpr, const char* epsExpr,
                                         cv::InputArray a, cv::InputArray b, double eps);

// Fills `m` (already allocated) with uniform values in [lo, hi) per channel.
inline void randUni(cv::RNG& rng, cv::Mat& m, const cv::Scalar& lo, const cv::Scalar& hi)
{
    rng.fill(m, cv::RNG::UNIFORM, lo, hi);
}

}  // namespace cvtest

#define EXPECT_MAT_NEAR(a, b, eps) EXPECT_PRED_FORMAT3(::cvtest::assertMatNear, a, b, eps)
#define ASSERT_MAT_NEAR(a, b, eps) ASSERT_PRED_FORMAT3(::cvtest::assertMatNear, a, b, eps)

#endif  // TSTDEPTH_OPENCV2_TS_TS_MAT_HPP
