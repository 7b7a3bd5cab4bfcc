// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_PERF_PRECOMP_HPP
#define OPENCV_TSTDEPTH_PERF_PRECOMP_HPP

#include "opencv2/ts.hpp"
#include "../test/test_ts_compat.hpp"
#include "opencv2/tstdepth.hpp"
#include <opencv2/dnn.hpp>

namespace opencv_test {
using namespace cv;
using namespace perf;
}

#endif
