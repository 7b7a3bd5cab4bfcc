// This file is part of the cv::tstdepth module (Token-Sharing Transformer monocular depth).
// It is subject to the license terms in the LICENSE file found in the top-level directory.
#ifndef OPENCV_TSTDEPTH_DATASETS_HPP
#define OPENCV_TSTDEPTH_DATASETS_HPP

#include <opencv2/core.hpp>

#include <vector>

namespace cv { namespace tstdepth {

//! @addtogroup tstdepth
//! @{

/** @brief How a depth file stores depth. Every reader returns CV_32FC1 metres with 0 = invalid.
See doc/evaluation.md §4 for each dataset's encoding. */
enum DepthEncoding
{
    /** By file: .npy and 32-bit float images (.tiff, .exr, .pfm) = metres; 16-bit images =
        millimetres; .bin = KITTI Velodyne scan (readDepthSample() projects it). */
    DEPTH_AUTO = 0,
    DEPTH_MILLIMETRES = 1,  //!< uint16 / 1000: NYU in the BTS / GLPDepth folder layout
    DEPTH_KITTI_PNG = 2,  //!< uint16 / 256: KITTI's official depth maps, 0 = no point
    DEPTH_TUM = 3,  //!< uint16 / 5000: TUM RGB-D
    DEPTH_SUN_RGBD = 4,  //!< SUN RGB-D: (d >> 3 | d << 13) on 16 bits, / 1000
    DEPTH_TENTH_MILLIMETRES = 5,  //!< uint16 / 10000: SUN RGB-D as ESANet stores it
    /** NYU Depth V2 raw Kinect frame: a PGM whose 16-bit samples are little-endian (against the
        PGM spec); metres = 351.3 / (1092.5 - d), d >= 2047 = no measurement. Not registered to
        the RGB image. */
    DEPTH_NYU_RAW_DISPARITY = 6,
    DEPTH_METRES = 7,  //!< float file (.npy, .tiff, .exr, .pfm) already in metres
    DEPTH_KITTI_VELODYNE = 8  //!< .bin Velodyne scan, projected with the frame's calibration
};

/** @brief Converts a raw depth image to metres (CV_32FC1, 0 = invalid).
@param raw CV_16UC1 for the integer encodings; CV_32FC1 / CV_64FC1 for DEPTH_METRES (non-finite
       and negative values become 0).
@param encoding a DepthEncoding other than DEPTH_AUTO and DEPTH_KITTI_VELODYNE.
*/
CV_EXPORTS_W Mat decodeDepth(InputArray raw, int encoding);

/** @brief Reads a depth file and converts it to metres (CV_32FC1, 0 = invalid).
Throws cv::Exception naming the file if it is missing, unreadable or not of the encoding's type.
DEPTH_KITTI_VELODYNE needs the image size and calibration: use readKittiVelodyneDepth(). */
CV_EXPORTS_W Mat readDepth(const String& path, int encoding = DEPTH_AUTO);

/** @brief Reads a NumPy .npy file (little-endian u1 i1 u2 i2 i4 f4 f8, C order, 1-3 dims).
(n,) gives n x 1; (h, w) gives h x w; (h, w, c) with c <= 4 gives h x w with c channels; leading
dimensions of size 1 are dropped first, so (1, 1, h, w) gives h x w. */
CV_EXPORTS_W Mat loadNpy(const String& path);
/** @brief Reads a NumPy .npy file with its shape as saved: an N-dimensional single-channel Mat, as
cv::dnn takes blobs (a PyTorch tensor saved with np.save of shape (1, 3, 240, 320) gives a 4-D
1x3x240x320 Mat). (n,) gives n x 1 and a scalar 1 x 1. Same dtypes and checks as loadNpy(). */
CV_EXPORTS_W Mat loadNpyBlob(const String& path);
/** @brief Writes a 2-D Mat as .npy ((h, w) or (h, w, c)); 8U, 8S, 16U, 16S, 32S, 32F, 64F. */
CV_EXPORTS_W void saveNpy(const String& path, InputArray m);

/** @brief One frame's calibration for projecting a KITTI Velodyne scan into a camera image:
pixel ~ P * [R_rect 0; 0 1] * [Tr_velo_to_cam; 0 0 0 1] * [x y z 1]^T. All CV_64F. */
struct CV_EXPORTS_W_SIMPLE KittiCalibration
{
    CV_PROP_RW Mat P;  //!< 3x4 rectified projection of the chosen camera (P2 / P_rect_02)
    CV_PROP_RW Mat R_rect;  //!< 3x3 rectifying rotation (R0_rect / R_rect_00)
    CV_PROP_RW Mat Tr_velo_to_cam;  //!< 3x4 Velodyne -> reference camera
};

/** @brief Reads a KITTI calibration.
@param path either a KITTI object-benchmark calib file (lines "P2: ...", "R0_rect: ...",
       "Tr_velo_to_cam: ...") or a KITTI raw date folder holding calib_cam_to_cam.txt and
       calib_velo_to_cam.txt.
@param camera 2 (left colour, image_02) or 3 (right colour, image_03).
*/
CV_EXPORTS_W KittiCalibration readKittiCalibration(const String& path, int camera = 2);

//! @brief Reads a KITTI Velodyne .bin scan: N x 4 CV_32F (x, y, z, reflectance).
CV_EXPORTS_W Mat readVelodyneScan(const String& path);

/** @brief Sparse depth from a Velodyne scan, the way the Eigen-split evaluation builds KITTI's
ground truth (Monodepth's generate_depth_map): points behind the scanner (x < 0) are dropped, the
rest are projected, rounded to the nearest pixel minus one (the KITTI MATLAB convention), and the
nearest point wins where several land on one pixel; depth = the projected homogeneous z.
@param points N x 3 or N x 4 CV_32F/CV_64F (x, y, z[, reflectance]) in the Velodyne frame.
@param calib see readKittiCalibration().
@param imageSize the camera image's size.
@param depth CV_32FC1 of imageSize, metres, 0 = no point.
*/
CV_EXPORTS_W void projectVelodyne(InputArray points, const KittiCalibration& calib, Size imageSize,
                                  OutputArray depth);

/** @brief readVelodyneScan() + projectVelodyne(). calibPath as in readKittiCalibration(). */
CV_EXPORTS_W Mat readKittiVelodyneDepth(const String& binPath, const String& calibPath, Size imageSize,
                                        int camera = 2);

/** @brief One evaluation frame: a colour image and its metric ground truth. */
struct CV_EXPORTS_W_SIMPLE DepthSample
{
    //! 8-bit BGR, as cv::imread returns it and DepthEstimator::estimate() takes it.
    CV_PROP_RW Mat image;
    //! CV_32FC1 metres, 0 = invalid; the ground truth's own size (may differ from the image's).
    CV_PROP_RW Mat depth;
    //! A stable id for reports and prediction files: the image path relative to the list's folder
    //! without its extension ("bathroom/rgb_00045"), or "nyu_00001" for the .mat reader.
    CV_PROP_RW String name;
    CV_PROP_RW String imagePath;
    CV_PROP_RW String depthPath;
};

/** @brief Reads a colour image: any cv::imread format (returned BGR, 8-bit), or a .npy of
h x w x 3 RGB, uint8 or float in [0, 1] (returned converted to 8-bit BGR). */
CV_EXPORTS_W Mat readColorImage(const String& path);

/** @brief Loads one frame. A .bin depth is a KITTI Velodyne scan whatever `encoding` says (no other
encoding uses .bin); its calibration is looked
up next to the scan: "<scan dir>/../calib/<stem>.txt" (object benchmark layout), else the first
folder above the scan holding calib_cam_to_cam.txt (raw layout); camera 3 if the image path
contains "image_03", else 2. */
CV_EXPORTS_W DepthSample readDepthSample(const String& imagePath, const String& depthPath,
                                         int encoding = DEPTH_AUTO);

/** @brief A list of frames with ground truth: a list file, or NYU Depth V2's labeled .mat. */
class CV_EXPORTS_W DepthDataset
{
public:
    virtual ~DepthDataset();

