// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The frame loop every world of tstdepth_synth runs: scenes from seeds, views per scene, the
// renderer, resuming, the writer threads, list.txt, the stop request, progress and credits. A
// world says only what differs: how a scene is built, how a view is found, what a frame writes.
#pragma once

#include "frame_output.hpp"
#include "synth.hpp"

#include <functional>
#include <string>
#include <vector>

namespace synth { namespace output {

//! A frame as the loop hands it to its world's writer.
struct Frame
{
    int index = 0, sceneIndex = 0, view = 0;
    std::string sceneName, stem;  // stem: the frame's 5-digit number
    std::string rgbRel, depthRel;  // list.txt's columns, relative to the output folder
    uint64_t seed = 0;  // the frame's own seed (tone mapping, noise)
    Mat4 pose;
    RenderOutput render;  // depth, instance and colour passes
};

class World
{
public:
    virtual ~World() {}
    //! Everything that changes the frames except --count (info.json; --resume compares it).
    virtual std::string optionsKey() const = 0;
    virtual void writeInfo(const fs::path& dir, int frames) const = 0;
    //! CREDITS.txt's opening lines; the frames' credit lines follow.
    virtual std::string creditsHeader() const = 0;
    //! The line printed before the first frame (with --progress).
    virtual std::string banner(const Renderer& renderer) const = 0;
    //! Builds scene `index` from `seed` and gives it to the renderer; returns its folder name, or
    //! "" when it has to be skipped (it then counts as a scene without views).
    virtual std::string beginScene(int index, uint64_t seed, Renderer& renderer) = 0;
    //! Finds view `view` of the current scene (poses drawn from `rng`, the geometry pass rendered
    //! and judged, up to the world's attempts; `rejected` counts the poses turned down). False
    //! when none was accepted. The colour pass is the loop's.
    virtual bool findView(int view, Rng& rng, Renderer& renderer, Mat4& pose, RenderOutput& out,
                          int& rejected) = 0;
    //! The job that writes a found frame's files on a writer thread, capturing what it needs of the
    //! current scene; it returns the frame's credit lines.
    virtual std::function<std::vector<std::string>()> writer(const Frame& frame) = 0;
    //! The error when no scene yields a view (a broken asset package or view test).
    virtual std::string noViewsMessage() const = 0;
};

/** Runs `world` to opt.count frames in opt.output at intrinsics K (resuming with opt.resume);
 *  the checks of opt.output, opt.count and the size are done here. */
GeneratorStats runFrameLoop(const GeneratorOptions& opt, const Intrinsics& K, World& world);

//! opt.output, opt.count and the size within their ranges (runFrameLoop checks them first; a world
//! calls it before loading its assets, so that a bad option fails fast).
void checkCommonOptions(const GeneratorOptions& opt);

}  // namespace output
}  // namespace synth
