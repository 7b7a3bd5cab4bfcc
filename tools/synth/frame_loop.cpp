// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// runFrameLoop (frame_loop.hpp).
#include "frame_loop.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>

namespace synth { namespace output {

void checkCommonOptions(const GeneratorOptions& opt)
{
    if (opt.output.empty())
        throw std::runtime_error("--output=DIR is required");
    if (opt.count < 1)
        throw std::runtime_error("--count must be at least 1");
    if (opt.width < 16 || opt.height < 16 || opt.width > 8192 || opt.height > 8192)
        throw std::runtime_error("--size must be HxW with both sides in [16, 8192], e.g. 240x320");
}

GeneratorStats runFrameLoop(const GeneratorOptions& opt, const Intrinsics& K, World& world)
{
    checkCommonOptions(opt);
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path dir = fs::path(opt.output);
    prepareOutputFolder(dir, opt.resume);
    std::mutex creditsMu;
    std::map<std::string, std::string> credits;  // key -> line
    ResumePoint rp;
    if (opt.resume)
        rp = findResumePoint(dir, world.optionsKey(), credits);
    GeneratorStats st;
    st.frames = rp.frames;
    if (st.frames >= opt.count)
    {
        if (opt.progress)
            std::cerr << "tstdepth_synth: " << dir.string() << " already has " << st.frames << " frames\n";
        return st;
    }
    world.writeInfo(dir, st.frames);
    FrameList list(dir / "list.txt", rp.frames > 0, rp.frames);

    Renderer R(K, opt.render);
    if (opt.progress)
        std::cerr << world.banner(R) << "\n";
    WorkQueue pool(std::max(1, opt.threads));
    const std::string ext = opt.jpeg ? ".jpg" : ".png";
    int sceneIdx = rp.sceneIndex, emptyScenes = 0, firstView = rp.lastView + 1,
        sceneFirstFrame = rp.frames > 0 ? rp.sceneFirstFrame : 0;
    while (st.frames < opt.count && !stopRequested())
    {
        const uint64_t sceneSeed = hashCombine(opt.seed, uint64_t(sceneIdx));
        const int thisScene = sceneIdx++;
        const std::string sceneName = world.beginScene(thisScene, sceneSeed, R);
        int made = 0;
        // The number of views a scene gets depends on the frames made before it, so that a resumed
        // run walks the same views as an uninterrupted one.
        const int views = sceneName.empty() ? 0 : std::min(opt.viewsPerScene, opt.count - sceneFirstFrame);
        for (int v = firstView; v < views && st.frames < opt.count && !stopRequested(); ++v)
        {
            Rng vr(hashCombine(sceneSeed, 1000 + uint64_t(v)));
            Frame f;
            if (!world.findView(v, vr, R, f.pose, f.render, st.rejected))
                continue;
            R.renderColor(f.pose, f.render);
            f.index = st.frames++;
            f.sceneIndex = thisScene;
            f.view = v;
            f.sceneName = sceneName;
            ++made;
            char fn[64];
            std::snprintf(fn, sizeof(fn), "%05d", f.index);
            f.stem = fn;
            f.rgbRel = sceneName + "/rgb_" + fn + ext;
            f.depthRel = sceneName + "/sync_depth_" + fn + ".png";
            f.seed = hashCombine(sceneSeed, 5000 + uint64_t(v));
            fs::create_directories(dir / sceneName);
            std::function<std::vector<std::string>()> write = world.writer(f);
            pool.push([&, write, index = f.index, rgbRel = f.rgbRel, depthRel = f.depthRel]() {
                const std::vector<std::string> lines = write();
                {
                    std::lock_guard<std::mutex> lk(creditsMu);
                    for (const std::string& l : lines)
                        credits[l] = l;
                }
                list.done(index, rgbRel, depthRel);
            });
            if (opt.progress)
            {
                const double sec =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                const int w = 30, fill = int(w * double(st.frames) / opt.count);
                std::fprintf(stderr, "\r[%s%s] %d/%d frames, %d scenes, %.2f frames/s ",
                             std::string(size_t(fill), '#').c_str(),
                             std::string(size_t(w - fill), ' ').c_str(), st.frames, opt.count, sceneIdx,
                             (st.frames - rp.frames) / std::max(sec, 1e-9));
                std::fflush(stderr);
            }
        }
        firstView = 0;
        sceneFirstFrame = st.frames;
        if (made == 0 && ++emptyScenes > 50 + opt.count)
            throw std::runtime_error(world.noViewsMessage());
    }
    pool.finish();
    if (opt.progress)
        std::fprintf(stderr, "\n");
    st.scenes = sceneIdx - rp.sceneIndex;
    st.interrupted = st.frames < opt.count;
    {
        std::ofstream cf(dir / "CREDITS.txt");
        cf << world.creditsHeader();
        for (auto& kv : credits)
            cf << "  " << kv.first << "\n";
    }
    world.writeInfo(dir, st.frames);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

}  // namespace output
}  // namespace synth
