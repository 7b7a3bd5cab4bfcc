// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The street world's frame loop: a scene is a track with its sky and sun; each view a driving pose
// with cars placed around it. Writes KITTI's layout of values: depth PNGs in 1/256 m.
#include "frame_output.hpp"
#include "street_world.hpp"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

namespace synth {

namespace fs = std::filesystem;

namespace {

using output::num;

std::string streetOptionsKey(const GeneratorOptions& o)
{
    std::ostringstream s;
    s << "world=street-v1 seed=" << o.seed << " size=" << o.height << "x" << o.width
      << " views=" << o.viewsPerScene << " jpeg=" << o.jpeg << " noise=" << num(o.sensorNoise)
      << " blur=" << o.blur << " track=" << (o.track.empty() ? "any" : o.track)
      << " max_depth=" << num(o.maxDepth, 3) << " lidar=" << o.lidar << " msaa=" << o.render.msaa
      << " shadows=" << o.render.shadows << " shadow_size=" << o.render.shadowSize
      << " ssao=" << o.render.ssao;
    return s.str();
}

void writeStreetInfo(const fs::path& dir, const GeneratorOptions& opt, const Intrinsics& K, int frames)
{
    using J = tstdepth_samples::JsonWriter;
    J js;
    js.beginObject(std::string(), true)
        .value("generator", "tstdepth_synth")
        .value("world", "street-v1")
        .value("seed", (unsigned long long)opt.seed)
        .value("count", opt.count)
        .value("frames", frames)
        .value("views_per_scene", opt.viewsPerScene);
    output::writeIntrinsics(js, K);
    js.value("camera", "KITTI P2 (2011-09-26), scaled to the image size")
        .value("depth_unit", "1/256 m")
        .value("max_depth_m", J::fixed(opt.maxDepth, 3))
        .value("lidar", opt.lidar)
        .value("options", streetOptionsKey(opt))
        .end();
    std::ofstream(dir / "info.json", std::ios::binary) << js.str();
}

std::string vec3Json(const Vec3& v)
{
    return "[" + num(v[0], 4) + ", " + num(v[1], 4) + ", " + num(v[2], 4) + "]";
}

struct StreetFrame
{
    int frame = 0, sceneIndex = 0, view = 0;
    std::string sceneName, rgbRel, depthRel, lidarRel, instRel;
    Mat4 pose;
    double roadHeight = 0;
    std::vector<street::Vehicle> vehicles;
};

std::string streetMetadata(const Scene& scene, street::StreetLibrary& lib, const street::Track& track,
                           const Intrinsics& K, const GeneratorOptions& opt, const StreetFrame& f,
                           const cv::Mat& instance)
{
    std::map<int, int> pix;
    for (int y = 0; y < instance.rows; ++y)
    {
        const int* p = instance.ptr<int>(y);
        for (int x = 0; x < instance.cols; ++x)
            ++pix[p[x]];
    }
    const cv::Vec3d hpr = output::poseAngles(f.pose);
    using J = tstdepth_samples::JsonWriter;
    J js;
    js.beginObject()
        .value("frame", f.frame)
        .value("scene", f.sceneName)
        .value("scene_index", f.sceneIndex)
        .value("view", f.view)
        .value("world", "street-v1")
        .value("track", track.name)
        .value("rgb", f.rgbRel)
        .value("depth", f.depthRel)
        .value("depth_unit",
               "1/256 m (KITTI), z along the optical axis, 0 = invalid (sky, beyond max_depth_m)")
        .value("max_depth_m", J::fixed(opt.maxDepth, 3));
    if (opt.lidar)
        js.value("lidar_depth", f.lidarRel)
            .value(
                "lidar",
                "64 beams (HDL-64E elevations, +2 to -24.33 deg), 0.09 deg azimuth, from the camera centre");
    js.value("instance", f.instRel).value("instance_encoding", "uint16 id, 0 = sky, 1 = track, >= 10 cars");
    js.beginObject("intrinsics", true);
    output::writeIntrinsics(js, K);
    js.end();
    js.value("camera_height_above_road_m", J::fixed(hpr[0] - f.roadHeight, 4))
        .value("camera_pitch_deg", J::fixed(hpr[1], 3))
        .value("camera_roll_deg", J::fixed(hpr[2], 3))
        .value("camera_frame", "OpenCV: x right, y down, z forward")
        .value("world_frame", "metres, z up (the TORCS track's y up turned to z up)");
    js.beginArray("camera_to_world", true);
    for (int r = 0; r < 4; ++r)
    {
        js.beginArray();
        for (int c = 0; c < 4; ++c)
            js.element(J::fixed(f.pose(r, c), 7));
        js.end();
    }
    js.end();
    if (!scene.lights.empty())
    {
        const Vec3 d = scene.lights[0].position / cv::norm(scene.lights[0].position);
        js.beginArray("sun_direction", true)
            .element(J::fixed(d[0], 4))
            .element(J::fixed(d[1], 4))
            .element(J::fixed(d[2], 4))
            .end();
    }
    js.value("sky",
             scene.hdri >= 0 ? fs::path(lib.hdriPath(scene.hdri)).filename().string() : std::string("plain"));
    js.beginArray("vehicles");
    for (size_t i = 0; i < f.vehicles.size(); ++i)
    {
        const street::Vehicle& v = f.vehicles[i];
        const int id = int(10 + i);
        js.beginObject(std::string(), true)
            .value("id", id)
            .value("car", lib.carName(v.car))
            .value("parked", v.parked)
            .value("position", vec3Json(v.position))
            .value("yaw", J::fixed(v.yaw, 4))
            .value("pixels", pix.count(id) ? pix[id] : 0)
            .end();
    }
    js.end();
    js.beginArray("credits", true).end();
    js.beginArray("asset_credits", true);
    for (const std::string& a : scene.assetCredits)
        js.element(a);
    js.end().end();
    return js.str();
}

// list_lidar.txt: list.txt with the LiDAR-like depth in the second column.
void writeLidarList(const fs::path& dir)
{
    std::ifstream in(dir / "list.txt");
    std::ofstream out(dir / "list_lidar.txt", std::ios::trunc);
    for (std::string rgb, depth; in >> rgb >> depth;)
    {
        const size_t k = depth.rfind("sync_depth_");
        out << rgb << " "
            << (k == std::string::npos ? depth : depth.substr(0, k) + "lidar_depth_" + depth.substr(k + 11))
            << "\n";
    }
}

}  // namespace

GeneratorStats runStreetGenerator(const GeneratorOptions& opt)
{
    if (opt.output.empty())
        throw std::runtime_error("--output=DIR is required");
    if (opt.count < 1)
        throw std::runtime_error("--count must be at least 1");
    if (opt.width < 16 || opt.height < 16 || opt.width > 8192 || opt.height > 8192)
        throw std::runtime_error("--size must be HxW with both sides in [16, 8192], e.g. 384x1280");
    if (!(opt.maxDepth > 0 && opt.maxDepth <= 255))
        throw std::runtime_error(
            "--max-depth must be in (0, 255] metres (KITTI's 16-bit code ends at 256 m), got " +
            num(opt.maxDepth, 3));
    if (opt.kinectNoise)
        throw std::runtime_error(
            "--kinect-noise is for the indoor world; use --lidar for KITTI-like sparse depth");
    const auto t0 = std::chrono::steady_clock::now();
    street::StreetLibrary lib(opt.torcsDir);
    if (lib.trackNames().empty())
        throw std::runtime_error("no TORCS road tracks in " + opt.torcsDir +
                                 "/tracks/road: install the Debian package torcs-data");
    std::vector<int> tracks;
    for (size_t i = 0; i < lib.trackNames().size(); ++i)
        if (opt.track.empty() || lib.trackNames()[i] == opt.track)
            tracks.push_back(int(i));
    if (tracks.empty())
    {
        std::string names;
        for (const std::string& n : lib.trackNames())
            names += (names.empty() ? "" : ", ") + n;
        throw std::runtime_error("--track: no road track '" + opt.track + "' in " + opt.torcsDir +
                                 ": choose one of " + names);
    }
    if (lib.hdriCount() == 0)
    {
        if (!opt.allowMissingAssets)
            throw std::runtime_error("no HDRI skies: install the Debian package blender-data, or pass "
                                     "--allow-missing-assets for a plain sky");
        if (opt.progress)
            std::cerr << "tstdepth_synth: rendering without HDRI skies (blender-data)\n";
    }
    const Intrinsics K = street::kittiCamera(opt.width, opt.height);
    const fs::path dir = fs::path(opt.output);
    output::prepareOutputFolder(dir, opt.resume);
    std::mutex creditsMu;
    std::map<std::string, std::string> credits;
    output::ResumePoint rp;
    if (opt.resume)
        rp = output::findResumePoint(dir, streetOptionsKey(opt), credits);
    GeneratorStats st;
    st.frames = rp.frames;
    if (st.frames >= opt.count)
    {
        if (opt.progress)
            std::cerr << "tstdepth_synth: " << dir.string() << " already has " << st.frames << " frames\n";
        return st;
    }
    writeStreetInfo(dir, opt, K, st.frames);
    output::FrameList list(dir / "list.txt", rp.frames > 0, rp.frames);
    Renderer R(K, opt.render);
    if (opt.progress)
        std::cerr << "tstdepth_synth: street world, " << tracks.size() << " track(s), " << lib.carCount()
                  << " cars, renderer " << R.glRenderer() << "\n";
    const auto hdri = [&lib](int i) { return lib.hdri(i); };
    output::WorkQueue pool(std::max(1, opt.threads));
    const std::string ext = opt.jpeg ? ".jpg" : ".png";
    int sceneIdx = rp.sceneIndex, emptyScenes = 0, firstView = rp.lastView + 1,
        sceneFirstFrame = rp.frames > 0 ? rp.sceneFirstFrame : 0;
    while (st.frames < opt.count && !output::stopRequested())
    {
        const uint64_t sceneSeed = hashCombine(opt.seed, uint64_t(sceneIdx));
        Rng sr(sceneSeed);
        const int ti = tracks[size_t(sr.randint(int(tracks.size())))];
        const int thisScene = sceneIdx++;
        const street::Track* track = nullptr;
        try
        {
            track = &lib.track(ti);
        }
        catch (const std::exception& e)
        {  // the same track fails on every run, so resumed runs skip the same scenes
            if (opt.progress)
                std::cerr << "\ntstdepth_synth: skipping track " << lib.trackNames()[size_t(ti)] << ": "
                          << e.what() << "\n";
            if (++emptyScenes > 50 + opt.count)
                throw std::runtime_error("no track could be loaded; is torcs-data complete?");
            firstView = 0;
            continue;
        }
        const Scene base = street::streetScene(lib, *track, ti, sr);
        char sname[96];
        std::snprintf(sname, sizeof(sname), "%s_%04d", track->name.c_str(), thisScene);
        const std::string sceneName = sname;
        int made = 0;
        const int views = std::min(opt.viewsPerScene, opt.count - sceneFirstFrame);
        for (int v = firstView; v < views && st.frames < opt.count && !output::stopRequested(); ++v)
        {
            Rng vr(hashCombine(sceneSeed, 1000 + uint64_t(v)));
            RenderOutput out;
            auto scene = std::make_shared<Scene>(base);
            StreetFrame f;
            bool ok = false;
            for (int attempt = 0; attempt < 20 && !ok; ++attempt)
            {
                int section = 0;
                f.pose = street::sampleDrivingPose(*track, vr, &section);
                f.roadHeight = track->road[size_t(section)].center[2];
                *scene = base;
                f.vehicles = street::placeVehicles(*scene, lib, *track, f.pose, vr);
                const Vec3 cam(f.pose(0, 3), f.pose(1, 3), f.pose(2, 3)), fwd(f.pose(0, 2), f.pose(1, 2), 0);
                scene->shadowFocus = cam + fwd * 35.0;
                scene->shadowRadius = 60;
                R.setScene(*scene, hdri);
                R.renderGeometry(f.pose, out);
                ok = street::acceptStreetView(out.depth, opt.maxDepth);
                if (!ok)
                    ++st.rejected;
            }
            if (!ok)
                continue;
            R.renderColor(f.pose, out);
            f.frame = st.frames++;
            f.sceneIndex = thisScene;
            f.view = v;
            f.sceneName = sceneName;
            ++made;
            char fn[64];
            std::snprintf(fn, sizeof(fn), "%05d", f.frame);
            f.rgbRel = sceneName + "/rgb_" + fn + ext;
            f.depthRel = sceneName + "/sync_depth_" + fn + ".png";
            f.lidarRel = sceneName + "/lidar_depth_" + fn + ".png";
            f.instRel = sceneName + "/instance_" + fn + ".png";
            fs::create_directories(dir / sceneName);
            const uint64_t frameSeed = hashCombine(sceneSeed, 5000 + uint64_t(v));
            auto job = [&, scene, out, f, frameSeed, track, fnS = std::string(fn)]() {
                Rng fr(frameSeed);
                const cv::Mat rgb = toneMap(out.color, fr, opt.sensorNoise, opt.blur);
                std::vector<int> params;
                if (opt.jpeg)
                    params = {cv::IMWRITE_JPEG_QUALITY, 95};
                else
                    params = {cv::IMWRITE_PNG_COMPRESSION, 1};
                if (!cv::imwrite((dir / f.rgbRel).string(), rgb, params))
                    throw std::runtime_error("cannot write " + f.rgbRel);
                const std::vector<int> png = {cv::IMWRITE_PNG_COMPRESSION, 1};
                if (!cv::imwrite((dir / f.depthRel).string(), street::depthToKitti(out.depth, opt.maxDepth),
                                 png))
                    throw std::runtime_error("cannot write " + f.depthRel);
                if (opt.lidar &&
                    !cv::imwrite((dir / f.lidarRel).string(),
                                 street::depthToKitti(street::lidarSample(out.depth, K), opt.maxDepth), png))
                    throw std::runtime_error("cannot write " + f.lidarRel);
                cv::Mat ids;
                out.instance.convertTo(ids, CV_16U);
                if (!cv::imwrite((dir / f.instRel).string(), ids, png))
                    throw std::runtime_error("cannot write " + f.instRel);
                const std::string js = streetMetadata(*scene, lib, *track, K, opt, f, out.instance);
                const fs::path metaPath = dir / (f.sceneName + "/meta_" + fnS + ".json");
                std::ofstream mf(metaPath);
                mf << js;
                mf.close();
                if (!mf)
                    throw std::runtime_error("cannot write " + metaPath.string());
                {
                    std::lock_guard<std::mutex> lk(creditsMu);
                    for (const std::string& l : scene->assetCredits)
                        credits[l] = l;
                }
                list.done(f.frame, f.rgbRel, f.depthRel);
            };
            pool.push(job);
            if (opt.progress)
            {
                const double sec =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                std::fprintf(stderr, "\r%d/%d frames, %d scenes, %.2f frames/s ", st.frames, opt.count,
                             sceneIdx, (st.frames - rp.frames) / std::max(sec, 1e-9));
                std::fflush(stderr);
            }
        }
        firstView = 0;
        sceneFirstFrame = st.frames;
        if (made == 0 && ++emptyScenes > 50 + opt.count)
            throw std::runtime_error(
                "no acceptable street views found; the tracks or the view test look broken");
    }
    pool.finish();
    if (opt.progress)
        std::fprintf(stderr, "\n");
    st.scenes = sceneIdx - rp.sceneIndex;
    st.interrupted = st.frames < opt.count;
    {
        std::ofstream cf(dir / "CREDITS.txt");
        cf << "Attribution for the assets in this data set (tstdepth_synth --world=street):\n"
              "  race tracks and cars: TORCS (Debian package torcs-data; GPL-2+, the tracks also Free Art "
              "License), by the TORCS authors (torcs.sourceforge.net);\n"
              "  skies: Blender studio-light HDRIs (blender-data; CC0, Greg Zaal, HDRI Haven).\n"
              "Used in these frames:\n";
        for (auto& kv : credits)
            cf << "  " << kv.first << "\n";
    }
    if (opt.lidar)
        writeLidarList(dir);
    writeStreetInfo(dir, opt, K, st.frames);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

}  // namespace synth
