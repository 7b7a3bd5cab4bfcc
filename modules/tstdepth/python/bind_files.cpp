// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The module's file readers and writers: camera calibration files, NumPy .npy files (the C++
// reader is the checked one the evaluation uses) and depth files of the datasets' encodings.
#include "bindings.hpp"
#include "conversions.hpp"

#include <opencv2/tstdepth.hpp>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

namespace tstdepth_python {

namespace {

py::tuple readCameraIntrinsics(const std::filesystem::path& path)
{
    cv::Matx33d K;
    cv::Size size;
    cv::tstdepth::readCameraIntrinsics(path.string(), K, size);
    return py::make_tuple(toArray(cv::Mat(K, true)), fromSize(size));
}

void saveNpy(const std::filesystem::path& path, const py::object& array)
{
    const MatArg in = toMat(array, ArraySpec{"save_npy",
                                             "array",
                                             {CV_8U, CV_8S, CV_16U, CV_16S, CV_32S, CV_32F, CV_64F},
                                             channels({1, 2, 3, 4}),
                                             "(h, w) or (h, w, c) with c <= 4",
                                             " (int64 and bool are not stored: convert to int32 / uint8)"});
    cv::tstdepth::saveNpy(path.string(), in.mat);
}

}  // namespace

void bindFiles(py::module_& m)
{
    m.def("read_camera_intrinsics", &readCameraIntrinsics, py::arg("path"),
          "Reads a camera's intrinsics from an OpenCV FileStorage file (YAML, XML or JSON) in the layout "
          "OpenCV's calibration sample writes: camera_matrix and, if present, image_width / image_height.\n\n"
          "Returns (camera_matrix, (width, height)): a 3x3 float64 [fx s cx; 0 fy cy; 0 0 1] in pixels, "
          "and the calibrated image size ((0, 0) when the file does not say). Give Params.fx = K[0, 0], "
          "fy = K[1, 1] for images of that size. Raises tstdepth.Error naming the file and what is wrong.");

    m.def(
        "load_npy",
        [](const std::filesystem::path& path) { return toArray(cv::tstdepth::loadNpy(path.string())); },
        py::arg("path"),
        "Reads a NumPy .npy file (little-endian u1 i1 u2 i2 i4 f4 f8, C order, 1-3 dims) with the "
        "module's checked reader. (n,) gives shape (n, 1), (h, w) gives (h, w), (h, w, c) with c <= 4 "
        "gives (h, w, c) (c = 1: (h, w)); leading dimensions of size 1 are dropped first.");
    m.def("save_npy", &saveNpy, py::arg("path"), py::arg("array"),
          "Writes a 2-D array (h, w) or (h, w, c), c <= 4, as .npy: uint8, int8, uint16, int16, int32, "
          "float32 or float64.");

    m.def(
        "read_depth",
        [](const std::filesystem::path& path, int encoding) {
            return toArray(cv::tstdepth::readDepth(path.string(), encoding));
        },
        py::arg("path"), py::arg("encoding") = (int)cv::tstdepth::DEPTH_AUTO,
        "Reads a depth file and converts it to metres.\n\n"
        "encoding: a DEPTH_* constant; DEPTH_AUTO decides by file (.npy and float images = metres, "
        "16-bit images = millimetres). DEPTH_KITTI_VELODYNE needs a calibration and is not read here.\n"
        "Returns float32 HxW in metres, 0 = invalid. Raises tstdepth.Error naming the file.");

    m.attr("DEPTH_AUTO") = (int)cv::tstdepth::DEPTH_AUTO;
    m.attr("DEPTH_MILLIMETRES") = (int)cv::tstdepth::DEPTH_MILLIMETRES;
    m.attr("DEPTH_KITTI_PNG") = (int)cv::tstdepth::DEPTH_KITTI_PNG;
    m.attr("DEPTH_TUM") = (int)cv::tstdepth::DEPTH_TUM;
    m.attr("DEPTH_SUN_RGBD") = (int)cv::tstdepth::DEPTH_SUN_RGBD;
    m.attr("DEPTH_TENTH_MILLIMETRES") = (int)cv::tstdepth::DEPTH_TENTH_MILLIMETRES;
    m.attr("DEPTH_NYU_RAW_DISPARITY") = (int)cv::tstdepth::DEPTH_NYU_RAW_DISPARITY;
    m.attr("DEPTH_METRES") = (int)cv::tstdepth::DEPTH_METRES;
    m.attr("DEPTH_KITTI_VELODYNE") = (int)cv::tstdepth::DEPTH_KITTI_VELODYNE;
}

}  // namespace tstdepth_python
