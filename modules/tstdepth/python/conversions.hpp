// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Python values <-> OpenCV values for the bindings: numpy arrays <-> cv::Mat, (width, height)
// tuples <-> cv::Size, 3- or 4-tuples <-> cv::Scalar. Anything that cannot be converted raises
// TypeError / ValueError naming the function, the argument and what to change.
#ifndef OPENCV_TSTDEPTH_PYTHON_CONVERSIONS_HPP
#define OPENCV_TSTDEPTH_PYTHON_CONVERSIONS_HPP

#include <opencv2/core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <initializer_list>
#include <string>
#include <vector>

namespace tstdepth_python {

namespace py = pybind11;

//! What one array argument accepts. The messages name `function` and `name`.
struct ArraySpec
{
    const char* function;  //!< e.g. "DepthEstimator.estimate"
    const char* name;  //!< e.g. "image"
    std::vector<int> depths;  //!< accepted element types (CV_8U, ...)
    unsigned channelMask;  //!< bit c set: c channels accepted (an HxW array has 1)
    const char* layout;  //!< the accepted shapes, for messages: "HxW, HxWx3 (BGR) or HxWx4 (BGRA)"
    const char* dtypeHint;  //!< how to fix a wrong dtype, for messages
    bool boolAsU8 = false;  //!< numpy bool is taken as uint8 0 / 1 (masks)
    const char* noneHint = "";  //!< appended when the argument is None
};

inline unsigned channels(std::initializer_list<int> counts)
{
    unsigned mask = 0;
    for (int c : counts)
        mask |= 1u << c;
    return mask;
}

/** A cv::Mat over a numpy array's memory, and the array that owns that memory (the caller's
array, or a C-contiguous copy of it). Keep `owner` alive, and destroy it with the GIL held,
for as long as `mat` is used. */
struct MatArg
{
    py::object owner;
    cv::Mat mat;
};

/** Converts a numpy array (or anything numpy.asarray takes) to a Mat without copying where the
array is C-contiguous, aligned and in native byte order; otherwise a contiguous copy is made.
Raises TypeError for None, a non-array or a dtype outside spec.depths, ValueError for an empty
array or a shape outside spec (dims, channels). Call with the GIL held. */
MatArg toMat(const py::handle& obj, const ArraySpec& spec);

/** A numpy array that keeps `m`'s data alive (no copy for a continuous Mat): HxW for one channel,
HxWxC otherwise. */
py::array toArray(const cv::Mat& m);

//! (width, height) of non-negative integers.
cv::Size toSize(const py::handle& obj, const char* function, const char* name);
py::tuple fromSize(const cv::Size& size);

//! 3 or 4 numbers (the 4th is 0 when 3 are given, as cv::Scalar(a, b, c)).
cv::Scalar toScalar(const py::handle& obj, const char* function, const char* name);
py::tuple fromScalar(const cv::Scalar& s);

}  // namespace tstdepth_python

#endif
