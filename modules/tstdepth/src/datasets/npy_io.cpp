// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// NumPy .npy reading and writing: ground truth and predictions saved from Python (loadNpy, image
// shaped), and tensors of any shape (loadNpyBlob: PyTorch references, layer fixtures).
#include "../precomp.hpp"
#include "opencv2/tstdepth/datasets.hpp"
#include "../file_utils.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace cv { namespace tstdepth {

namespace {

[[noreturn]] void npyError(const std::string& path, const std::string& what)
{
    CV_Error(Error::StsParseError, "loadNpy('" + path + "'): " + what);
}

// The value of `key` in the header's Python dict literal, e.g. 'descr': '<f4'.
std::string dictValue(const std::string& header, const std::string& key, const std::string& path)
{
    const size_t k = header.find("'" + key + "'");
    if (k == std::string::npos)
        npyError(path, "header has no '" + key + "' entry");
    size_t p = header.find(':', k);
    if (p == std::string::npos)
        npyError(path, "malformed header");
    p++;
    while (p < header.size() && header[p] == ' ')
        p++;
    if (p >= header.size())
        npyError(path, "malformed header");
    size_t e;
    if (header[p] == '\'')
        e = header.find('\'', p + 1) + 1;
    else if (header[p] == '(')
        e = header.find(')', p) + 1;
    else
        e = header.find_first_of(",}", p);
    if (e == std::string::npos || e == 0)
        npyError(path, "malformed header");
    return header.substr(p, e - p);
}

const uint32_t kMaxHeaderBytes = 1u << 20;
const size_t kMaxDims = 32;  // cv::Mat's limit, CV_MAX_DIM (in the C API's types_c.h only)

// One entry of the shape tuple: a non-negative decimal integer that fits an int.
int parseDimension(const std::string& item, const std::string& shapeText, const std::string& path)
{
    const size_t b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
    long long v = 0;
    for (size_t i = b; i <= e; i++)
    {
        if (item[i] < '0' || item[i] > '9' || v > INT32_MAX)
            npyError(path, "shape " + shapeText + " is not a tuple of non-negative integers");
        v = v * 10 + (item[i] - '0');
    }
    if (v > INT32_MAX)
        npyError(path, "shape " + shapeText + " has a dimension larger than 2^31 - 1");
    return (int)v;
}

int depthFromDescr(const std::string& d, const std::string& path)
{
    // Byte-order free (1-byte) or little-endian only: this library runs on little-endian hosts.
    if (d == "'|u1'" || d == "'<u1'")
        return CV_8U;
    if (d == "'|i1'" || d == "'<i1'")
        return CV_8S;
    if (d == "'<u2'")
        return CV_16U;
    if (d == "'<i2'")
        return CV_16S;
    if (d == "'<i4'")
        return CV_32S;
    if (d == "'<f4'")
        return CV_32F;
    if (d == "'<f8'")
        return CV_64F;
    npyError(path, "dtype " + d +
                       " is not supported (use uint8, int8, uint16, int16, int32, "
                       "float32 or float64, little-endian)");
}

const char* descrFromDepth(int depth)
{
    switch (depth)
    {
    case CV_8U: return "|u1";
    case CV_8S: return "|i1";
    case CV_16U: return "<u2";
    case CV_16S: return "<i2";
    case CV_32S: return "<i4";
    case CV_32F: return "<f4";
    case CV_64F: return "<f8";
    default: CV_Error(Error::StsUnsupportedFormat, "saveNpy: unsupported Mat depth");
    }
}

}  // namespace

