// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The protocols' crops and depth ranges (doc/evaluation.md §1). The constants are those of the
// BTS / GLPDepth / Monodepth2 evaluation scripts the paper follows, so that numbers compare.
#include "../precomp.hpp"
#include "opencv2/tstdepth/evaluation.hpp"

#include <cmath>
#include <limits>

namespace cv { namespace tstdepth {

namespace {

// Python's int() of a positive float, as the reference scripts compute the KITTI crops.
int truncatedFraction(double fraction, int extent)
{
    return (int)std::floor(fraction * extent);
}

Rect fractionalCrop(Size s, double r0, double r1, double c0, double c1)
{
    const int y0 = truncatedFraction(r0, s.height), y1 = truncatedFraction(r1, s.height);
    const int x0 = truncatedFraction(c0, s.width), x1 = truncatedFraction(c1, s.width);
    return Rect(x0, y0, x1 - x0, y1 - y0);
}

void checkProtocol(EvalProtocol protocol)
{
    if (protocol != EVAL_NONE && protocol != EVAL_NYU && protocol != EVAL_KITTI_GARG &&
        protocol != EVAL_KITTI_EIGEN)
        CV_Error(Error::StsOutOfRange, format("Unknown EvalProtocol %d: use EVAL_NONE, EVAL_NYU, "
                                              "EVAL_KITTI_GARG or EVAL_KITTI_EIGEN",
                                              (int)protocol));
}

}  // namespace

Rect getEvalCrop(EvalProtocol protocol, Size gtSize)
{
    checkProtocol(protocol);
    CV_Assert(gtSize.width > 0 && gtSize.height > 0);
    switch (protocol)
    {
    case EVAL_NYU:
        // BTS: eval_mask[45:471, 41:601] on the 480x640 ground truth. The crop removes the white
        // border that the NYU toolbox's projection leaves; it means nothing at other sizes.
        if (gtSize != Size(640, 480))
            CV_Error(
                Error::StsBadSize,
                format("EVAL_NYU's Eigen crop is defined on the 480x640 NYU ground truth, got %dx%d (HxW): "
                       "evaluate at the ground truth's full resolution (predictions are upsampled to it), "
                       "or use EVAL_NONE for resized / pre-cropped frames",
                       gtSize.height, gtSize.width));
        return Rect(41, 45, 600 - 41 + 1, 470 - 45 + 1);
    case EVAL_KITTI_GARG: return fractionalCrop(gtSize, 0.40810811, 0.99189189, 0.03594771, 0.96405229);
    case EVAL_KITTI_EIGEN: return fractionalCrop(gtSize, 0.3324324, 0.91351351, 0.0359477, 0.96405229);
    default: return Rect(Point(0, 0), gtSize);
    }
}

void getEvalDepthRange(EvalProtocol protocol, double& minDepth, double& maxDepth)
{
    checkProtocol(protocol);
    minDepth = 1e-3;
    switch (protocol)
    {
    case EVAL_NYU: maxDepth = 10.0; break;
    case EVAL_KITTI_GARG:
    case EVAL_KITTI_EIGEN: maxDepth = 80.0; break;
    default: maxDepth = std::numeric_limits<double>::infinity(); break;
    }
}

void getEvalMask(InputArray _gt, EvalProtocol protocol, OutputArray _valid, InputArray _mask)
{
    const Mat gt = _gt.getMat();
    if (gt.empty() || gt.channels() != 1 || (gt.depth() != CV_32F && gt.depth() != CV_64F) || gt.dims != 2)
        CV_Error(Error::StsBadArg, "Ground-truth depth must be a non-empty 2-D CV_32FC1 or CV_64FC1 "
                                   "map in metres (convert 16-bit depth with the dataset's scale first)");
    Mat mask;
    if (!_mask.empty())
    {
        mask = _mask.getMat();
        if (mask.type() != CV_8UC1 || mask.size() != gt.size())
            CV_Error(Error::StsBadArg, format("The evaluation mask must be CV_8UC1 of the ground "
                                              "truth's size %dx%d (HxW)",
                                              gt.rows, gt.cols));
    }
    const Rect crop = getEvalCrop(protocol, gt.size());
    double minDepth = 0, maxDepth = 0;
    getEvalDepthRange(protocol, minDepth, maxDepth);

    _valid.create(gt.size(), CV_8UC1);
    Mat valid = _valid.getMat();
    valid.setTo(Scalar::all(0));
    for (int y = crop.y; y < crop.y + crop.height; y++)
    {
        uchar* v = valid.ptr<uchar>(y);
        const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
        for (int x = crop.x; x < crop.x + crop.width; x++)
        {
            const double g = gt.depth() == CV_32F ? (double)gt.at<float>(y, x) : gt.at<double>(y, x);
            // NaN fails both comparisons, so missing measurements stored as NaN drop out too.
            if (g > minDepth && g < maxDepth && (!m || m[x]))
                v[x] = 255;
        }
    }
}

}}  // namespace cv::tstdepth