    CV_WRAP virtual int size() const = 0;
    /** @brief Reads frame `index` (0-based). Throws cv::Exception naming the files on failure. */
    CV_WRAP virtual DepthSample load(int index) const = 0;
    //! The frame's id (DepthSample::name) without reading it.
    CV_WRAP virtual String name(int index) const = 0;
    //! Entries of the list that were left out because they have no ground truth ("None").
    CV_WRAP virtual int skipped() const { return 0; }

    /** @brief A dataset from a list file of "image_path depth_path [extra columns]" lines, paths
    relative to the list's folder (absolute paths are kept). Blank lines and lines starting with
    '#' are ignored; extra columns (BTS's focal length) are ignored; a depth path "None" (KITTI
    frames without ground truth in BTS's lists) skips the line. Every file is checked to exist
    here, so a broken list fails before a long evaluation starts. */
    CV_WRAP static Ptr<DepthDataset> createFromList(const String& listPath, int encoding = DEPTH_AUTO);

    /** @brief NYU Depth V2's official nyu_depth_v2_labeled.mat (MATLAB v7.3 = HDF5): datasets
    "images" (1449 x 3 x 640 x 480 uint8 as HDF5 stores MATLAB's 480x640x3x1449) and "depths"
    (1449 x 640 x 480 float32, metres, the toolbox's filled depth).
    @param matPath the .mat file.
    @param splitPath optional text file of 1-based frame indices (whitespace separated), e.g. the
           654 "testNdxs" of NYU's splits.mat for the Eigen test split; empty = every frame.
    Needs OpenCV's contrib hdf module at build time: without it this throws cv::Exception saying so
    (see haveNyuMatSupport()). */
    CV_WRAP static Ptr<DepthDataset> createNyuLabeled(const String& matPath,
                                                      const String& splitPath = String());
};

//! Whether this build can read NYU's labeled .mat (was built with OpenCV's hdf module).
CV_EXPORTS_W bool haveNyuMatSupport();

//! @}

}}  // namespace cv::tstdepth

#endif
