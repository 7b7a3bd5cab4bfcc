// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// numpy <-> cv::Mat and tuple <-> Size / Scalar. The checks here run before any C++ code sees
// the data, so that a wrong argument is a Python TypeError / ValueError that says what to change
// rather than a cv::Exception from deep inside (or a crash on memory numpy laid out differently).
#include "conversions.hpp"

#include <climits>
#include <cstdint>

namespace tstdepth_python {

static const char* depthName(int depth)
{
    switch (depth)
    {
    case CV_8U: return "uint8";
    case CV_8S: return "int8";
    case CV_16U: return "uint16";
    case CV_16S: return "int16";
    case CV_32S: return "int32";
    case CV_32F: return "float32";
    case CV_64F: return "float64";
    default: return "?";
    }
}

static py::dtype dtypeOf(int depth)
{
    switch (depth)
    {
    case CV_8U: return py::dtype::of<uint8_t>();
    case CV_8S: return py::dtype::of<int8_t>();
    case CV_16U: return py::dtype::of<uint16_t>();
    case CV_16S: return py::dtype::of<int16_t>();
    case CV_32S: return py::dtype::of<int32_t>();
    case CV_32F: return py::dtype::of<float>();
    case CV_64F: return py::dtype::of<double>();
    default: throw py::type_error("a cv::Mat of depth " + std::to_string(depth) + " has no numpy dtype here");
    }
}

// The Mat depth of a numpy dtype by kind and size, -1 for the ones a Mat cannot hold
// (int64, float16, complex, object, strings, ...).
static int depthOf(const py::dtype& dt)
{
    const char kind = dt.kind();
    const py::ssize_t size = dt.itemsize();
    if (kind == 'u' && size == 1)
        return CV_8U;
    if (kind == 'u' && size == 2)
        return CV_16U;
    if (kind == 'i' && size == 1)
        return CV_8S;
    if (kind == 'i' && size == 2)
        return CV_16S;
    if (kind == 'i' && size == 4)
        return CV_32S;
    if (kind == 'f' && size == 4)
        return CV_32F;
    if (kind == 'f' && size == 8)
        return CV_64F;
    return -1;
}

static std::string prefix(const ArraySpec& spec)
{
    return std::string(spec.function) + ": " + spec.name;
}

static std::string shapeText(const py::array& arr)
{
    std::string s = "(";
    for (py::ssize_t i = 0; i < arr.ndim(); i++)
        s += (i ? ", " : "") + std::to_string(arr.shape(i));
    return s + (arr.ndim() == 1 ? ",)" : ")");
}

static std::string acceptedDtypes(const ArraySpec& spec)
{
    std::string s;
    for (size_t i = 0; i < spec.depths.size(); i++)
        s += std::string(i == 0 ? "" : (i + 1 == spec.depths.size() ? " or " : ", ")) +
             depthName(spec.depths[i]);
    return s;
}

MatArg toMat(const py::handle& obj, const ArraySpec& spec)
{
    if (obj.is_none())
        throw py::type_error(prefix(spec) + " is None, not a numpy array" + spec.noneHint);
    if (!py::isinstance<py::array>(obj) && !py::isinstance<py::list>(obj) && !py::isinstance<py::tuple>(obj))
        throw py::type_error(prefix(spec) + " must be a numpy array (" + spec.layout + "), got " +
                             std::string(py::str(obj.get_type().attr("__name__"))));
    // C order and aligned: a Mat is row-major with positive steps; reversed or strided views
    // (img[:, ::-1]) become a copy here rather than being read wrongly.
    py::array arr = py::array::ensure(obj, py::array::c_style | py::detail::npy_api::NPY_ARRAY_ALIGNED_);
    if (!arr)
        throw py::type_error(prefix(spec) + " cannot be converted to a numpy array (a ragged list?)");

    int depth = depthOf(arr.dtype());
    if (arr.dtype().kind() == 'b' && spec.boolAsU8)
        depth = CV_8U;  // numpy bools are one byte, 0 or 1
    bool accepted = false;
    for (int d : spec.depths)
        accepted = accepted || (d == depth);
    if (!accepted)
        throw py::type_error(prefix(spec) + " has dtype " + std::string(py::str(arr.dtype())) +
                             "; expected " + acceptedDtypes(spec) + spec.dtypeHint);
    if (!arr.dtype().attr("isnative").cast<bool>())  // big-endian data: swap into a native copy
        arr =
            py::array::ensure(arr.attr("astype")(arr.dtype().attr("newbyteorder")("=")), py::array::c_style);

    if (arr.size() == 0)
        throw py::value_error(prefix(spec) + " is empty (shape " + shapeText(arr) + ")");
    const py::ssize_t ndim = arr.ndim();
    if (ndim != 2 && ndim != 3)
        throw py::value_error(prefix(spec) + " must be " + spec.layout + ", got a " + std::to_string(ndim) +
                              "-D array of shape " + shapeText(arr));
    const py::ssize_t cn = ndim == 2 ? 1 : arr.shape(2);
    if (cn > 31 || !(spec.channelMask & (1u << cn)))
        throw py::value_error(prefix(spec) + " has " + std::to_string(cn) + " channel" +
                              (cn == 1 ? "" : "s") + " (shape " + shapeText(arr) + "); expected " +
                              spec.layout);
    if (arr.shape(0) > INT_MAX || arr.shape(1) > INT_MAX || arr.shape(1) * cn > INT_MAX)
        throw py::value_error(prefix(spec) + " of shape " + shapeText(arr) + " is too large for a cv::Mat");

    MatArg out;
    out.mat = cv::Mat((int)arr.shape(0), (int)arr.shape(1), CV_MAKETYPE(depth, (int)cn),
                      const_cast<void*>(arr.data()));
    out.owner = std::move(arr);
    return out;
}

py::array toArray(const cv::Mat& src)
{
    CV_Assert(src.dims <= 2);
    const py::dtype dt = dtypeOf(src.depth());
    std::vector<py::ssize_t> shape{src.rows, src.cols};
    if (src.channels() > 1)
        shape.push_back(src.channels());
    if (src.empty())
        return py::array(dt, shape);
    // The array holds a reference to the Mat's buffer (no copy); a view into a larger Mat is
    // copied first so that the array is C-contiguous.
    cv::Mat* kept = new cv::Mat(src.isContinuous() ? src : src.clone());
    py::capsule owner(kept, [](void* p) { delete static_cast<cv::Mat*>(p); });
    return py::array(dt, shape, kept->data, owner);
}

static bool isSequence(const py::handle& obj)
{
    return PySequence_Check(obj.ptr()) && !py::isinstance<py::str>(obj) && !py::isinstance<py::bytes>(obj);
}

cv::Size toSize(const py::handle& obj, const char* function, const char* name)
{
    const std::string what = std::string(function) + ": " + name;
    if (!isSequence(obj) || py::len(obj) != 2)
        throw py::type_error(what + " must be (width, height), two integers, got " +
                             std::string(py::repr(obj)));
    long long v[2];
    for (int i = 0; i < 2; i++)
    {
        try
        {
            v[i] = obj[py::int_(i)].cast<long long>();
        }
        catch (const py::cast_error&)
        {
            throw py::type_error(what + " must be (width, height), two integers, got " +
                                 std::string(py::repr(obj)));
        }
        if (v[i] < 0 || v[i] > INT_MAX)
            throw py::value_error(what + " = " + std::string(py::repr(obj)) +
                                  ": width and height must be >= 0");
    }
    return cv::Size((int)v[0], (int)v[1]);
}

py::tuple fromSize(const cv::Size& size)
{
    return py::make_tuple(size.width, size.height);
}

cv::Scalar toScalar(const py::handle& obj, const char* function, const char* name)
{
    const std::string what = std::string(function) + ": " + name;
    const size_t n = isSequence(obj) ? py::len(obj) : 0;
    if (n != 3 && n != 4)
        throw py::type_error(what + " must be 3 or 4 numbers (R, G, B[, unused]), got " +
                             std::string(py::repr(obj)));
    cv::Scalar s(0, 0, 0, 0);
    for (size_t i = 0; i < n; i++)
    {
        try
        {
            s[(int)i] = obj[py::int_(i)].cast<double>();
        }
        catch (const py::cast_error&)
        {
            throw py::type_error(what + " must be 3 or 4 numbers, got " + std::string(py::repr(obj)));
        }
    }
    return s;
}

py::tuple fromScalar(const cv::Scalar& s)
{
    return py::make_tuple(s[0], s[1], s[2], s[3]);
}

}  // namespace tstdepth_python
