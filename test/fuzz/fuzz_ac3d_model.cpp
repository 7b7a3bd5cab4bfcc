// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as an AC3D model for tstdepth_synth's street world
// (tools/synth/ac3d_reader.cpp, which reads the TORCS tracks and cars). parseAc3d must return a
// model whose every surface refers to its object's vertices and a defined material, or throw
// std::runtime_error; anything else (a crash, a sanitizer report, another exception, a hang,
// > -rss_limit_mb) is a finding.
#include "ac3d_reader.hpp"
#include "fuzz_file.hpp"

#include <cstdlib>
#include <stdexcept>

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try
    {
        const synth::Ac3dModel m = synth::parseAc3d(text, "fuzz.ac");
        for (const synth::Ac3dObject& o : m.objects)
        {
            if (o.vertices.empty() || (!o.normals.empty() && o.normals.size() != o.vertices.size()))
                std::abort();
            for (const synth::Ac3dSurface& s : o.surfaces)
            {
                if (s.refs.size() != s.uv.size() || s.material < 0 ||
                    size_t(s.material) >= m.materials.size())
                    std::abort();
                for (int r : s.refs)
                    if (r < 0 || size_t(r) >= o.vertices.size())
                        std::abort();
                for (const cv::Vec3i& t : synth::surfaceTriangles(s))
                    for (int k = 0; k < 3; ++k)
                        if (t[k] < 0 || size_t(t[k]) >= s.refs.size())
                            std::abort();
            }
        }
        fuzzTrace("fuzz_ac3d_model", "accepted");
    }
    catch (const std::runtime_error& e)
    {
        fuzzTrace("fuzz_ac3d_model", std::string("rejected: ") + e.what());
    }
    return 0;
}
