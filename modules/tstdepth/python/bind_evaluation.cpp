// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The depth metrics: evaluate_depth, DepthMetrics, DepthMetricsAccumulator and the EVAL_*
// protocols (definitions in doc/evaluation.md).
#include "bindings.hpp"
#include "conversions.hpp"

#include <opencv2/tstdepth.hpp>
#include <pybind11/stl.h>  // per_image() returns a list

namespace tstdepth_python {

using cv::tstdepth::DepthMetrics;
using cv::tstdepth::DepthMetricsAccumulator;
using cv::tstdepth::EvalProtocol;

namespace {

// An int from Python is checked here: a value outside the enum would reach the C++ switch.
EvalProtocol toProtocol(int protocol, const char* function)
{
    if (protocol < cv::tstdepth::EVAL_NONE || protocol > cv::tstdepth::EVAL_KITTI_EIGEN)
        throw py::value_error(std::string(function) +
                              ": protocol must be EVAL_NONE, EVAL_NYU, EVAL_KITTI_GARG "
                              "or EVAL_KITTI_EIGEN, got " +
                              std::to_string(protocol));
    return (EvalProtocol)protocol;
}

struct EvalInputs
{
    MatArg pred, gt, mask;
};

EvalInputs toEvalInputs(const py::object& pred, const py::object& gt, const py::object& mask,
                        const char* function)
{
    const char* const hint = " (depth in metres: .astype(numpy.float32))";
    EvalInputs in;
    in.pred = toMat(pred, ArraySpec{function, "pred", {CV_32F, CV_64F}, channels({1}), "HxW (metres)", hint});
    in.gt =
        toMat(gt,
              ArraySpec{function, "gt", {CV_32F, CV_64F}, channels({1}), "HxW (metres, 0 = invalid)", hint});
    if (!mask.is_none())
        in.mask = toMat(mask, ArraySpec{function,
                                        "mask",
                                        {CV_8U},
                                        channels({1}),
                                        "HxW (gt's size, 0 = left out)",
                                        " (a uint8 or bool mask)",
                                        true});
    return in;
}

DepthMetrics evaluateDepth(const py::object& pred, const py::object& gt, int protocol, const py::object& mask,
                           bool medianScaling)
{
    const EvalProtocol p = toProtocol(protocol, "evaluate_depth");
    const EvalInputs in = toEvalInputs(pred, gt, mask, "evaluate_depth");
    if (in.mask.mat.empty())
        return cv::tstdepth::evaluateDepth(in.pred.mat, in.gt.mat, p, cv::noArray(), medianScaling);
    return cv::tstdepth::evaluateDepth(in.pred.mat, in.gt.mat, p, in.mask.mat, medianScaling);
}

std::string metricsRepr(const DepthMetrics& d)
{
    return py::str("DepthMetrics(delta1={:.4f}, delta2={:.4f}, delta3={:.4f}, abs_rel={:.4f}, sq_rel={:.4f}, "
                   "rmse={:.4f}, rmse_log={:.4f}, log10={:.4f}, silog={:.4f}, scale={:.4f}, valid_pixels={})")
        .format(d.delta1, d.delta2, d.delta3, d.absRel, d.sqRel, d.rmse, d.rmseLog, d.log10, d.silog, d.scale,
                d.validPixels);
}

void bindMetrics(py::module_& m)
{
    const DepthMetrics d;
    py::class_<DepthMetrics>(
        m, "DepthMetrics",
        "Depth metrics of one image, or their per-image mean over a dataset. With d = prediction and "
        "g = ground truth over the valid pixels: delta_k = mean(max(d/g, g/d) < 1.25^k); abs_rel = "
        "mean(|d-g|/g); sq_rel = mean((d-g)^2/g); rmse = sqrt(mean((d-g)^2)) in metres; rmse_log = "
        "sqrt(mean((ln d - ln g)^2)); log10 = mean(|log10 d - log10 g|); silog = 100 * sqrt(mean(e^2) - "
        "mean(e)^2), e = ln d - ln g; scale = the factor the prediction was multiplied by (median "
        "scaling, else 1); valid_pixels = pixels evaluated.\n\n"
        "The attributes are read-only; the constructor takes them all (for DepthMetricsAccumulator.add).")
        .def(py::init([](double delta1, double delta2, double delta3, double absRel, double sqRel,
                         double rmse, double rmseLog, double log10, double silog, long long validPixels,
                         double scale) {
                 DepthMetrics r;
                 r.delta1 = delta1;
                 r.delta2 = delta2;
                 r.delta3 = delta3;
                 r.absRel = absRel;
                 r.sqRel = sqRel;
                 r.rmse = rmse;
                 r.rmseLog = rmseLog;
                 r.log10 = log10;
                 r.silog = silog;
                 r.validPixels = (int64)validPixels;
                 r.scale = scale;
                 return r;
             }),
             py::arg("delta1") = d.delta1, py::arg("delta2") = d.delta2, py::arg("delta3") = d.delta3,
             py::arg("abs_rel") = d.absRel, py::arg("sq_rel") = d.sqRel, py::arg("rmse") = d.rmse,
             py::arg("rmse_log") = d.rmseLog, py::arg("log10") = d.log10, py::arg("silog") = d.silog,
             py::arg("valid_pixels") = (long long)d.validPixels, py::arg("scale") = d.scale)
        .def_readonly("delta1", &DepthMetrics::delta1, "Fraction with max(d/g, g/d) < 1.25.")
        .def_readonly("delta2", &DepthMetrics::delta2, "Fraction with max(d/g, g/d) < 1.25^2.")
        .def_readonly("delta3", &DepthMetrics::delta3, "Fraction with max(d/g, g/d) < 1.25^3.")
        .def_readonly("abs_rel", &DepthMetrics::absRel, "mean(|d - g| / g).")
        .def_readonly("sq_rel", &DepthMetrics::sqRel, "mean((d - g)^2 / g), metres.")
        .def_readonly("rmse", &DepthMetrics::rmse, "sqrt(mean((d - g)^2)), metres.")
        .def_readonly("rmse_log", &DepthMetrics::rmseLog, "sqrt(mean((ln d - ln g)^2)).")
        .def_readonly("log10", &DepthMetrics::log10, "mean(|log10 d - log10 g|).")
        .def_readonly("silog", &DepthMetrics::silog, "100 * sqrt(mean(e^2) - mean(e)^2), e = ln d - ln g.")
        .def_readonly("valid_pixels", &DepthMetrics::validPixels, "Pixels evaluated (summed for a mean).")
        .def_readonly("scale", &DepthMetrics::scale, "median(g) / median(d) with median scaling, else 1.")
        .def("__repr__", &metricsRepr);
}

void bindAccumulator(py::module_& m)
{
    py::class_<DepthMetricsAccumulator>(
        m, "DepthMetricsAccumulator",
        "Metrics over a dataset as the paper's protocol computes them: each image on its own, then the "
        "plain mean over images (BTS / GLPDepth).")
        .def(py::init([](int protocol, bool medianScaling) {
                 return DepthMetricsAccumulator(toProtocol(protocol, "DepthMetricsAccumulator"),
                                                medianScaling);
             }),
             py::arg("protocol") = (int)cv::tstdepth::EVAL_NONE, py::arg("median_scaling") = false)
        .def(
            "evaluate",
            [](DepthMetricsAccumulator& self, const py::object& pred, const py::object& gt,
               const py::object& mask) {
                const EvalInputs in = toEvalInputs(pred, gt, mask, "DepthMetricsAccumulator.evaluate");
                if (in.mask.mat.empty())
                    return self.evaluate(in.pred.mat, in.gt.mat);
                return self.evaluate(in.pred.mat, in.gt.mat, in.mask.mat);
            },
            py::arg("pred"), py::arg("gt"), py::arg("mask") = py::none(),
            "evaluate_depth() with this accumulator's protocol and median scaling; the result is added "
            "and returned.")
        .def("add", &DepthMetricsAccumulator::add, py::arg("metrics"), "Adds metrics computed elsewhere.")
        .def("mean", &DepthMetricsAccumulator::mean,
             "Per-image mean of every metric and of the scale; valid_pixels is the total. Raises "
             "tstdepth.Error when nothing was added.")
        .def("count", &DepthMetricsAccumulator::count, "Images added.")
        .def("per_image", &DepthMetricsAccumulator::perImage, "The DepthMetrics of each image, in order.")
        .def("reset", &DepthMetricsAccumulator::reset, "Forgets every image.")
        .def_property_readonly("protocol",
                               [](const DepthMetricsAccumulator& self) { return (int)self.protocol(); })
        .def_property_readonly("median_scaling", &DepthMetricsAccumulator::medianScaling);
}

}  // namespace

void bindEvaluation(py::module_& m)
{
    m.attr("EVAL_NONE") = (int)cv::tstdepth::EVAL_NONE;
    m.attr("EVAL_NYU") = (int)cv::tstdepth::EVAL_NYU;
    m.attr("EVAL_KITTI_GARG") = (int)cv::tstdepth::EVAL_KITTI_GARG;
    m.attr("EVAL_KITTI_EIGEN") = (int)cv::tstdepth::EVAL_KITTI_EIGEN;

    bindMetrics(m);
    bindAccumulator(m);

    m.def("evaluate_depth", &evaluateDepth, py::arg("pred"), py::arg("gt"),
          py::arg("protocol") = (int)cv::tstdepth::EVAL_NONE, py::arg("mask") = py::none(),
          py::arg("median_scaling") = false,
          "Evaluates one predicted depth map against its ground truth (doc/evaluation.md).\n\n"
          "pred: float32 / float64 HxW in metres, any size (resized bilinearly to gt's).\n"
          "gt: float32 / float64 HxW in metres; 0 = no measurement.\n"
          "protocol: EVAL_NONE (no crop, gt > 1e-3 m), EVAL_NYU (Eigen crop of 480x640, < 10 m), "
          "EVAL_KITTI_GARG or EVAL_KITTI_EIGEN (< 80 m).\n"
          "mask: optional uint8 / bool HxW of gt's size; zero pixels are left out.\n"
          "median_scaling: multiply pred by median(gt) / median(pred) first.\n"
          "Returns DepthMetrics. Raises tstdepth.Error if no pixel is valid.");
}

}  // namespace tstdepth_python
