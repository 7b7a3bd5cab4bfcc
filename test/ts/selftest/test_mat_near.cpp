// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// EXPECT_MAT_NEAR / cvtest::assertMatNear.
#include <opencv2/ts.hpp>

#include <gtest/gtest-spi.h>

#include <limits>

namespace opencv_test { namespace {

std::string failureMessage(const cv::Mat& a, const cv::Mat& b, double eps)
{
    const ::testing::AssertionResult r = assertMatNear("a", "b", "eps", a, b, eps);
    EXPECT_FALSE(r);
    return r.message();
}

TEST(MatNear, passesWithinEps)
{
    cv::Mat a(3, 4, CV_32F), b;
    cv::randu(a, -1, 1);
    b = a + 1e-4;
    EXPECT_MAT_NEAR(a, b, 1e-3);
    ASSERT_MAT_NEAR(a, a, 0);
}

TEST(MatNear, twoEmptyMatsAreEqual)
{
    EXPECT_MAT_NEAR(cv::Mat(), cv::Mat(), 0);
}

TEST(MatNear, comparesNDimensionalAndMultiChannel)
{
    const int sz[] = {2, 3, 4, 5};
    cv::Mat a(4, sz, CV_64F), b;
    cv::randu(a, 0, 10);
    b = a.clone();
    EXPECT_MAT_NEAR(a, b, 0);
    cv::Mat c(2, 3, CV_8UC3, cv::Scalar(1, 2, 3));
    EXPECT_MAT_NEAR(c, c.clone(), 0);
}

TEST(MatNear, typeMismatchFails)
{
    const std::string msg = failureMessage(cv::Mat::zeros(2, 2, CV_32F), cv::Mat::zeros(2, 2, CV_64F), 1);
    EXPECT_NE(std::string::npos, msg.find("CV_32FC1 [2 x 2]")) << msg;
    EXPECT_NE(std::string::npos, msg.find("CV_64FC1 [2 x 2]")) << msg;
}

TEST(MatNear, shapeMismatchFails)
{
    const int sz[] = {2, 2, 1};
    const std::string msg = failureMessage(cv::Mat::zeros(2, 2, CV_32F), cv::Mat::zeros(3, sz, CV_32F), 1);
    EXPECT_NE(std::string::npos, msg.find("[2 x 2 x 1]")) << msg;
    EXPECT_FALSE(assertMatNear("a", "b", "e", cv::Mat(), cv::Mat::zeros(1, 1, CV_8U), 0));
}

TEST(MatNear, reportsWorstElementIn2D)
{
    cv::Mat a = cv::Mat::zeros(3, 4, CV_32F), b = a.clone();
    b.at<float>(0, 0) = 0.01f;
    b.at<float>(1, 2) = -0.5f;
    const std::string msg = failureMessage(a, b, 0.001);
    EXPECT_NE(std::string::npos, msg.find("max |a - b| = 0.5 > eps = 0.001")) << msg;
    EXPECT_NE(std::string::npos, msg.find("worst at (row 1, col 2): a = 0, b = -0.5")) << msg;
    EXPECT_NE(std::string::npos, msg.find("2 of 12 values exceed eps")) << msg;
}

TEST(MatNear, reportsWorstElementInNDWithChannel)
{
    const int sz[] = {2, 3, 4};
    cv::Mat a(3, sz, CV_32SC2, cv::Scalar::all(7)), b = a.clone();
    b.ptr<int>(1, 2, 3)[1] = 10;
    const std::string msg = failureMessage(a, b, 0);
    EXPECT_NE(std::string::npos, msg.find("worst at [1, 2, 3] channel 1: a = 7, b = 10")) << msg;
}

TEST(MatNear, nanMatchesOnlyNan)
{
    const float nan = std::numeric_limits<float>::quiet_NaN();
    cv::Mat a = (cv::Mat_<float>(1, 3) << 1, nan, 3);
    EXPECT_MAT_NEAR(a, a.clone(), 0);
    cv::Mat b = (cv::Mat_<float>(1, 3) << 1, 2, 3);
    const std::string msg = failureMessage(a, b, 1e9);
    EXPECT_NE(std::string::npos, msg.find("= inf")) << msg;
    EXPECT_NE(std::string::npos, msg.find("col 1")) << msg;
}

TEST(MatNear, macroReportsThroughGoogleTest)
{
    const cv::Mat a = cv::Mat::zeros(2, 2, CV_32F), b = cv::Mat::ones(2, 2, CV_32F);
    EXPECT_NONFATAL_FAILURE(EXPECT_MAT_NEAR(a, b, 0.5), "max |a - b| = 1 > 0.5 = 0.5");
}

// Run with --gtest_also_run_disabled_tests to see a failure as a developer would.
TEST(MatNear, DISABLED_showsFailure)
{
    cv::Mat expected = cv::Mat::zeros(4, 4, CV_32F), actual = expected.clone();
    actual.at<float>(2, 3) = 0.25f;
    EXPECT_MAT_NEAR(expected, actual, 1e-3);
}

}  // namespace
}  // namespace opencv_test
