// This file is part of the cv::tstdepth module (Token-Sharing Transformer monocular depth).
// It is subject to the license terms in the LICENSE file found in the top-level directory.
#ifndef OPENCV_TSTDEPTH_DEPTH_ESTIMATOR_HPP
#define OPENCV_TSTDEPTH_DEPTH_ESTIMATOR_HPP

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include "opencv2/tstdepth/layers.hpp"

namespace cv { namespace tstdepth {

//! @addtogroup tstdepth
//! @{

/** @brief Metric depth from one image with an exported TST / TST-S model (cv::dnn form).

Shaped like dnn_superres: create it from a model file, then call estimate() on images of any size.
Preprocessing (conversion to 8-bit RGB, resize to the network size, ImageNet normalisation) and
postprocessing (bilinear resize of the depth back to the image size) happen inside.

Thread safety: estimate(), estimateBatch() and getLastTimings() may be called on one estimator
from several threads at once: an internal mutex serialises them (cv::dnn::Net keeps per-forward
state), so a shared estimator gives the same results as one thread but no speed-up. For parallel
throughput give each thread its own estimator; estimators are independent of each other. The
create(const dnn::Net&) variant uses the caller's network: do not run that network elsewhere.
Inside a forward the module's layers use cv::getNumThreads() threads of their own pool
(cv::setNumThreads(1) or 0 makes them serial); a forward that starts while another holds the pool
runs its layers on its own thread.

Limits (doc/reliability.md): images of at most 2^27 pixels (134 MP); shrinking to the network
size works in strips, so the working memory is the depth map itself plus about
rows x inputSize.width floats, not a float copy of the image.
*/
class CV_EXPORTS_W DepthEstimator
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params() {}
        /** Network input size (width x height). Size() = the size stored in the model's metadata
            (tstdepth.input_size), or 640x480 if the model has none. Any size works: the exported
            model serves every size; multiples of 32 avoid rounding of the token grid. */
        CV_PROP_RW Size inputSize;
        /** RGB mean and std (in [0, 1] units) of the normalisation. Negative = from the model's
            metadata (tstdepth.mean / tstdepth.std), or ImageNet's if the model has none. */
        CV_PROP_RW Scalar mean = Scalar::all(-1);
        CV_PROP_RW Scalar std = Scalar::all(-1);
        /** If > 0, the output is clamped to [minDepth, maxDepth] metres. The network's own range
            is (0, max_depth) via its sigmoid * max_depth head. */
        CV_PROP_RW double minDepth = 0;
        CV_PROP_RW double maxDepth = 0;
        //! Interpolation of the depth back to the image size: INTER_LINEAR or INTER_NEAREST.
        CV_PROP_RW int interpolation = INTER_LINEAR;
        /** The arithmetic of the module's layers: PRECISION_FP32 (default), PRECISION_BF16
            (layers.hpp: the convolutions' GEMMs in bfloat16, 1.1-1.24x faster here on AVX512-BF16)
            or PRECISION_INT8 (the 1x1 and im2col GEMMs in int8 on AVX512-VNNI); create() throws
            where isPrecisionSupported() is false. Measured: doc/custom_ops.md. */
        CV_PROP_RW int precision = PRECISION_FP32;
        /** The camera's focal lengths in pixels of the images given to estimate() (fy <= 0: fy = fx;
            from a camera matrix: fx = K(0,0), fy = K(1,1)). A monocular network judges distance by
            the apparent size of things, so its metric scale holds only for the field of view it
            was trained with (the model's tstdepth.focal_x_per_width / _y_per_height metadata; NYU
            Depth V2's Kinect, fx = 0.8107 x width, for models without it).
            0 (default): the image is assumed to come from that camera and is resized to inputSize
            whatever its aspect ratio.
            > 0: the image is resized so that its focal lengths become the model's at inputSize
            (focal_x_per_width x inputSize.width pixels); where it then falls short of inputSize
            (a narrower field of view than the model's) it is padded up to inputSize by reflecting
            it, centred, and where it is larger the network runs at the larger size (see
            getNetworkInputSize()); the depth of the image's own pixels comes back at the image's
            size: metric depth for any lens, and an image of another aspect ratio is not squashed. */
        CV_PROP_RW double fx = 0;
        CV_PROP_RW double fy = 0;
        /** GLPDepth's test-time flip: the network also runs on the mirrored image, and the two
            depths (the second mirrored back) are averaged. Twice the forward time; the accuracy
            it buys is measured in doc/evaluation.md ("Mirror averaging"). */
        CV_PROP_RW bool flipAverage = false;
        CV_PROP_RW int backend = dnn::DNN_BACKEND_OPENCV;
        CV_PROP_RW int target = dnn::DNN_TARGET_CPU;
    };

