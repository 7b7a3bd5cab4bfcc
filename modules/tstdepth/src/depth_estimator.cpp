// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// DepthEstimator: image in, metric depth out, through an exported TST model in cv::dnn.
#include "precomp.hpp"
#include "layers/precision_switch.hpp"
#include "onnx_dnn_import.hpp"
#include "onnx_metadata.hpp"
#include "image_preprocessing.hpp"

#include <opencv2/imgproc.hpp>
#include <functional>
#include <mutex>
#include <sys/stat.h>
#include <unistd.h>

namespace cv { namespace tstdepth {

DepthEstimator::~DepthEstimator() {}

namespace {

Scalar parseTriple(const std::string& text, const Scalar& fallback, const char* key)
{
    if (text.empty())
        return fallback;
    double a, b, c;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf", &a, &b, &c) != 3)
        CV_Error(Error::StsParseError, format("model metadata %s = '%s' is not three comma-separated "
                                              "numbers",
                                              key, text.c_str()));
    return Scalar(a, b, c);
}

// NYU Depth V2's Kinect (fx 518.8579, fy 519.4696 at 640x480): the camera of models exported
// before the focal metadata existed (all were trained on NYU-camera frames).
const double kNyuFocalXPerWidth = 518.8579 / 640.0, kNyuFocalYPerHeight = 519.4696 / 480.0;

double parsePositive(const std::string& text, double fallback, const char* key)
{
    if (text.empty())
        return fallback;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(v > 0) || !std::isfinite(v))
        CV_Error(Error::StsParseError,
                 format("model metadata %s = '%s' is not a positive number", key, text.c_str()));
    return v;
}

void checkModelFile(const std::string& path)
{
    struct stat st;
    if (path.empty())
        CV_Error(Error::StsBadArg, "DepthEstimator: no model path given (e.g. models/tst.onnx)");
    if (stat(path.c_str(), &st) != 0)
        CV_Error(Error::StsObjectNotFound,
                 format("DepthEstimator: model file '%s' does not exist", path.c_str()));
    if (!S_ISREG(st.st_mode))
        CV_Error(Error::StsBadArg, format("DepthEstimator: model path '%s' is not a regular file "
                                          "(a directory?)",
                                          path.c_str()));
}

// readModel(), also returning the metadata it read on the way.
dnn::Net loadModel(const String& modelPath, std::map<std::string, std::string>* metadata)
{
    checkModelFile(modelPath);
    const std::string bytes = readModelFileBytes(modelPath);
    std::map<std::string, std::string> meta = readOnnxMetadataFromBytes(bytes, modelPath);  // also validates
    registerLayers();
    dnn::Net net;
    try
    {
        const std::string forDnn = moveModuleOpsToDefaultDomain(bytes, modelPath);
        net = dnn::readNetFromONNX(forDnn.data(), forDnn.size());
    }
    catch (const cv::Exception& e)
    {
        CV_Error(Error::StsParseError, format("DepthEstimator: cv::dnn could not import '%s' (is it "
                                              "a TST model exported by tools/export_onnx.py --form dnn?): %s",
                                              modelPath.c_str(), e.what()));
    }
    catch (const std::exception& e)  // e.g. std::bad_alloc / length_error from the protobuf parser
    {
        CV_Error(Error::StsParseError,
                 format("DepthEstimator: cv::dnn could not import '%s': %s", modelPath.c_str(), e.what()));
    }
    if (net.empty())
        CV_Error(Error::StsParseError, format("DepthEstimator: '%s' holds no network", modelPath.c_str()));
    if (metadata)
        *metadata = std::move(meta);
    return net;
}

class DepthEstimatorImpl CV_FINAL : public DepthEstimator
{
public:
    DepthEstimatorImpl(const String& modelPath, const Params& requested)
    {
        net_ = loadModel(modelPath, &metadata_);
        init(requested);
    }

    DepthEstimatorImpl(const dnn::Net& net, const Params& requested) : net_(net)
    {
        if (net_.empty())
            CV_Error(Error::StsBadArg, "DepthEstimator: the network is empty");
        init(requested);
    }

    void estimate(InputArray image, OutputArray depth) CV_OVERRIDE
    {
        const Mat img = image.getMat();
        std::lock_guard<std::mutex> lock(mutex_);
        // The depth is resized straight into the caller's Mat: no full-size temporary.
        run(std::vector<Mat>{img}, [&](size_t, const Mat& netDepth) { finish(netDepth, img.size(), depth); });
    }

