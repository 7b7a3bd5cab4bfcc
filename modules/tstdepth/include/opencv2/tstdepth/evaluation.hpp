// This file is part of the cv::tstdepth module (Token-Sharing Transformer monocular depth).
// It is subject to the license terms in the LICENSE file found in the top-level directory.
#ifndef OPENCV_TSTDEPTH_EVALUATION_HPP
#define OPENCV_TSTDEPTH_EVALUATION_HPP

#include <opencv2/core.hpp>

#include <vector>

namespace cv { namespace tstdepth {

//! @addtogroup tstdepth
//! @{

/** @brief Which evaluation protocol (crop, depth range, clamping) evaluateDepth() applies.

The exact definitions, with the pixel bounds, are in doc/evaluation.md:
- EVAL_NONE: no crop; valid ground truth is finite and > 1e-3 m; the prediction is clamped
  below at 1e-3 m (so that the log metrics stay finite) and is not capped.
- EVAL_NYU: Eigen crop of the 480x640 ground truth, rows 45..470 and cols 41..600 inclusive
  (BTS / GLPDepth); valid 1e-3 < gt < 10 m; prediction clamped to [1e-3, 10].
- EVAL_KITTI_GARG: Garg crop, rows [int(0.40810811 h), int(0.99189189 h)) and cols
  [int(0.03594771 w), int(0.96405229 w)); valid 1e-3 < gt < 80 m; prediction clamped to [1e-3, 80].
- EVAL_KITTI_EIGEN: Eigen crop, rows [int(0.3324324 h), int(0.91351351 h)) and cols
  [int(0.0359477 w), int(0.96405229 w)); range and clamping as EVAL_KITTI_GARG.
*/
enum EvalProtocol
{
    EVAL_NONE = 0,
    EVAL_NYU = 1,
    EVAL_KITTI_GARG = 2,
    EVAL_KITTI_EIGEN = 3
};

/** @brief Depth metrics of one image, or their per-image average over a dataset.

With d = prediction, g = ground truth over the N valid pixels:
delta_k = mean(max(d/g, g/d) < 1.25^k); absRel = mean(|d-g|/g); sqRel = mean((d-g)^2/g);
rmse = sqrt(mean((d-g)^2)); rmseLog = sqrt(mean((ln d - ln g)^2)); log10 = mean(|log10 d - log10 g|);
silog = 100 * sqrt(mean(e^2) - mean(e)^2) with e = ln d - ln g (the BTS / GLPDepth evaluation form,
no lambda, times 100).
*/
struct CV_EXPORTS_W_SIMPLE DepthMetrics
{
    CV_PROP_RW double delta1 = 0;
    CV_PROP_RW double delta2 = 0;
    CV_PROP_RW double delta3 = 0;
    CV_PROP_RW double absRel = 0;
    CV_PROP_RW double sqRel = 0;
    CV_PROP_RW double rmse = 0;
    CV_PROP_RW double rmseLog = 0;
    CV_PROP_RW double log10 = 0;
    CV_PROP_RW double silog = 0;
    //! Pixels that entered the metrics (summed over images for an average).
    CV_PROP_RW int64 validPixels = 0;
    /** Factor the prediction was multiplied by before evaluation: median(gt) / median(pred) with
        median scaling, else 1. For an average: the mean of the per-image factors. */
    CV_PROP_RW double scale = 1;
};

/** @brief The crop a protocol evaluates on, for ground truth of the given size.
EVAL_NONE returns the whole image. EVAL_NYU requires a 480x640 ground truth (its crop is defined in
pixels on that size) and throws otherwise. */
CV_EXPORTS_W Rect getEvalCrop(EvalProtocol protocol, Size gtSize);

/** @brief The protocol's valid ground-truth range (minDepth, maxDepth), exclusive at both ends,
which is also the range the prediction is clamped to. maxDepth is +inf for EVAL_NONE. */
CV_EXPORTS_W void getEvalDepthRange(EvalProtocol protocol, CV_OUT double& minDepth, CV_OUT double& maxDepth);

/** @brief The pixels a protocol evaluates: inside the crop, ground truth finite and inside the
range, and mask non-zero where a mask is given.
@param gt CV_32FC1 (or CV_64FC1) ground-truth depth in metres; 0 / negative / NaN = no measurement.
@param protocol see EvalProtocol.
@param valid CV_8UC1 of gt's size, 255 where evaluated.
@param mask optional CV_8UC1 of gt's size; zero pixels are left out.
*/
CV_EXPORTS_W void getEvalMask(InputArray gt, EvalProtocol protocol, OutputArray valid,
                              InputArray mask = noArray());

/** @brief Evaluates one predicted depth map against its ground truth.

Steps, in this order (doc/evaluation.md): the prediction is resized bilinearly (INTER_LINEAR) to the
ground truth's size if it differs; the valid pixels are selected (getEvalMask); with medianScaling
the prediction is multiplied by median(gt) / median(pred) over those pixels; non-finite predictions
become the range's ends (NaN -> min, +inf -> max) and the prediction is clamped to the range; the
metrics are computed in double precision over the valid pixels.

@param pred CV_32FC1 or CV_64FC1 predicted depth in metres, any size (it is resized to gt's).
@param gt CV_32FC1 or CV_64FC1 ground-truth depth in metres; 0 = no measurement.
@param protocol crop and range, see EvalProtocol.
@param mask optional CV_8UC1 of gt's size; zero pixels are not evaluated.
@param medianScaling scale the prediction by median(gt)/median(pred) first (for predictions known
       only up to scale); off for the paper's metric-depth numbers.
Throws cv::Exception if no pixel is valid, or on wrong types / sizes.
*/
CV_EXPORTS_W DepthMetrics evaluateDepth(InputArray pred, InputArray gt, EvalProtocol protocol = EVAL_NONE,
                                        InputArray mask = noArray(), bool medianScaling = false);

/** @brief Aggregates metrics over a dataset as the paper's protocol does: every image's metrics
are computed on its own and the dataset's metrics are the plain mean over images (the BTS /
GLPDepth convention; images with more valid pixels do not weigh more).
*/
class CV_EXPORTS_W DepthMetricsAccumulator
{
public:
    CV_WRAP explicit DepthMetricsAccumulator(EvalProtocol protocol = EVAL_NONE, bool medianScaling = false);

    //! evaluateDepth() with this accumulator's settings; the result is added and returned.
    CV_WRAP DepthMetrics evaluate(InputArray pred, InputArray gt, InputArray mask = noArray());
    //! Adds metrics computed elsewhere (e.g. read back from a per-image CSV).
    CV_WRAP void add(const DepthMetrics& metrics);
    //! Per-image mean of every metric and of the scale; validPixels is the total. Throws if empty.
    CV_WRAP DepthMetrics mean() const;
    CV_WRAP int count() const;
    CV_WRAP std::vector<DepthMetrics> perImage() const;
    CV_WRAP void reset();

    CV_WRAP EvalProtocol protocol() const { return protocol_; }
    CV_WRAP bool medianScaling() const { return medianScaling_; }

private:
    EvalProtocol protocol_;
    bool medianScaling_;
    std::vector<DepthMetrics> images_;
};

//! @}

}}  // namespace cv::tstdepth

#endif