    /** @brief Loads a model. Throws cv::Exception if the file is missing, is not an ONNX model, or
    is not a TST depth model (one input N x 3 x H x W, one output N x 1 x H x W). */
    CV_WRAP static Ptr<DepthEstimator> create(const String& modelPath, const Params& params = Params());

    /** @brief Wraps a network that is already loaded (no model metadata: the defaults of Params
    apply). The network is used, not copied: do not run it elsewhere at the same time. */
    static Ptr<DepthEstimator> create(const dnn::Net& net, const Params& params = Params());

    virtual ~DepthEstimator();

    /** @brief Estimates metric depth.
    @param image 8-bit or 16-bit, 1 (gray), 3 (BGR) or 4 (BGRA) channels, or 32-bit float in
           [0, 1] (values outside [-0.01, 1.01], NaN or Inf are rejected); 2x2 up to 2^27 pixels.
           Anything else throws cv::Exception.
    @param depth CV_32FC1 depth in metres, the size of the image.
    */
    CV_WRAP virtual void estimate(InputArray image, OutputArray depth) = 0;

    /** @brief Batch version: one forward for all images (each may have its own size). */
    CV_WRAP virtual void estimateBatch(InputArrayOfArrays images, OutputArrayOfArrays depths) = 0;

    //! The parameters in effect (with the defaults resolved from the model).
    CV_WRAP virtual Params getParams() const = 0;
    /** @brief The network input size (width x height) estimate() uses for an image of this size:
    Params::inputSize, or with Params::fx the size that gives the image the model's focal length,
    padded up to Params::inputSize on an axis where it is smaller.
    Throws cv::Exception where that size is out of the range the network can run. */
    CV_WRAP virtual Size getNetworkInputSize(Size imageSize) const = 0;
    /** The network's own depth range: depth = sigmoid(.) * maxDepth (tstdepth.max_depth metadata);
        a model with a pixel-scale calibration (tstdepth.output_gain, tstdepth.width_exponent
        metadata; tools/calibrate_scale.py) multiplies that by gain * (width / 320) ^ exponent. */
    CV_WRAP virtual double getModelMaxDepth() const = 0;
    //! A metadata value stored in the model by tools/export_onnx.py ("" if absent), e.g. "tstdepth.variant".
    CV_WRAP virtual String getMetadata(const String& key) const = 0;
    /** @brief Time of the last estimate() in milliseconds: the network forward alone, and total. */
    CV_WRAP virtual void getLastTimings(CV_OUT double& forwardMs, CV_OUT double& totalMs) const = 0;
};

/** @brief Reads a model file into a cv::dnn::Net, safely: checks that the file exists, is a
well-formed ONNX model (protobuf bounds, every tensor holding the data its dims declare, every node
input defined) before cv::dnn's importer sees it (OpenCV 4.6's importer can read past a buffer or
dereference null on malformed files), and registers the custom layers. Use it instead of
cv::dnn::readNetFromONNX() for files you did not export yourself. Throws cv::Exception naming the
file. DepthEstimator::create(path) goes through it. */
CV_EXPORTS_W dnn::Net readModel(const String& modelPath);

/** @brief Colour-codes a depth map for display (near = warm with COLORMAP_TURBO).
@param depth CV_32FC1 depth in metres; 0, negative and non-finite values are invalid (black).
@param bgr CV_8UC3 result.
@param minDepth, maxDepth range mapped to the colormap; 0 = the valid depths' 2nd / 98th percentile.
@param colormap a cv::ColormapTypes value.
*/
CV_EXPORTS_W void colorizeDepth(InputArray depth, OutputArray bgr, double minDepth = 0, double maxDepth = 0,
                                int colormap = COLORMAP_TURBO);

/** @brief Back-projects a depth map to 3-D points in the camera frame (x right, y down, z forward).
@param depth CV_32FC1 depth in metres (z along the optical axis, as TST predicts).
@param cameraMatrix 3x3 intrinsics [fx 0 cx; 0 fy cy; 0 0 1].
@param xyz CV_32FC3 of the depth's size; invalid depth (<= 0, NaN) gives NaN points.
*/
CV_EXPORTS_W void depthToPointCloud(InputArray depth, InputArray cameraMatrix, OutputArray xyz);

/** @brief Writes the valid points of an xyz map (CV_32FC3) as an ASCII PLY file, with colours
from a same-size CV_8UC3 BGR image if given. Throws if the file cannot be written. */
CV_EXPORTS_W void writePointCloudPLY(const String& path, InputArray xyz, InputArray bgr = noArray());

//! @}

}}  // namespace cv::tstdepth

#endif