    void estimateBatch(InputArrayOfArrays images, OutputArrayOfArrays depths) CV_OVERRIDE
    {
        std::vector<Mat> in;
        images.getMatVector(in);
        if (in.empty())
            CV_Error(Error::StsBadArg, "DepthEstimator::estimateBatch: no images given");
        std::lock_guard<std::mutex> lock(mutex_);
        std::vector<Mat> out(in.size());
        run(in, [&](size_t i, const Mat& netDepth) { finish(netDepth, in[i].size(), out[i]); });
        depths.create((int)out.size(), 1, CV_32F);
        for (size_t i = 0; i < out.size(); i++)
        {
            depths.create(out[i].size(), CV_32F, (int)i);
            out[i].copyTo(depths.getMatRef((int)i));
        }
    }

    Params getParams() const CV_OVERRIDE { return params_; }

    Size getNetworkInputSize(Size imageSize) const CV_OVERRIDE { return networkPlacement(imageSize).first; }

    double getModelMaxDepth() const CV_OVERRIDE { return modelMaxDepth_; }
    String getMetadata(const String& key) const CV_OVERRIDE
    {
        auto it = metadata_.find(key);
        return it == metadata_.end() ? String() : it->second;
    }
    void getLastTimings(double& forwardMs, double& totalMs) const CV_OVERRIDE
    {
        std::lock_guard<std::mutex> lock(mutex_);
        forwardMs = lastForwardMs_;
        totalMs = lastTotalMs_;
    }

private:
    /* The network input size for an image, and where the image sits in it. Without fx: inputSize,
       all of it. With fx: the image is scaled so that its focal lengths become the model's at
       inputSize; an axis that then falls short of inputSize (a narrower field of view than the
       training camera's) is padded by reflection to inputSize, centred, because a network trained
       at two pixel scales of one field of view reads the frame's extent as that field of view
       (doc/evaluation.md, "Intrinsics": run unpadded at the smaller size, such a network puts
       everything too near). A wider field of view runs at the larger size, all of it image. */
    std::pair<Size, Rect> networkPlacement(Size imageSize) const
    {
        if (params_.fx <= 0)
            return {params_.inputSize, Rect(Point(), params_.inputSize)};
        if (imageSize.width < 1 || imageSize.height < 1)
            CV_Error(Error::StsBadArg, format("DepthEstimator::getNetworkInputSize: image size %dx%d (WxH) "
                                              "must be positive",
                                              imageSize.width, imageSize.height));
        const double fy = params_.fy > 0 ? params_.fy : params_.fx;
        const double sx = focalPerSize_[0] * params_.inputSize.width / params_.fx;
        const double sy = focalPerSize_[1] * params_.inputSize.height / fy;
        const Size s(std::max(1, (int)std::lround(imageSize.width * sx)),
                     std::max(1, (int)std::lround(imageSize.height * sy)));
        if (s.width < 16 || s.height < 16 || (double)s.width * s.height > 4096.0 * 4096.0)
            CV_Error(
                Error::StsOutOfRange,
                format(
                    "DepthEstimator: with Params::fx = %g, fy = %g a %dx%d image maps to "
                    "%dx%d pixels at the model's focal length (%.1f px at inputSize %dx%d), outside "
                    "16x16 .. 4096x4096; check the focal lengths (pixels of the image given to estimate())",
                    params_.fx, fy, imageSize.width, imageSize.height, s.width, s.height,
                    focalPerSize_[0] * params_.inputSize.width, params_.inputSize.width,
                    params_.inputSize.height));
        const Size net(std::max(s.width, params_.inputSize.width),
                       std::max(s.height, params_.inputSize.height));
        return {net, Rect(Point((net.width - s.width) / 2, (net.height - s.height) / 2), s)};
    }

