// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Parameter printing: cv::Size as WxH, perf::MatType by name.
#include <opencv2/ts.hpp>

namespace opencv_test { namespace {

TEST(Print, sizeIsWidthByHeight)
{
    EXPECT_EQ("640x480", ::testing::PrintToString(cv::Size(640, 480)));
}

TEST(Print, matTypeByName)
{
    EXPECT_EQ("CV_8UC3", ::testing::PrintToString(MatType(CV_8UC3)));
    EXPECT_EQ("CV_32FC1", ::testing::PrintToString(MatType(CV_32F)));
}

TEST(Print, tupleOfParams)
{
    EXPECT_EQ("(1280x720, CV_16UC1, \"bilinear\")",
              ::testing::PrintToString(
                  std::make_tuple(cv::Size(1280, 720), MatType(CV_16U), std::string("bilinear"))));
}

typedef ::testing::TestWithParam<std::tuple<cv::Size, MatType>> PrintedParams;

TEST_P(PrintedParams, reachGoogleTestsValueParam)
{
    const char* printed = ::testing::UnitTest::GetInstance()->current_test_info()->value_param();
    ASSERT_NE(nullptr, printed);
    EXPECT_EQ(::testing::PrintToString(GetParam()), printed);
    EXPECT_EQ('(', printed[0]);
    EXPECT_NE(nullptr, std::strstr(printed, "x")) << printed;
}

INSTANTIATE_TEST_SUITE_P(, PrintedParams,
                         ::testing::Combine(::testing::Values(cv::Size(320, 240)),
                                            ::testing::Values(MatType(CV_8UC1), MatType(CV_32FC3))));

}  // namespace
}  // namespace opencv_test
