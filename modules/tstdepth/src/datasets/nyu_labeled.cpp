// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// NYU Depth V2's official nyu_depth_v2_labeled.mat. MATLAB v7.3 files are HDF5 (after a 512-byte
// user block the HDF5 library skips), read here with OpenCV contrib's hdf module when the build
// found it (TSTDEPTH_HAVE_HDF); otherwise createNyuLabeled() says how to get it.
#include "../precomp.hpp"
#include "opencv2/tstdepth/datasets.hpp"
#include "../file_utils.hpp"

#include <climits>
#include <cmath>
#include <fstream>

#ifdef TSTDEPTH_HAVE_HDF
#include <opencv2/hdf.hpp>
#endif

namespace cv { namespace tstdepth {

bool haveNyuMatSupport()
{
#ifdef TSTDEPTH_HAVE_HDF
    return true;
#else
    return false;
#endif
}

#ifdef TSTDEPTH_HAVE_HDF
namespace {

class NyuLabeledDataset CV_FINAL : public DepthDataset
{
public:
    NyuLabeledDataset(const std::string& path, const std::vector<int>& frames) : path_(path), frames_(frames)
    {
        h5_ = hdf::open(path);
        for (const char* label : {"images", "depths"})
            if (!h5_->hlexists(label))
                CV_Error(Error::StsParseError, "'" + path + "' has no '" + label +
                                                   "' dataset: not "
                                                   "NYU Depth V2's nyu_depth_v2_labeled.mat");
        const std::vector<int> img = h5_->dsgetsize("images"), dep = h5_->dsgetsize("depths");
        if (img.size() != 4 || img[1] != 3 || dep.size() != 3 || img[0] != dep[0] || img[2] != dep[1] ||
            img[3] != dep[2])
            CV_Error(Error::StsParseError,
                     "'" + path +
                         "': 'images' must be N x 3 x W x H and "
                         "'depths' N x W x H (MATLAB's H x W x 3 x N and H x W x N as HDF5 stores them)");
        // NYU's frames are 640 x 480; a frame of more than 2^27 pixels is a corrupt file (and its
        // 3 * W * H read buffer would not fit an int).
        if (img[0] < 1 || img[2] < 1 || img[3] < 1 || (int64)img[2] * img[3] > (1 << 27))
            CV_Error(Error::StsParseError,
                     format("'%s': 'images' of %d frames of %d x %d pixels is not a NYU "
                            "labeled file (frames must be 1 .. 2^27 pixels)",
                            path.c_str(), img[0], img[3], img[2]));
        count_ = img[0];
        width_ = img[2];
        height_ = img[3];
        if (frames_.empty())
            for (int i = 1; i <= count_; i++)
                frames_.push_back(i);
        for (int f : frames_)
            if (f < 1 || f > count_)
                CV_Error(Error::StsOutOfRange, format("NYU split index %d is outside 1..%d (indices "
                                                      "are 1-based, as in splits.mat)",
                                                      f, count_));
    }

    int size() const CV_OVERRIDE { return (int)frames_.size(); }

    String name(int index) const CV_OVERRIDE
    {
        CV_Assert(index >= 0 && index < size());
        return format("nyu_%05d", frames_[index]);
    }

    DepthSample load(int index) const CV_OVERRIDE
    {
        CV_Assert(index >= 0 && index < size());
        const int frame = frames_[index] - 1;
        Mat rgb, depth;
        h5_->dsread(rgb, "images", std::vector<int>{frame, 0, 0, 0}, std::vector<int>{1, 3, width_, height_});
        h5_->dsread(depth, "depths", std::vector<int>{frame, 0, 0}, std::vector<int>{1, width_, height_});
        CV_Assert(rgb.depth() == CV_8U && rgb.total() == (size_t)3 * width_ * height_);
        Mat depth32;
        depth.convertTo(depth32, CV_32F);

        // Column-major MATLAB arrays come out transposed: element [c][x][y] is pixel (y, x).
        DepthSample s;
        s.name = name(index);
        s.imagePath = s.depthPath = path_;
        s.image.create(height_, width_, CV_8UC3);
        s.depth.create(height_, width_, CV_32F);
        const uchar* src = rgb.ptr<uchar>();
        const float* dsrc = depth32.ptr<float>();
        const size_t plane = (size_t)width_ * height_;
        for (int y = 0; y < height_; y++)
        {
            Vec3b* o = s.image.ptr<Vec3b>(y);
            float* d = s.depth.ptr<float>(y);
            for (int x = 0; x < width_; x++)
            {
                const size_t k = (size_t)x * height_ + y;
                o[x] = Vec3b(src[2 * plane + k], src[plane + k], src[k]);  // RGB -> BGR
                d[x] = std::isfinite(dsrc[k]) && dsrc[k] > 0 ? dsrc[k] : 0.f;  // 0 = no depth
            }
        }
        return s;
    }

private:
    std::string path_;
    std::vector<int> frames_;
    Ptr<hdf::HDF5> h5_;
    int count_ = 0, width_ = 0, height_ = 0;
};

}  // namespace
#endif

Ptr<DepthDataset> DepthDataset::createNyuLabeled(const String& matPath, const String& splitPath)
{
    detail::requireFile(matPath, "NYU labeled .mat");
    std::vector<int> frames;
    if (!splitPath.empty())
    {
        std::ifstream f(splitPath);
        if (!f)
            CV_Error(Error::StsObjectNotFound, "NYU split file not found: '" + splitPath + "'");
        long long v;
        while (f >> v)
        {
            if (v < 1 || v > INT_MAX)
                CV_Error(Error::StsOutOfRange,
                         format("NYU split file '%s': index %lld is not a 1-based frame "
                                "index",
                                splitPath.c_str(), v));
            frames.push_back((int)v);
        }
        if (!f.eof())
            CV_Error(Error::StsParseError, "NYU split file '" + splitPath +
                                               "' must hold whitespace-"
                                               "separated 1-based frame indices only");
        if (frames.empty())
            CV_Error(Error::StsBadArg, "NYU split file '" + splitPath + "' is empty");
    }
#ifdef TSTDEPTH_HAVE_HDF
    return makePtr<NyuLabeledDataset>(matPath, frames);
#else
    CV_Error(Error::StsNotImplemented,
             "Reading '" + matPath +
                 "' needs OpenCV's contrib hdf module, "
                 "which this build of tstdepth did not find: install libopencv-contrib-dev (Debian) and "
                 "reconfigure, or convert the .mat to the list layout (RGB jpg + 16-bit PNG in mm)");
#endif
}

}}  // namespace cv::tstdepth