    void init(const Params& requested)
    {
        params_ = requested;
        if (params_.inputSize == Size())
        {
            int h = 480, w = 640;
            const String stored = getMetadata("tstdepth.input_size");
            if (!stored.empty() && (std::sscanf(stored.c_str(), "%dx%d", &h, &w) != 2 || h <= 0 || w <= 0))
                CV_Error(Error::StsParseError,
                         "model metadata tstdepth.input_size = '" + stored + "' is not HxW");
            params_.inputSize = Size(w, h);
        }
        if (params_.inputSize.width < 1 || params_.inputSize.height < 1)
            CV_Error(Error::StsBadArg,
                     format("DepthEstimator::Params::inputSize must be positive, "
                            "got %dx%d (width x height); leave it empty for the model's own size",
                            params_.inputSize.width, params_.inputSize.height));
        // cv::dnn counts a blob's elements in int: TST's attention maps (tokens^2 per head) pass
        // 2^31 a little above 4096x4096, where the count may wrap instead of failing. Stay below.
        if ((double)params_.inputSize.width * params_.inputSize.height > 4096.0 * 4096.0)
            CV_Error(Error::StsOutOfRange,
                     format("DepthEstimator::Params::inputSize %dx%d (WxH) is "
                            "larger than 4096x4096 pixels, the most cv::dnn can size safely; the network "
                            "is trained at 640x480 (any image size is still accepted by estimate())",
                            params_.inputSize.width, params_.inputSize.height));
        if (params_.mean[0] < 0)
            params_.mean =
                parseTriple(getMetadata("tstdepth.mean"), Scalar(0.485, 0.456, 0.406), "tstdepth.mean");
        if (params_.std[0] < 0)
            params_.std =
                parseTriple(getMetadata("tstdepth.std"), Scalar(0.229, 0.224, 0.225), "tstdepth.std");
        for (int c = 0; c < 3; c++)
            if (!(params_.std[c] > 0))
                CV_Error(Error::StsBadArg,
                         format("DepthEstimator::Params::std[%d] = %g must be > 0", c, params_.std[c]));
        if (params_.interpolation != INTER_LINEAR && params_.interpolation != INTER_NEAREST)
            CV_Error(Error::StsBadArg,
                     "DepthEstimator::Params::interpolation must be INTER_LINEAR or INTER_NEAREST");
        if (!(params_.fx >= 0) || !(params_.fy >= 0) || !std::isfinite(params_.fx) ||
            !std::isfinite(params_.fy))
            CV_Error(Error::StsBadArg,
                     format("DepthEstimator::Params::fx = %g, fy = %g: focal lengths are pixels > 0 "
                            "(or 0: the model's own camera)",
                            params_.fx, params_.fy));
        if (params_.fy > 0 && params_.fx <= 0)
            CV_Error(Error::StsBadArg,
                     "DepthEstimator::Params::fy is set but fx is not: give fx (and fy if it differs)");
        focalPerSize_[0] = parsePositive(getMetadata("tstdepth.focal_x_per_width"), kNyuFocalXPerWidth,
                                         "tstdepth.focal_x_per_width");
        focalPerSize_[1] = parsePositive(getMetadata("tstdepth.focal_y_per_height"), kNyuFocalYPerHeight,
                                         "tstdepth.focal_y_per_height");
        const String maxDepth = getMetadata("tstdepth.max_depth");
        modelMaxDepth_ = maxDepth.empty() ? 0.0 : std::atof(maxDepth.c_str());

        net_.setPreferableBackend(params_.backend);
        net_.setPreferableTarget(params_.target);
        checkPrecision(params_.precision, "DepthEstimator::Params::precision");
        setPrecision(net_, params_.precision);
        checkIsDepthNetwork();
    }

    // A depth network maps N x 3 x H x W to N x 1 x H x W; anything else is the wrong model.
    void checkIsDepthNetwork()
    {
        const std::vector<int> outs = net_.getUnconnectedOutLayers();
        if (outs.size() != 1)
            CV_Error(Error::StsBadArg, format("DepthEstimator: the model has %d outputs; a TST depth "
                                              "model has exactly one",
                                              (int)outs.size()));
        const Size s = params_.inputSize;
        std::vector<dnn::MatShape> in, out;
        try
        {
            net_.getLayerShapes(dnn::shape(1, 3, s.height, s.width), outs[0], in, out);
        }
        catch (const cv::Exception& e)
        {
            CV_Error(Error::StsBadArg,
                     format("DepthEstimator: the model does not accept a 1x3x%dx%d "
                            "image tensor; is it a TST depth model, and is the input size sane? (%s)",
                            s.height, s.width, e.what()));
        }
        if (out.size() != 1 || out[0] != dnn::shape(1, 1, s.height, s.width))
            CV_Error(Error::StsBadArg,
                     format("DepthEstimator: the model maps a 1x3x%dx%d image to %s, "
                            "not to a 1x1x%dx%d depth map; is it a TST depth model?",
                            s.height, s.width, out.empty() ? "nothing" : dnn::toString(out[0]).c_str(),
                            s.height, s.width));
        checkMemoryFits(s);
        checkedSize_ = s;
    }

