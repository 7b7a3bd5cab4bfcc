// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// EXPECT_CV_ERROR: the error-path assertion the module's tests share. The module's own (OpenCV's
// ts has no such macro), so the tests build against either ts: OpenCV's, in-tree, or test/ts/.
#ifndef OPENCV_TSTDEPTH_TEST_CV_ERROR_HPP
#define OPENCV_TSTDEPTH_TEST_CV_ERROR_HPP

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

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

#endif  // OPENCV_TSTDEPTH_TEST_CV_ERROR_HPP
