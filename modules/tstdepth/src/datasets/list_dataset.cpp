// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The list-file dataset ("image_path depth_path" lines relative to the list's folder, the BTS /
// GLPDepth layout) and readDepthSample(), which every reader goes through for one frame.
#include "../precomp.hpp"
#include "opencv2/tstdepth/datasets.hpp"
#include "../file_utils.hpp"

#include <fstream>
#include <sstream>

namespace cv { namespace tstdepth {

namespace {

// Where a KITTI scan's calibration lives (see readDepthSample's documentation).
std::string findKittiCalibration(const std::string& binPath)
{
    const std::string scanDir = detail::parentPath(binPath);
    const std::string objectCalib =
        detail::joinPath(detail::parentPath(scanDir), "calib/" + detail::fileStem(binPath) + ".txt");
    if (detail::fileExists(objectCalib))
        return objectCalib;
    std::string dir = scanDir;
    for (int up = 0; up < 5; up++)
    {
        if (detail::fileExists(detail::joinPath(dir, "calib_cam_to_cam.txt")))
            return dir;
        const std::string parent = detail::parentPath(dir);
        if (parent == dir)
            break;
        dir = parent;
    }
    CV_Error(Error::StsObjectNotFound, "No KITTI calibration for Velodyne scan '" + binPath +
                                           "': expected '" + objectCalib +
                                           "' (object layout) or calib_cam_to_cam.txt + "
                                           "calib_velo_to_cam.txt in a folder above the scan (raw layout)");
}

class ListDataset CV_FINAL : public DepthDataset
{
public:
    struct Entry
    {
        std::string image, depth, name;
    };

    ListDataset(std::vector<Entry> entries, int encoding, int skipped)
        : entries_(std::move(entries)), encoding_(encoding), skipped_(skipped)
    {}

    int size() const CV_OVERRIDE { return (int)entries_.size(); }
    int skipped() const CV_OVERRIDE { return skipped_; }

    String name(int index) const CV_OVERRIDE
    {
        checkIndex(index);
        return entries_[index].name;
    }

    DepthSample load(int index) const CV_OVERRIDE
    {
        checkIndex(index);
        const Entry& e = entries_[index];
        DepthSample s = readDepthSample(e.image, e.depth, encoding_);
        s.name = e.name;
        return s;
    }

private:
    void checkIndex(int index) const
    {
        if (index < 0 || index >= size())
            CV_Error(Error::StsOutOfRange, format("Dataset index %d out of range [0, %d)", index, size()));
    }

    std::vector<Entry> entries_;
    int encoding_;
    int skipped_;
};

}  // namespace

DepthDataset::~DepthDataset() {}

DepthSample readDepthSample(const String& imagePath, const String& depthPath, int encoding)
{
    DepthSample s;
    s.imagePath = imagePath;
    s.depthPath = depthPath;
    s.name = detail::withoutExtension(imagePath);
    s.image = readColorImage(imagePath);
    // No other encoding is stored as .bin, so a scan is recognised whatever the list's encoding
    // (a KITTI list mixes official PNGs, read with DEPTH_KITTI_PNG, and raw scans).
    if (encoding == DEPTH_KITTI_VELODYNE || detail::lowerExtension(depthPath) == ".bin")
    {
        const int camera = imagePath.find("image_03") != std::string::npos ? 3 : 2;
        s.depth = readKittiVelodyneDepth(depthPath, findKittiCalibration(depthPath), s.image.size(), camera);
    }
    else
        s.depth = readDepth(depthPath, encoding);
    return s;
}

Ptr<DepthDataset> DepthDataset::createFromList(const String& listPath, int encoding)
{
    std::ifstream f(listPath);
    if (!f)
        CV_Error(Error::StsObjectNotFound, "Dataset list not found or unreadable: '" + listPath + "'");
    const std::string root = detail::parentPath(listPath);
    std::vector<ListDataset::Entry> entries;
    std::vector<std::string> missing;
    int skipped = 0, lineNo = 0;
    std::string line;
    while (std::getline(f, line))
    {
        lineNo++;
        std::stringstream ss(line);
        std::string image, depth;
        if (!(ss >> image) || image[0] == '#')
            continue;
        if (!(ss >> depth))
            CV_Error(Error::StsParseError, format("%s:%d: expected 'image_path depth_path', got '%s'",
                                                  listPath.c_str(), lineNo, line.c_str()));
        if (depth == "None")
        {
            skipped++;
            continue;
        }
        ListDataset::Entry e;
        e.image = detail::joinPath(root, image);
        e.depth = detail::joinPath(root, depth);
        e.name = detail::withoutExtension(image);
        for (const std::string* p : {&e.image, &e.depth})
            if (!detail::fileExists(*p))
                missing.push_back(format("%s:%d: '%s'", listPath.c_str(), lineNo, p->c_str()));
        entries.push_back(e);
    }
    if (!missing.empty())
    {
        // Report every missing file at once: a list usually breaks for one reason (wrong root).
        std::string msg = format("%d file(s) of the dataset list do not exist (paths are relative to "
                                 "the list's folder '%s'):",
                                 (int)missing.size(), root.c_str());
        for (size_t i = 0; i < missing.size() && i < 10; i++)
            msg += "\n  " + missing[i];
        if (missing.size() > 10)
            msg += format("\n  ... and %d more", (int)missing.size() - 10);
        CV_Error(Error::StsObjectNotFound, msg);
    }
    if (entries.empty())
        CV_Error(Error::StsBadArg, "Dataset list '" + listPath +
                                       "' has no 'image_path depth_path' line "
                                       "with ground truth");
    return makePtr<ListDataset>(std::move(entries), encoding, skipped);
}

}}  // namespace cv::tstdepth