    // The network's buffers grow with Params::inputSize (the attention maps quadratically in the
    // token count): refuse a size whose buffers cannot fit in this machine's RAM, rather than
    // letting the first estimate() be killed by the OOM killer. cv::dnn's estimate sums every
    // blob without reuse, so it is an upper bound (about 2x the real peak at 480x640).
    void checkMemoryFits(const Size& s)
    {
        size_t weights = 0, blobs = 0;
        try
        {
            net_.getMemoryConsumption(dnn::shape(1, 3, s.height, s.width), weights, blobs);
        }
        catch (const cv::Exception& e)
        {
            CV_Error(Error::StsOutOfRange,
                     format("DepthEstimator: network input size %dx%d (WxH) is "
                            "too large for cv::dnn to size its buffers (%s); use a smaller Params::inputSize",
                            s.width, s.height, e.what()));
        }
        const double physical = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
        const double need = (double)weights + (double)blobs;
        if (physical > 0 && need > physical)
            CV_Error(Error::StsNoMem,
                     format("DepthEstimator: at network input size %dx%d (WxH) the "
                            "network's buffers need up to %.1f GB (cv::dnn's estimate), more than this "
                            "machine's %.1f GB of RAM; use a smaller Params::inputSize (e.g. 640x480)",
                            s.width, s.height, need / 1e9, physical / 1e9));
    }

    // The network's depth of one image (netSize) -> the image's size, clamped, in place in `dst`.
    void finish(const Mat& netDepth, const Size& imageSize, OutputArray dst) const
    {
        // At the network's size the clamp makes the copy (one pass fewer than copy, then clamp).
        Mat src = netDepth;
        const bool clamp = params_.maxDepth > 0 || params_.minDepth > 0;
        if (netDepth.size() != imageSize || !clamp)
        {
            resize(netDepth, dst, imageSize, 0, 0, params_.interpolation);  // a copy at equal size
            src = dst.getMat();
        }
        if (!clamp)
            return;
        if (params_.maxDepth > 0)
        {
            cv::min(src, params_.maxDepth, dst);
            src = dst.getMat();
        }
        cv::max(src, params_.minDepth, dst);
    }

