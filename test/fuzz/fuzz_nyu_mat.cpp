// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target for NYU's labeled .mat reader (DepthDataset::createNyuLabeled). The file is
// HDF5, whose parser is libhdf5's (not this module's, and not robust against arbitrary bytes), so
// this target is structure-aware: the bytes choose a *valid* HDF5 file's contents (whether
// "images" and "depths" exist, their ranks 2-5, extents 1-5, element types, values including
// NaN / Inf) and a split file's text; the file is written with cv::hdf and read by the reader,
// which must return samples of the documented types (8-bit BGR, metres >= 0) or throw
// cv::Exception. What is fuzzed is the reader's own logic: the layout checks, the split parsing,
// the transposition and the depth cleanup.
#include <opencv2/hdf.hpp>
#include <opencv2/tstdepth.hpp>
#include "fuzz_file.hpp"

#include <cstdlib>
#include <cstring>
#include <vector>

namespace tst = cv::tstdepth;

static std::string g_mat, g_split;

// Reads bytes from the input, zeros once it is used up.
struct Bytes
{
    const uint8_t* p;
    size_t n;
    uint8_t next() { return n ? (n--, *p++) : 0; }
};

// A dataset of the rank, extents and type the bytes choose, filled with the following bytes.
static void writeDataset(cv::hdf::HDF5& h5, const char* name, Bytes& in)
{
    static const int types[] = {CV_8U, CV_16U, CV_32F, CV_64F};
    const int dims = 2 + in.next() % 4;
    std::vector<int> size(dims);
    for (int& s : size)
        s = 1 + in.next() % 5;
    const int type = types[in.next() % 4];
    cv::Mat m(dims, size.data(), type);
    uchar* data = m.ptr();
    for (size_t i = 0; i < m.total() * m.elemSize(); i++)
        data[i] = in.next();
    h5.dscreate(dims, size.data(), type, name);
    h5.dswrite(m, name);
}

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    g_mat = fuzzScratchPath("nyu", ".mat");
    g_split = fuzzScratchPath("nyu", "_split.txt");
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    Bytes in{data, size};
    const uint8_t flags = in.next();
    std::remove(g_mat.c_str());
    try
    {
        cv::Ptr<cv::hdf::HDF5> h5 = cv::hdf::open(g_mat);
        if (flags & 1)
            writeDataset(*h5, "images", in);
        if (flags & 2)
            writeDataset(*h5, "depths", in);
        h5->close();
    }
    catch (const cv::Exception&)
    {
        return 0;  // a file cv::hdf would not write is not an input of the reader
    }
    std::string split;
    if (flags & 4)
    {
        const size_t len = in.next() % 32;
        for (size_t i = 0; i < len; i++)
            split.push_back((char)in.next());
        if (!writeFuzzFile(g_split, (const uint8_t*)split.data(), split.size()))
            return 0;
    }
    try
    {
        cv::Ptr<tst::DepthDataset> ds =
            tst::DepthDataset::createNyuLabeled(g_mat, flags & 4 ? g_split : std::string());
        for (int i = 0; i < ds->size() && i < 4; i++)
        {
            const tst::DepthSample s = ds->load(i);
            if (s.image.type() != CV_8UC3 || s.image.size() != s.depth.size())
                std::abort();
            requireMetres(s.depth);
        }
        fuzzTrace("fuzz_nyu_mat", "accepted");
    }
    catch (const cv::Exception& e)
    {
        fuzzTrace("fuzz_nyu_mat", "rejected: " + e.msg);
    }
    return 0;
}
