// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// A camera's intrinsics from the calibration file OpenCV's tools write, checked before use.
#include "precomp.hpp"
#include "opencv2/tstdepth/camera.hpp"
#include "file_utils.hpp"

#include <cctype>
#include <cmath>
#include <cstring>

namespace cv { namespace tstdepth {

// Calibration files are a few hundred bytes; anything this large is not one.
static const size_t kMaxCameraFileBytes = 1 << 20;

static String readCameraFileText(const String& path)
{
    const std::string text =
        detail::readWholeFile(path, "camera file", kMaxCameraFileBytes, ": not a calibration file");
    if (text.size() >= 2 && (unsigned char)text[0] == 0x1f && (unsigned char)text[1] == 0x8b)
        CV_Error(Error::StsParseError, "camera file '" + path + "' is gzip-compressed: decompress it first");
    if (text.find('\0') != std::string::npos)
        CV_Error(Error::StsParseError,
                 "camera file '" + path + "' holds NUL bytes: not a YAML / XML / JSON text file");
    return text;
}

static bool startsWith(const std::string& s, size_t pos, const char* prefix)
{
    return s.compare(pos, std::strlen(prefix), prefix) == 0;
}

// OpenCV 4.6's YAML parser never returns when its first document ends before the file does and
// what follows is not a '---' document start (a line indented less than the first key, text
// after a '...' end marker, a flow collection as the root): it keeps looking at the same '-'.
// A calibration file is one block map whose first key sits at column 0, which can only end with
// the file, so that is the only YAML shape accepted: directives, comments and one '---' line,
// then keys at column 0 and no further '---' or '...'.
static void checkYamlIsOneBlockMap(const String& path, const std::string& text, size_t start)
{
    bool inDocument = false, sawDocumentStart = false;
    for (size_t lineStart = start; lineStart < text.size();)
    {
        size_t lineEnd = text.find('\n', lineStart);
        if (lineEnd == std::string::npos)
            lineEnd = text.size();
        const size_t first = text.find_first_not_of(" \r", lineStart);
        const bool blank = first == std::string::npos || first >= lineEnd || text[first] == '#';
        const bool marker = startsWith(text, lineStart, "---") || startsWith(text, lineStart, "...");
        if (blank || (!inDocument && text[lineStart] == '%'))
            ;  // comments and directives
        else if (inDocument && marker)
            CV_Error(Error::StsParseError, "camera file '" + path +
                                               "' holds more than one YAML document ('---' or "
                                               "'...' after the first key): keep the camera's one");
        else if (!inDocument && startsWith(text, lineStart, "---") && !sawDocumentStart)
        {
            const size_t after = text.find_first_not_of(" \r", lineStart + 3);
            if (after < lineEnd && text[after] != '#')
                CV_Error(Error::StsParseError,
                         "camera file '" + path + "': put the first key on its own line after '---'");
            sawDocumentStart = true;
        }
        else if (!inDocument)
        {
            const unsigned char c = (unsigned char)text[lineStart];
            if (!(std::isalnum(c) || c == '_'))
                CV_Error(Error::StsParseError, "camera file '" + path +
                                                   "': a YAML camera file is one map whose keys "
                                                   "start at column 0 (as FileStorage writes it)");
            inDocument = true;
        }
        lineStart = lineEnd + 1;
    }
}

static void parseCameraFile(const String& path, Matx33d& cameraMatrix, Size& imageSize)
{
    const std::string text = readCameraFileText(path);
    // FileStorage picks the parser by the first bytes (after a UTF-8 byte order mark).
    const size_t bom = startsWith(text, 0, "\xEF\xBB\xBF") ? 3 : 0;
    if (startsWith(text, bom, "%YAML"))
        checkYamlIsOneBlockMap(path, text, bom);
    FileStorage fs;
    try
    {
        fs.open(text, FileStorage::READ | FileStorage::MEMORY);
    }
    catch (const cv::Exception& e)
    {
        CV_Error(Error::StsParseError, "camera file '" + path +
                                           "' is not a readable OpenCV YAML / XML / JSON "
                                           "file: " +
                                           e.msg);
    }
    if (!fs.isOpened())
        CV_Error(Error::StsParseError, "camera file '" + path +
                                           "' is not an OpenCV YAML / XML / JSON file "
                                           "(it must start with %YAML, <?xml or {)");
    const FileNode node = fs["camera_matrix"];
    if (node.empty())
        CV_Error(Error::StsParseError, "camera file '" + path +
                                           "' has no camera_matrix (the 3x3 intrinsics "
                                           "calibrateCamera() returns)");
    // Read the nine numbers from the node itself: `node >> Mat` would allocate rows x cols before
    // looking at the data, so a file declaring a huge matrix could exhaust the memory.
    FileNode data = node;
    if (node.isMap())
    {
        const FileNode rows = node["rows"], cols = node["cols"];
        if (!rows.isInt() || !cols.isInt() || (int)rows != 3 || (int)cols != 3)
            CV_Error(Error::StsParseError, "camera file '" + path +
                                               "': camera_matrix must be a 3x3 matrix "
                                               "(rows: 3, cols: 3)");
        data = node["data"];
    }
    if (!data.isSeq() || data.size() != 9)
        CV_Error(Error::StsParseError, "camera file '" + path +
                                           "': camera_matrix must be a 3x3 matrix of numbers "
                                           "(an opencv-matrix, or a list of 9 numbers)");
    Matx33d M;
    for (int i = 0; i < 9; i++)
    {
        const FileNode v = data[i];
        if (!v.isReal() && !v.isInt())
            CV_Error(Error::StsParseError,
                     "camera file '" + path + "': camera_matrix must be a 3x3 matrix of numbers");
        M.val[i] = (double)v;
    }
    for (int i = 0; i < 9; i++)
        if (!std::isfinite(M.val[i]))
            CV_Error(Error::StsParseError, "camera file '" + path + "': camera_matrix holds a NaN or Inf");
    if (!(M(0, 0) > 0) || !(M(1, 1) > 0))
        CV_Error(Error::StsParseError,
                 format("camera file '%s': the focal lengths fx = %g, fy = %g must be > 0 "
                        "(pixels)",
                        path.c_str(), M(0, 0), M(1, 1)));
    if (M(1, 0) != 0 || M(2, 0) != 0 || M(2, 1) != 0 || M(2, 2) != 1)
        CV_Error(Error::StsParseError, "camera file '" + path +
                                           "': camera_matrix is not an intrinsics matrix "
                                           "[fx s cx; 0 fy cy; 0 0 1]");
    const FileNode w = fs["image_width"], h = fs["image_height"];
    Size size;
    if (!w.empty() || !h.empty())
    {
        if (w.empty() || h.empty() || !w.isInt() || !h.isInt())
            CV_Error(Error::StsParseError, "camera file '" + path +
                                               "': image_width and image_height must both be "
                                               "integers, or both absent");
        size = Size((int)w, (int)h);
        if (size.width < 1 || size.height < 1)
            CV_Error(Error::StsParseError, format("camera file '%s': image size %dx%d (WxH) must be positive",
                                                  path.c_str(), size.width, size.height));
    }
    cameraMatrix = M;
    imageSize = size;
}

void readCameraIntrinsics(const String& path, Matx33d& cameraMatrix, Size& imageSize)
{
    try
    {
        parseCameraFile(path, cameraMatrix, imageSize);
    }
    catch (const cv::Exception&)
    {
        throw;
    }
    catch (const std::exception& e)  // OpenCV 4.6's parsers let std::length_error out of malformed files
    {
        CV_Error(Error::StsParseError, "camera file '" + path +
                                           "' is not a readable OpenCV YAML / XML / JSON "
                                           "file (" +
                                           e.what() + ")");
    }
}

}}  // namespace cv::tstdepth