    void run(const std::vector<Mat>& images, const std::function<void(size_t, const Mat&)>& sink)
    {
        const int64 t0 = getTickCount();
        // normalised RGB planes at the network size, straight into the blob; the blob and the
        // buffers are members, so that their memory is reused from frame to frame (see toNetworkInput)
        const std::pair<Size, Rect> placement = networkPlacement(images[0].size());
        const Size netSize = placement.first;
        const Rect content = placement.second;
        for (size_t i = 1; i < images.size(); i++)
            if (params_.fx > 0 && images[i].size() != images[0].size())
                CV_Error(Error::StsBadArg,
                         format("DepthEstimator::estimateBatch: with Params::fx (one camera) all "
                                "images must have the same size; image %d is %dx%d, image 0 %dx%d",
                                (int)i, images[i].cols, images[i].rows, images[0].cols, images[0].rows));
        if (netSize != checkedSize_)
        {
            checkMemoryFits(netSize);
            checkedSize_ = netSize;
        }
        const int blobShape[4] = {(int)images.size(), 3, netSize.height, netSize.width};
        blob_.create(4, blobShape, CV_32F);
        const bool padded = content.size() != netSize;
        if (padded)
            padWork_.create(3 * content.height, content.width, CV_32F);
        for (size_t i = 0; i < images.size(); i++)
        {
            float* planes = blob_.ptr<float>((int)i);
            toNetworkInput(images[i], content.size(), params_.mean, params_.std, format("image %d", (int)i),
                           buffers_, padded ? padWork_.ptr<float>() : planes);
            for (int c = 0; padded && c < 3; c++)
            {
                Mat dst(netSize, CV_32F, planes + (size_t)c * netSize.area());
                // BORDER_ISOLATED: a plane is a row range of padWork_, and copyMakeBorder would
                // otherwise take its border from the neighbouring planes' rows
                copyMakeBorder(padWork_.rowRange(c * content.height, (c + 1) * content.height), dst,
                               content.y, netSize.height - content.br().y, content.x,
                               netSize.width - content.br().x, BORDER_REFLECT_101 | BORDER_ISOLATED);
            }
        }

        net_.setInput(blob_);
        const int64 t1 = getTickCount();
        Mat out = net_.forward();  // a view that the next forward overwrites: copied below
        if (params_.flipAverage)
            out = averageWithMirror(out);
        lastForwardMs_ = (getTickCount() - t1) * 1000.0 / getTickFrequency();

        if (out.dims != 4 || out.size[0] != (int)images.size() || out.size[1] != 1 || out.type() != CV_32F)
            CV_Error(Error::StsInternal,
                     format("DepthEstimator: the network returned %s (type %d) "
                            "for %d images; expected N x 1 x H x W float",
                            dnn::toString(dnn::shape(out)).c_str(), out.type(), (int)images.size()));
        const Size outSize(out.size[3], out.size[2]);
        if (outSize != netSize)
            CV_Error(Error::StsInternal,
                     format("DepthEstimator: the network returned a %dx%d depth map for "
                            "a %dx%d input",
                            outSize.width, outSize.height, netSize.width, netSize.height));
        for (size_t i = 0; i < images.size(); i++)
            sink(i, Mat(outSize, CV_32F, (void*)out.ptr<float>((int)i))(content));
        lastTotalMs_ = (getTickCount() - t0) * 1000.0 / getTickFrequency();
    }

    /* Params::flipAverage: the network again on the mirrored input (blob_ flipped in place, plane
       by plane), its depth mirrored back and averaged with `out`, the first forward's. Returns
       flipSum_, which holds the average. */
    Mat averageWithMirror(const Mat& out)
    {
        out.copyTo(flipSum_);
        flipPlanes(blob_);
        net_.setInput(blob_);
        Mat mirrored = net_.forward();
        flipPlanes(mirrored);
        if (mirrored.size != flipSum_.size || mirrored.type() != flipSum_.type())
            CV_Error(Error::StsInternal, "DepthEstimator: the network returned another shape for the "
                                         "mirrored input");
        addWeighted(flipSum_, 0.5, mirrored, 0.5, 0.0, flipSum_);
        return flipSum_;
    }

    // Mirrors every H x W plane of an N x C x H x W float blob left to right, in place: the blob
    // seen as N*C*H rows of W, each row mirrored.
    static void flipPlanes(Mat& blob)
    {
        CV_Assert(blob.dims == 4 && blob.type() == CV_32F && blob.isContinuous());
        Mat rows(blob.size[0] * blob.size[1] * blob.size[2], blob.size[3], CV_32F, blob.ptr<float>());
        flip(rows, rows, 1);
    }

    mutable std::mutex mutex_;  // estimate() / estimateBatch() may be called from several threads
    PreprocessingBuffers buffers_;  // run()'s preprocessing buffers, under mutex_
    Mat blob_;
    Mat padWork_;  // with Params::fx and a narrow field of view: the image's planes before padding
    Mat flipSum_;  // with Params::flipAverage: the averaged depth of the image and its mirror
    dnn::Net net_;
    Params params_;
    Vec2d focalPerSize_;  // the training camera's fx / width, fy / height
    Size checkedSize_;  // the last network input size checkMemoryFits() accepted
    std::map<std::string, std::string> metadata_;
    double modelMaxDepth_ = 0;
    double lastForwardMs_ = 0, lastTotalMs_ = 0;
};

}  // namespace

dnn::Net readModel(const String& modelPath)
{
    return loadModel(modelPath, nullptr);
}

Ptr<DepthEstimator> DepthEstimator::create(const String& modelPath, const Params& params)
{
    return makePtr<DepthEstimatorImpl>(modelPath, params);
}

Ptr<DepthEstimator> DepthEstimator::create(const dnn::Net& net, const Params& params)
{
    return makePtr<DepthEstimatorImpl>(net, params);
}

}}  // namespace cv::tstdepth
