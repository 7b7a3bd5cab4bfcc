// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// SGI image format (Paul Haeberli's 1992 specification): a 512-byte big-endian header, then either
// the channel planes row by row (bottom row first) or, run-length encoded, a table of row offsets
// and lengths followed by the runs.
#include "sgi_image.hpp"


#include <fstream>
#include <iterator>
#include <stdexcept>

namespace synth {

namespace {

constexpr size_t kHeaderBytes = 512;
constexpr int kMaxSide = 16384;
constexpr size_t kMaxPixels = size_t(1) << 24;  // per channel: 4096 x 4096

uint32_t be16(const uint8_t* p)
{
    return uint32_t(p[0]) << 8 | p[1];
}
uint32_t be32(const uint8_t* p)
{
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
}

[[noreturn]] void fail(const std::string& source, const std::string& what)
{
    throw std::runtime_error(source + ": " + what);
}

// One run-length encoded row into `row` (exactly row.size() bytes, else the file is damaged).
void decodeRleRow(const std::vector<uint8_t>& bytes, size_t offset, size_t length, std::vector<uint8_t>& row,
                  const std::string& source)
{
    if (offset > bytes.size() || length > bytes.size() - offset)
        fail(source, "a run-length row lies outside the file (truncated or damaged)");
    const uint8_t* p = bytes.data() + offset;
    const uint8_t* end = p + length;
    size_t x = 0;
    while (p < end)
    {
        const uint8_t code = *p++;
        const size_t count = code & 0x7f;
        if (count == 0)
            break;
        if (x + count > row.size())
            fail(source, "a run-length run is longer than the image row (damaged file)");
        if (code & 0x80)
        {  // `count` literal bytes
            if (size_t(end - p) < count)
                fail(source, "a literal run ends past its row's data (damaged file)");
            std::copy(p, p + count, row.begin() + long(x));
            p += count;
        }
        else
        {  // one byte repeated `count` times
            if (p >= end)
                fail(source, "a repeat run has no value byte (damaged file)");
            std::fill(row.begin() + long(x), row.begin() + long(x + count), *p++);
        }
        x += count;
    }
    if (x != row.size())
        fail(source, "a run-length row decodes to " + std::to_string(x) + " pixels instead of " +
                         std::to_string(row.size()) + " (damaged file)");
}

}  // namespace

cv::Mat decodeSgiImage(const std::vector<uint8_t>& bytes, const std::string& source)
{
    if (bytes.size() < kHeaderBytes)
        fail(source, "shorter than the 512-byte SGI header");
    const uint8_t* h = bytes.data();
    if (be16(h) != 474)
        fail(source, "not an SGI image (no magic number 474)");
    const int storage = h[2], bpc = h[3];
    const uint32_t dimension = be16(h + 4);
    const int xsize = int(be16(h + 6));
    const int ysize = dimension >= 2 ? int(be16(h + 8)) : 1;
    const int zsize = dimension >= 3 ? int(be16(h + 10)) : 1;
    if (storage > 1)
        fail(source, "unknown storage " + std::to_string(storage) + " (0 verbatim, 1 run-length)");
    if (bpc != 1)
        fail(source, std::to_string(bpc) + " bytes per channel: only 8-bit SGI images are supported");
    if (dimension < 1 || dimension > 3)
        fail(source, "dimension " + std::to_string(dimension) + " (expected 1, 2 or 3)");
    if (xsize < 1 || ysize < 1 || xsize > kMaxSide || ysize > kMaxSide)
        fail(source, "size " + std::to_string(xsize) + "x" + std::to_string(ysize) + " outside 1.." +
                         std::to_string(kMaxSide));
    if (size_t(xsize) * size_t(ysize) > kMaxPixels)
        fail(source,
             "size " + std::to_string(xsize) + "x" + std::to_string(ysize) + " over the 16 M pixel limit");
    if (zsize < 1 || zsize > 4)
        fail(source, std::to_string(zsize) + " channels (expected 1-4)");
    // The data must be there before anything the header claims is allocated.
    const size_t rows = size_t(ysize) * zsize;
    if (storage == 0 && bytes.size() < kHeaderBytes + size_t(xsize) * rows)
        fail(source, "truncated: " + std::to_string(bytes.size()) + " bytes, the pixels need " +
                         std::to_string(kHeaderBytes + size_t(xsize) * rows));
    if (storage == 1 && bytes.size() < kHeaderBytes + 8 * rows)
        fail(source, "truncated inside the run-length offset tables");

    // planes[z] holds channel z, bottom row first.
    std::vector<std::vector<uint8_t>> planes(size_t(zsize), std::vector<uint8_t>(size_t(xsize) * ysize));
    if (storage == 0)
    {
        for (int z = 0; z < zsize; ++z)
            std::copy(bytes.begin() + long(kHeaderBytes + size_t(z) * xsize * ysize),
                      bytes.begin() + long(kHeaderBytes + size_t(z + 1) * xsize * ysize),
                      planes[size_t(z)].begin());
    }
    else
    {
        const uint8_t* starts = bytes.data() + kHeaderBytes;
        const uint8_t* lengths = starts + 4 * rows;
        std::vector<uint8_t> row(static_cast<size_t>(xsize));
        for (int z = 0; z < zsize; ++z)
            for (int y = 0; y < ysize; ++y)
            {
                const size_t r = size_t(z) * ysize + y;
                decodeRleRow(bytes, be32(starts + 4 * r), be32(lengths + 4 * r), row, source);
                std::copy(row.begin(), row.end(), planes[size_t(z)].begin() + long(size_t(y) * xsize));
            }
    }

    // Channels are R, G, B, A (or grey, alpha); OpenCV wants B, G, R, A and the top row first.
    const int outChannels = zsize == 1 ? 3 : (zsize == 3 ? 3 : 4);
    cv::Mat out(ysize, xsize, CV_8UC(outChannels));
    for (int y = 0; y < ysize; ++y)
    {
        uint8_t* o = out.ptr<uint8_t>(ysize - 1 - y);
        const size_t base = size_t(y) * xsize;
        for (int x = 0; x < xsize; ++x, o += outChannels)
        {
            if (zsize <= 2)
                o[0] = o[1] = o[2] = planes[0][base + x];
            else
            {
                o[0] = planes[2][base + x];
                o[1] = planes[1][base + x];
                o[2] = planes[0][base + x];
            }
            if (outChannels == 4)
                o[3] = planes[size_t(zsize == 2 ? 1 : 3)][base + x];
        }
    }
    return out;
}

cv::Mat readSgiImage(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw std::runtime_error("cannot read " + path);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    return decodeSgiImage(bytes, path);
}

}  // namespace synth
