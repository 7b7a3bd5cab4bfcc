// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include <opencv2/ts.hpp>

CV_PERF_TEST_MAIN(tsselftest)
