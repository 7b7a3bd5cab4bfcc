// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as an SGI image (tools/synth/sgi_image.cpp, the TORCS textures'
// format). decodeSgiImage must return an 8-bit BGR or BGRA image of the header's size or throw
// std::runtime_error; anything else is a finding.
#include "fuzz_file.hpp"
#include "sgi_image.hpp"

#include <cstdlib>
#include <stdexcept>

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::vector<uint8_t> bytes(data, data + size);
    try
    {
        const cv::Mat img = synth::decodeSgiImage(bytes, "fuzz.rgb");
        if (img.empty() || (img.type() != CV_8UC3 && img.type() != CV_8UC4) || size < 512 ||
            img.cols != int(unsigned(data[6]) << 8 | data[7]))
            std::abort();
        fuzzTrace("fuzz_sgi_image", "accepted");
    }
    catch (const std::runtime_error& e)
    {
        fuzzTrace("fuzz_sgi_image", std::string("rejected: ") + e.what());
    }
    return 0;
}
