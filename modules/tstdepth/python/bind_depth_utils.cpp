// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What a user does with a depth map next: colorize_depth, depth_to_point_cloud,
// write_point_cloud_ply.
#include "bindings.hpp"
#include "conversions.hpp"

#include <opencv2/tstdepth.hpp>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

namespace tstdepth_python {

namespace {

const char* const kDepthLayout = "HxW (float32 metres)";
const char* const kDepthDtypeHint = " (depth in metres: depth.astype(numpy.float32))";

ArraySpec depthSpec(const char* function)
{
    return ArraySpec{function, "depth", {CV_32F}, channels({1}), kDepthLayout, kDepthDtypeHint};
}

py::array colorizeDepth(const py::object& depth, double minDepth, double maxDepth, int colormap)
{
    const MatArg in = toMat(depth, depthSpec("colorize_depth"));
    cv::Mat bgr;
    cv::tstdepth::colorizeDepth(in.mat, bgr, minDepth, maxDepth, colormap);
    return toArray(bgr);
}

py::array depthToPointCloud(const py::object& depth, const py::object& cameraMatrix)
{
    const MatArg d = toMat(depth, depthSpec("depth_to_point_cloud"));
    const MatArg K = toMat(cameraMatrix, ArraySpec{"depth_to_point_cloud",
                                                   "camera_matrix",
                                                   {CV_64F, CV_32F},
                                                   channels({1}),
                                                   "3x3 [fx 0 cx; 0 fy cy; 0 0 1]",
                                                   ""});
    if (K.mat.rows != 3 || K.mat.cols != 3)
        throw py::value_error(
            "depth_to_point_cloud: camera_matrix must be 3x3 [fx 0 cx; 0 fy cy; 0 0 1], got " +
            std::to_string(K.mat.rows) + "x" + std::to_string(K.mat.cols));
    cv::Mat xyz;
    cv::tstdepth::depthToPointCloud(d.mat, K.mat, xyz);
    return toArray(xyz);
}

void writePointCloudPly(const std::filesystem::path& path, const py::object& xyz, const py::object& bgr)
{
    const MatArg points = toMat(xyz, ArraySpec{"write_point_cloud_ply",
                                               "xyz",
                                               {CV_32F},
                                               channels({3}),
                                               "HxWx3 float32 (x, y, z in metres)",
                                               " (as depth_to_point_cloud returns it)"});
    MatArg colors;
    if (!bgr.is_none())
    {
        colors = toMat(bgr, ArraySpec{"write_point_cloud_ply",
                                      "bgr",
                                      {CV_8U},
                                      channels({3}),
                                      "HxWx3 uint8 (BGR, xyz's size)",
                                      ""});
        if (colors.mat.size() != points.mat.size())
            throw py::value_error("write_point_cloud_ply: bgr is " + std::to_string(colors.mat.cols) + "x" +
                                  std::to_string(colors.mat.rows) + " (WxH) but xyz is " +
                                  std::to_string(points.mat.cols) + "x" + std::to_string(points.mat.rows));
    }
    if (colors.mat.empty())
        cv::tstdepth::writePointCloudPLY(path.string(), points.mat);
    else
        cv::tstdepth::writePointCloudPLY(path.string(), points.mat, colors.mat);
}

}  // namespace

void bindDepthUtils(py::module_& m)
{
    m.def("colorize_depth", &colorizeDepth, py::arg("depth"), py::arg("min_depth") = 0.0,
          py::arg("max_depth") = 0.0, py::arg("colormap") = (int)cv::COLORMAP_TURBO,
          "Colour-codes a depth map for display: near = warm with COLORMAP_TURBO.\n\n"
          "depth: float32 HxW in metres; 0, negative and non-finite values are invalid (black).\n"
          "min_depth, max_depth: the range in metres mapped onto the colormap (min_depth to its top, "
          "max_depth to its bottom); 0 = the valid depths' 2nd / 98th percentile.\n"
          "colormap: a cv2.COLORMAP_* value.\n"
          "Returns uint8 HxWx3 BGR.");
    m.def("depth_to_point_cloud", &depthToPointCloud, py::arg("depth"), py::arg("camera_matrix"),
          "Back-projects a depth map to 3-D points in the camera frame (x right, y down, z forward): "
          "x = (u - cx) * z / fx, y = (v - cy) * z / fy.\n\n"
          "depth: float32 HxW in metres (z along the optical axis).\n"
          "camera_matrix: 3x3 float64 or float32 [fx 0 cx; 0 fy cy; 0 0 1] in pixels.\n"
          "Returns float32 HxWx3 (x, y, z) in metres; invalid depth (<= 0, NaN) gives NaN points.");
    m.def("write_point_cloud_ply", &writePointCloudPly, py::arg("path"), py::arg("xyz"),
          py::arg("bgr") = py::none(),
          "Writes the valid (finite) points of an xyz map as an ASCII PLY file.\n\n"
          "xyz: float32 HxWx3 in metres, as depth_to_point_cloud returns it.\n"
          "bgr: optional uint8 HxWx3 BGR image of the same size: the points' colours.\n"
          "Raises tstdepth.Error if the file cannot be written.");
}

}  // namespace tstdepth_python
