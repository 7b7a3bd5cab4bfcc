// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth.DepthEstimator and its Params, the precision switch and compute_complexity: what
// loads and runs a model. The GIL is released while a model loads or runs, so other Python
// threads (another estimator, a camera grabber, a GUI) keep going meanwhile.
#include "bindings.hpp"
#include "conversions.hpp"

#include <opencv2/tstdepth.hpp>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <memory>
#include <optional>

namespace tstdepth_python {

using cv::tstdepth::DepthEstimator;
using Params = DepthEstimator::Params;

namespace {

// The Python object: the C++ estimator, and the path it came from for repr().
struct Estimator
{
    cv::Ptr<DepthEstimator> impl;
    std::string modelPath;
};

const char* const kImageLayout = "HxW (grey), HxWx3 (BGR) or HxWx4 (BGRA)";
const char* const kImageDtypeHint =
    " (8-bit or 16-bit images as read by cv2.imread; float32 images hold values in [0, 1], "
    "e.g. image.astype(numpy.float32) / 255)";
const char* const kImageNoneHint = " (cv2.imread returns None for a file it cannot read)";

ArraySpec imageSpec(const char* function, const char* name)
{
    return ArraySpec{function,        name,  {CV_8U, CV_16U, CV_32F}, channels({1, 3, 4}), kImageLayout,
                     kImageDtypeHint, false, kImageNoneHint};
}

py::array estimate(Estimator& self, const py::object& image)
{
    const MatArg in = toMat(image, imageSpec("DepthEstimator.estimate", "image"));
    cv::Mat depth;
    {
        py::gil_scoped_release nogil;
        self.impl->estimate(in.mat, depth);
    }
    return toArray(depth);
}

py::list estimateBatch(Estimator& self, const py::object& images)
{
    if (!py::isinstance<py::list>(images) && !py::isinstance<py::tuple>(images))
        throw py::type_error("DepthEstimator.estimate_batch: images must be a list of numpy arrays, got " +
                             std::string(py::str(images.get_type().attr("__name__"))));
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(images);
    std::vector<MatArg> args;
    std::vector<cv::Mat> mats;
    for (size_t i = 0; i < seq.size(); i++)
    {
        const std::string name = "images[" + std::to_string(i) + "]";
        args.push_back(toMat(seq[i], imageSpec("DepthEstimator.estimate_batch", name.c_str())));
        mats.push_back(args.back().mat);
    }
    std::vector<cv::Mat> depths;
    {
        py::gil_scoped_release nogil;
        self.impl->estimateBatch(mats, depths);
    }
    py::list out;
    for (const cv::Mat& d : depths)
        out.append(toArray(d));
    return out;
}

std::string paramsRepr(const Params& p)
{
    return py::str("Params(input_size={!r}, mean={!r}, std={!r}, min_depth={!r}, max_depth={!r}, "
                   "interpolation={!r}, precision={!r}, fx={!r}, fy={!r}, flip_average={!r}, backend={!r}, "
                   "target={!r})")
        .format(fromSize(p.inputSize), fromScalar(p.mean), fromScalar(p.std), p.minDepth, p.maxDepth,
                p.interpolation, p.precision, p.fx, p.fy, p.flipAverage, p.backend, p.target);
}

void bindParams(py::class_<Estimator>& estimator, py::module_& m)
{
    const Params d;  // the C++ defaults, so that the Python ones cannot drift from them
    py::class_<Params>
        params(estimator, "Params",
               "DepthEstimator's settings. Every field defaults to the C++ default; 0 / negative values mean "
               "'from the model's metadata' where noted.\n\n"
               "input_size: network input (width, height); (0, 0) = the model's stored size (or 640x480).\n"
               "mean, std: RGB normalisation in [0, 1] units, 3 or 4 numbers (the 4th is unused); negative = "
               "the model's (or ImageNet's).\n"
               "min_depth, max_depth: if > 0, the output is clamped to [min_depth, max_depth] metres.\n"
               "interpolation: cv2.INTER_LINEAR or cv2.INTER_NEAREST, for resizing the depth to the image.\n"
               "precision: PRECISION_FP32, PRECISION_BF16 or PRECISION_INT8 (see is_precision_supported).\n"
               "fx, fy: focal lengths in pixels of the images given to estimate(); 0 = the model's training "
               "camera (fy <= 0: fy = fx). With fx > 0 each image is scaled to the model's focal length and, "
               "where that leaves it smaller than input_size, padded by reflection up to it "
               "(get_network_input_size); the depth stays metric for that lens.\n"
               "flip_average: also run the network on the mirrored image and average the two depths "
               "(GLPDepth's test-time flip; twice the forward time).\n"
               "backend, target: cv2.dnn backend and target (DNN_BACKEND_OPENCV, DNN_TARGET_CPU).");
    params
        .def(py::init([](const py::object& inputSize, const py::object& mean, const py::object& std,
                         double minDepth, double maxDepth, int interpolation, int precision, double fx,
                         double fy, bool flipAverage, int backend, int target) {
                 Params p;
                 p.inputSize = toSize(inputSize, "Params", "input_size");
                 p.mean = toScalar(mean, "Params", "mean");
                 p.std = toScalar(std, "Params", "std");
                 p.minDepth = minDepth;
                 p.maxDepth = maxDepth;
                 p.interpolation = interpolation;
                 p.precision = precision;
                 p.fx = fx;
                 p.fy = fy;
                 p.flipAverage = flipAverage;
                 p.backend = backend;
                 p.target = target;
                 return p;
             }),
             py::arg("input_size") = fromSize(d.inputSize), py::arg("mean") = fromScalar(d.mean),
             py::arg("std") = fromScalar(d.std), py::arg("min_depth") = d.minDepth,
             py::arg("max_depth") = d.maxDepth, py::arg("interpolation") = d.interpolation,
             py::arg("precision") = d.precision, py::arg("fx") = d.fx, py::arg("fy") = d.fy,
             py::arg("flip_average") = d.flipAverage, py::arg("backend") = d.backend,
             py::arg("target") = d.target)
        .def_property(
            "input_size", [](const Params& p) { return fromSize(p.inputSize); },
            [](Params& p, const py::object& v) { p.inputSize = toSize(v, "Params", "input_size"); },
            "Network input (width, height); (0, 0) = the model's.")
        .def_property(
            "mean", [](const Params& p) { return fromScalar(p.mean); },
            [](Params& p, const py::object& v) { p.mean = toScalar(v, "Params", "mean"); },
            "RGB mean in [0, 1] units (4 numbers, the 4th unused); negative = the model's.")
        .def_property(
            "std", [](const Params& p) { return fromScalar(p.std); },
            [](Params& p, const py::object& v) { p.std = toScalar(v, "Params", "std"); },
            "RGB std in [0, 1] units (4 numbers, the 4th unused); negative = the model's.")
        .def_readwrite("min_depth", &Params::minDepth, "Lower clamp of the output in metres (if > 0).")
        .def_readwrite("max_depth", &Params::maxDepth, "Upper clamp of the output in metres (if > 0).")
        .def_readwrite("interpolation", &Params::interpolation, "cv2.INTER_LINEAR or cv2.INTER_NEAREST.")
        .def_readwrite("precision", &Params::precision, "PRECISION_FP32, PRECISION_BF16 or PRECISION_INT8.")
        .def_readwrite("fx", &Params::fx,
                       "Focal length x in pixels of the input images (0: the model's camera).")
        .def_readwrite("fy", &Params::fy, "Focal length y in pixels (<= 0: = fx).")
        .def_readwrite("flip_average", &Params::flipAverage,
                       "Average with the prediction of the mirrored image (twice the forward time).")
        .def_readwrite("backend", &Params::backend, "cv2.dnn backend.")
        .def_readwrite("target", &Params::target, "cv2.dnn target.")
        .def("__repr__", &paramsRepr);
    m.attr("Params") = params;
}

std::string complexityRepr(const cv::tstdepth::ModelComplexity& c)
{
    return py::str("ModelComplexity(params={!r}, macs={!r}, attention_macs={!r}, output_resize_macs={!r}, "
                   "uncounted_layer_types={!r})")
        .format(c.params, c.macs, c.attentionMacs, c.outputResizeMacs, c.uncountedLayerTypes);
}

void bindComplexity(py::module_& m)
{
    using cv::tstdepth::ModelComplexity;
    py::class_<ModelComplexity>(
        m, "ModelComplexity",
        "Size of a network counted as the TST paper counted (thop <= 0.0.31): learnable parameters, "
        "multiply-accumulates of the network (macs), of the attention products thop does not see "
        "(attention_macs) and of the final resize to the input size (output_resize_macs).")
        .def_readonly("params", &ModelComplexity::params, "Learnable parameters.")
        .def_readonly("macs", &ModelComplexity::macs, "MACs of one forward (the paper's count).")
        .def_readonly("attention_macs", &ModelComplexity::attentionMacs, "MACs of q k^T and a v.")
        .def_readonly("output_resize_macs", &ModelComplexity::outputResizeMacs,
                      "MACs of the final upsampling of the depth to the input size.")
        .def_readonly("uncounted_layer_types", &ModelComplexity::uncountedLayerTypes,
                      "Types of weight-holding layers the counter does not know (left out).")
        .def("__repr__", &complexityRepr);

    m.def(
        "compute_complexity",
        [](const std::filesystem::path& modelPath, const py::object& inputSize, int batch) {
            const cv::Size size = toSize(inputSize, "compute_complexity", "input_size");
            ModelComplexity c;
            {
                py::gil_scoped_release nogil;
                const cv::dnn::Net net = cv::tstdepth::readModel(modelPath.string());
                c = cv::tstdepth::computeComplexity(net, size, batch);
            }
            return c;
        },
        py::arg("model_path"), py::arg("input_size"), py::arg("batch") = 1,
        "Parameters and MACs of a model file for a batch x 3 x height x width input.\n\n"
        "model_path: an ONNX model (read safely, as DepthEstimator does).\n"
        "input_size: the network input (width, height), e.g. (640, 480).\n"
        "Returns a ModelComplexity.");
}

}  // namespace

void bindEstimator(py::module_& m)
{
    py::class_<Estimator> estimator(
        m, "DepthEstimator",
        "Metric depth (metres) from one image with an exported TST / TST-S model (cv::dnn form).\n\n"
        "Preprocessing (to RGB, resize to the network size, normalisation) and the resize of the depth "
        "back to the image size happen inside. estimate() and estimate_batch() release the GIL; calls "
        "on one estimator from several threads are serialised, so give each thread its own estimator "
        "for parallel throughput.");
    bindParams(estimator, m);

    estimator
        .def(py::init([](const std::filesystem::path& modelPath, const std::optional<Params>& params) {
                 auto self = std::make_unique<Estimator>();
                 self->modelPath = modelPath.string();
                 const Params p = params ? *params : Params();
                 py::gil_scoped_release nogil;
                 self->impl = DepthEstimator::create(self->modelPath, p);
                 return self;
             }),
             py::arg("model_path"), py::arg("params") = py::none(),
             "Loads a model. Raises tstdepth.Error if the file is missing, is not an ONNX model, or is not "
             "a TST depth model (one N x 3 x H x W input, one N x 1 x H x W output).\n\n"
             "model_path: the ONNX file, e.g. models/tst.onnx.\n"
             "params: a DepthEstimator.Params, or None for the defaults.")
        .def("estimate", &estimate, py::arg("image"),
             "Estimates metric depth.\n\n"
             "image: numpy array HxW (grey), HxWx3 (BGR) or HxWx4 (BGRA); uint8, uint16, or float32 in "
             "[0, 1]; at least 2x2 pixels. Non-contiguous arrays are copied first.\n"
             "Returns float32 HxW depth in metres, the image's size.")
        .def("estimate_batch", &estimateBatch, py::arg("images"),
             "One network forward for several images (each may have its own size and type).\n\n"
             "images: a list of images as estimate() takes them.\n"
             "Returns a list of float32 depth maps in metres, one per image, each of its image's size.")
        .def(
            "get_params", [](const Estimator& self) { return self.impl->getParams(); },
            "The Params in effect, with the defaults resolved from the model (input_size, mean, std).")
        .def(
            "get_network_input_size",
            [](const Estimator& self, const py::object& imageSize) {
                return fromSize(self.impl->getNetworkInputSize(
                    toSize(imageSize, "DepthEstimator.get_network_input_size", "image_size")));
            },
            py::arg("image_size"),
            "The network input (width, height) estimate() uses for an image of image_size (width, height): "
            "Params.input_size, or with Params.fx the size that gives the image the model's focal length, "
            "padded up to Params.input_size on an axis where it is smaller.")
        .def(
            "get_model_max_depth", [](const Estimator& self) { return self.impl->getModelMaxDepth(); },
            "The network's own depth range in metres: depth = sigmoid(.) * max_depth.")
        .def(
            "get_metadata",
            [](const Estimator& self, const std::string& key) { return self.impl->getMetadata(key); },
            py::arg("key"), "A metadata value of the model, e.g. 'tstdepth.variant' ('' if absent).")
        .def(
            "get_last_timings",
            [](const Estimator& self) {
                double forwardMs = 0, totalMs = 0;
                {
                    // It waits for an estimate() running on another thread: without the GIL.
                    py::gil_scoped_release nogil;
                    self.impl->getLastTimings(forwardMs, totalMs);
                }
                return py::make_tuple(forwardMs, totalMs);
            },
            "(forward_ms, total_ms) of the last estimate(): the network forward alone, and in total.")
        .def("__repr__", [](const Estimator& self) {
            return std::string(py::str("<tstdepth.DepthEstimator model={!r} input_size={!r}>")
                                   .format(self.modelPath, fromSize(self.impl->getParams().inputSize)));
        });

    m.attr("PRECISION_FP32") = (int)cv::tstdepth::PRECISION_FP32;
    m.attr("PRECISION_BF16") = (int)cv::tstdepth::PRECISION_BF16;
    m.attr("PRECISION_INT8") = (int)cv::tstdepth::PRECISION_INT8;
    m.def("is_precision_supported", &cv::tstdepth::isPrecisionSupported, py::arg("precision"),
          "Whether a precision (PRECISION_FP32, PRECISION_BF16, PRECISION_INT8) can run on this CPU and "
          "build.");

    bindComplexity(m);
}

}  // namespace tstdepth_python
