// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth's stand-in for OpenCV's <opencv2/ts.hpp>.
//
// Debian ships OpenCV without its test framework (opencv_ts), so this header
// provides the subset of its API that our tests and perf tests use, on top of
// plain GoogleTest. Tests written against it read like OpenCV's own:
//
//   #include <opencv2/ts.hpp>
//   namespace opencv_test { namespace {
//   TEST(Depth, resize) { ... EXPECT_MAT_NEAR(ref, out, 1e-5); }
//   }}  // namespace
//
// and one translation unit per executable says CV_TEST_MAIN("subdir") or
// CV_PERF_TEST_MAIN(module).
#ifndef TSTDEPTH_OPENCV2_TS_HPP
#define TSTDEPTH_OPENCV2_TS_HPP

//! Tests can tell this stand-in from OpenCV's ts (which exports no gtest-spi.h, for one).
#define TSTDEPTH_TS_SHIM 1

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "opencv2/ts/ts_print.hpp"
#include "opencv2/ts/ts_tags.hpp"
#include "opencv2/ts/ts_data.hpp"
#include "opencv2/ts/ts_mat.hpp"
#include "opencv2/ts/ts_main.hpp"
#include "opencv2/ts/ts_perf.hpp"

// OpenCV's tests live in namespace opencv_test, which pulls in cv, cvtest and
// the common GoogleTest parameter generators; mirror that so ported tests
// compile unchanged.
namespace opencv_test {
using namespace cv;
using namespace cvtest;
using namespace perf;
using std::get;
using std::make_tuple;
using std::tuple;
using ::testing::Bool;
using ::testing::Combine;
using ::testing::Range;
using ::testing::TestWithParam;
using ::testing::Values;
using ::testing::ValuesIn;
}  // namespace opencv_test

#endif  // TSTDEPTH_OPENCV2_TS_HPP
