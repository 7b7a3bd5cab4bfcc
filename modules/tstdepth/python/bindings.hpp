// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The parts of the Python module `tstdepth`; tstdepth_python.cpp calls each in turn.
#ifndef OPENCV_TSTDEPTH_PYTHON_BINDINGS_HPP
#define OPENCV_TSTDEPTH_PYTHON_BINDINGS_HPP

#include <pybind11/pybind11.h>

namespace tstdepth_python {

namespace py = pybind11;

void bindEstimator(py::module_& m);  // DepthEstimator, Params, precision, compute_complexity
void bindDepthUtils(py::module_& m);  // colorize_depth, depth_to_point_cloud, write_point_cloud_ply
void bindFiles(py::module_& m);  // camera files, .npy, depth files
void bindEvaluation(py::module_& m);  // evaluate_depth, DepthMetrics, DepthMetricsAccumulator

}  // namespace tstdepth_python

#endif