namespace {

// A .npy file opened and its header read: the stream stands at the payload.
struct NpyFile
{
    std::ifstream f;
    int depth = -1;
    std::vector<int> shape;
    std::string shapeText;
};

void openNpy(const String& path, NpyFile& npy)
{
    std::ifstream& f = npy.f;
    f.open(path, std::ios::binary);
    if (!f)
        CV_Error(Error::StsObjectNotFound, "loadNpy: cannot open '" + path + "'");
    char magic[8] = {};
    f.read(magic, 8);
    if (!f || std::memcmp(magic, "\x93NUMPY", 6) != 0)
        npyError(path, "not a .npy file (bad magic)");
    uint32_t headerLen = 0;
    if (magic[6] == 1)
    {
        unsigned char b[2];
        f.read((char*)b, 2);
        headerLen = b[0] | (b[1] << 8);
    }
    else if (magic[6] == 2 || magic[6] == 3)
    {
        unsigned char b[4];
        f.read((char*)b, 4);
        headerLen = b[0] | (b[1] << 8) | (b[2] << 16) | ((uint32_t)b[3] << 24);
    }
    else
        npyError(path, format("format version %d is not supported", (int)magic[6]));
    if (!f)
        npyError(path, "truncated header");
    // NumPy writes headers of a few hundred bytes; a larger length is a corrupt file, not a
    // reason to allocate gigabytes.
    if (headerLen > kMaxHeaderBytes)
        npyError(path, format("header length %u is implausible (NumPy writes < %u bytes)", headerLen,
                              kMaxHeaderBytes));
    std::string header(headerLen, '\0');
    f.read(&header[0], headerLen);
    if (!f)
        npyError(path, "truncated header");

    npy.depth = depthFromDescr(dictValue(header, "descr", path), path);
    if (dictValue(header, "fortran_order", path) != "False")
        npyError(path, "Fortran-ordered arrays are not supported (save with np.ascontiguousarray)");
    npy.shapeText = dictValue(header, "shape", path);
    const std::string& shapeText = npy.shapeText;
    if (shapeText.size() < 2 || shapeText.front() != '(' || shapeText.back() != ')')
        npyError(path, "shape " + shapeText + " is not a tuple");
    std::stringstream ss(shapeText.substr(1, shapeText.size() - 2));
    std::string item;
    while (std::getline(ss, item, ','))
    {
        if (item.find_first_not_of(' ') == std::string::npos)
            continue;
        npy.shape.push_back(parseDimension(item, shapeText, path));
    }
}

// The payload into a Mat of these sizes and type. The size is checked against the file before
// anything is allocated: a corrupt shape must not allocate (or overflow to) more than the file holds.
Mat readNpyPayload(NpyFile& npy, const String& path, const std::vector<int>& sizes, int type)
{
    const long long available = detail::bytesLeft(npy.f);
    const uint64_t elemBytes = (uint64_t)CV_ELEM_SIZE(type);
    uint64_t elements = 1;
    for (int s : sizes)
    {
        elements *= (uint64_t)s;
        if (elements > (uint64_t)available / elemBytes)
            npyError(path,
                     format("payload is %lld bytes, shape %s needs more", available, npy.shapeText.c_str()));
    }
    Mat m((int)sizes.size(), sizes.data(), type);
    const size_t bytes = m.total() * m.elemSize();
    npy.f.read((char*)m.data, (std::streamsize)bytes);
    if ((size_t)npy.f.gcount() != bytes)
        npyError(path,
                 format("payload is %lld bytes, the shape needs %zu", (long long)npy.f.gcount(), bytes));
    return m;
}

}  // namespace

Mat loadNpy(const String& path)
{
    NpyFile npy;
    openNpy(path, npy);
    std::vector<int> shape = npy.shape;
    // (1, 1, h, w) as PyTorch tensors are often saved: leading singleton dimensions carry nothing.
    while (shape.size() > 2 && shape[0] == 1)
        shape.erase(shape.begin());
    int rows = 1, cols = 1, cn = 1;
    if (shape.size() == 1)
        rows = shape[0];
    else if (shape.size() == 2)
        rows = shape[0], cols = shape[1];
    else if (shape.size() == 3 && shape[2] >= 1 && shape[2] <= 4)
        rows = shape[0], cols = shape[1], cn = shape[2];
    else if (!shape.empty())
        npyError(path, "shape " + npy.shapeText +
                           " is not supported (1-D, 2-D, H x W x C with C <= 4, or "
                           "those with leading dimensions of size 1; loadNpyBlob() reads any shape)");
    return readNpyPayload(npy, path, {rows, cols}, CV_MAKETYPE(npy.depth, cn));
}

Mat loadNpyBlob(const String& path)
{
    NpyFile npy;
    openNpy(path, npy);
    std::vector<int> sizes = npy.shape;
    if (sizes.empty())
        sizes = {1, 1};  // a NumPy scalar
    else if (sizes.size() == 1)
        sizes.push_back(1);  // (n,) as an n x 1 column, as loadNpy() reads it
    if (sizes.size() > kMaxDims)
        npyError(path, format("shape %s has more than %d dimensions (cv::Mat's limit)", npy.shapeText.c_str(),
                              (int)kMaxDims));
    return readNpyPayload(npy, path, sizes, npy.depth);
}

void saveNpy(const String& path, InputArray _m)
{
    Mat m = _m.getMat();
    CV_Assert(m.dims == 2);
    if (!m.isContinuous())
        m = m.clone();
    std::string header =
        format("{'descr': '%s', 'fortran_order': False, 'shape': (%d, %d%s), }", descrFromDepth(m.depth()),
               m.rows, m.cols, m.channels() > 1 ? format(", %d", m.channels()).c_str() : "");
    // Pad so that the payload starts on a 64-byte boundary, as NumPy does.
    const size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header.push_back('\n');
    std::ofstream f(path, std::ios::binary);
    if (!f)
        CV_Error(Error::StsError, "saveNpy: cannot create '" + path + "' (does its folder exist?)");
    const unsigned char len[2] = {(unsigned char)(header.size() & 0xff), (unsigned char)(header.size() >> 8)};
    f.write("\x93NUMPY\x01\x00", 8);
    f.write((const char*)len, 2);
    f.write(header.data(), (std::streamsize)header.size());
    f.write((const char*)m.data, (std::streamsize)(m.total() * m.elemSize()));
    if (!f)
        CV_Error(Error::StsError, "saveNpy: writing '" + path + "' failed");
}

}}  // namespace cv::tstdepth
