// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The street world's frame loop: a scene is a track with its sky and sun; each view a driving pose
// with cars placed around it. Writes KITTI's layout of values: depth PNGs in 1/256 m.
#include "frame_loop.hpp"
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

std::string streetMetadata(const Scene& scene, street::StreetLibrary& lib, const street::Track& track,
                           const Intrinsics& K, const GeneratorOptions& opt, const output::Frame& f,
                           const std::string& lidarRel, const std::string& instRel, double roadHeight,
                           const std::vector<street::Vehicle>& vehicles, const cv::Mat& instance)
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
        .value("frame", f.index)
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
        js.value("lidar_depth", lidarRel)
            .value(
                "lidar",
                "64 beams (HDL-64E elevations, +2 to -24.33 deg), 0.09 deg azimuth, from the camera centre");
    js.value("instance", instRel).value("instance_encoding", "uint16 id, 0 = sky, 1 = track, >= 10 cars");
    js.beginObject("intrinsics", true);
    output::writeIntrinsics(js, K);
    js.end();
    js.value("camera_height_above_road_m", J::fixed(hpr[0] - roadHeight, 4))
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
    for (size_t i = 0; i < vehicles.size(); ++i)
    {
        const street::Vehicle& v = vehicles[i];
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

namespace {

// The street world: TORCS tracks, KITTI's camera, depth in 1/256 m.
class StreetWorld : public output::World
{
public:
    StreetWorld(const GeneratorOptions& opt, street::StreetLibrary& lib, const std::vector<int>& tracks,
                const Intrinsics& K)
        : opt_(opt), lib_(lib), tracks_(tracks), K_(K)
    {}
    std::string optionsKey() const override { return streetOptionsKey(opt_); }
    void writeInfo(const fs::path& dir, int frames) const override
    {
        writeStreetInfo(dir, opt_, K_, frames);
        if (opt_.lidar)
            writeLidarList(dir);
    }
    std::string creditsHeader() const override
    {
        return "Attribution for the assets in this data set (tstdepth_synth --world=street):\n"
               "  race tracks and cars: TORCS (Debian package torcs-data; GPL-2+, the tracks also Free Art "
               "License), by the TORCS authors (torcs.sourceforge.net);\n"
               "  skies: Blender studio-light HDRIs (blender-data; CC0, Greg Zaal, HDRI Haven).\n"
               "Used in these frames:\n";
    }
    std::string banner(const Renderer& R) const override
    {
        return "tstdepth_synth: street world, " + std::to_string(tracks_.size()) + " track(s), " +
               std::to_string(lib_.carCount()) + " cars, renderer " + R.glRenderer();
    }
    std::string beginScene(int index, uint64_t seed, Renderer&) override
    {
        Rng sr(seed);
        const int ti = tracks_[size_t(sr.randint(int(tracks_.size())))];
        try
        {
            track_ = &lib_.track(ti);
        }
        catch (const std::exception& e)
        {  // the same track fails on every run, so resumed runs skip the same scenes
            if (opt_.progress)
                std::cerr << "\ntstdepth_synth: skipping track " << lib_.trackNames()[size_t(ti)] << ": "
                          << e.what() << "\n";
            return std::string();
        }
        base_ = street::streetScene(lib_, *track_, sr);
        char name[96];
        std::snprintf(name, sizeof(name), "%s_%04d", track_->name.c_str(), index);
        return name;
    }
    // The cars stand around the pose and the sun's shadow map follows the camera, so the renderer
    // gets a scene per pose.
    bool findView(int, Rng& rng, Renderer& R, Mat4& pose, RenderOutput& out, int& rejected) override
    {
        scene_ = std::make_shared<Scene>(base_);
        for (int attempt = 0; attempt < 20; ++attempt)
        {
            int section = 0;
            pose = street::sampleDrivingPose(*track_, rng, &section);
            roadHeight_ = track_->road[size_t(section)].center[2];
            *scene_ = base_;
            vehicles_ = street::placeVehicles(*scene_, lib_, *track_, pose, rng);
            const Vec3 cam(pose(0, 3), pose(1, 3), pose(2, 3)), fwd(pose(0, 2), pose(1, 2), 0);
            scene_->shadowFocus = cam + fwd * 35.0;
            scene_->shadowRadius = 60;
            R.setScene(*scene_, [this](int i) { return lib_.hdri(i); });
            R.renderGeometry(pose, out);
            if (street::acceptStreetView(out.depth, opt_.maxDepth))
                return true;
            ++rejected;
        }
        return false;
    }
    std::function<std::vector<std::string>()> writer(const output::Frame& f) override
    {
        const fs::path dir = opt_.output;
        return [this, dir, f, scene = scene_, track = track_, vehicles = vehicles_,
                roadHeight = roadHeight_]() {
            const RenderOutput& out = f.render;
            Rng fr(f.seed);
            const std::string lidarRel = f.sceneName + "/lidar_depth_" + f.stem + ".png",
                              instRel = f.sceneName + "/instance_" + f.stem + ".png";
            output::writeImage(dir, f.rgbRel, toneMap(out.color, fr, opt_.sensorNoise, opt_.blur), opt_.jpeg);
            output::writeImage(dir, f.depthRel, street::depthToKitti(out.depth, opt_.maxDepth), false);
            if (opt_.lidar)
                output::writeImage(dir, lidarRel,
                                   street::depthToKitti(street::lidarSample(out.depth, K_), opt_.maxDepth),
                                   false);
            cv::Mat ids;
            out.instance.convertTo(ids, CV_16U);
            output::writeImage(dir, instRel, ids, false);
            output::writeText(dir / (f.sceneName + "/meta_" + f.stem + ".json"),
                              streetMetadata(*scene, lib_, *track, K_, opt_, f, lidarRel, instRel, roadHeight,
                                             vehicles, out.instance));
            return scene->assetCredits;
        };
    }
    std::string noViewsMessage() const override
    {
        return "no acceptable street views found; is torcs-data complete, or the view test broken?";
    }

private:
    const GeneratorOptions& opt_;
    street::StreetLibrary& lib_;
    std::vector<int> tracks_;
    Intrinsics K_;
    const street::Track* track_ = nullptr;
    Scene base_;
    std::shared_ptr<Scene> scene_;
    std::vector<street::Vehicle> vehicles_;
    double roadHeight_ = 0;
};

}  // namespace

GeneratorStats runStreetGenerator(const GeneratorOptions& opt)
{
    output::checkCommonOptions(opt);
    if (!(opt.maxDepth > 0 && opt.maxDepth <= 255))
        throw std::runtime_error(
            "--max-depth must be in (0, 255] metres (KITTI's 16-bit code ends at 256 m), got " +
            num(opt.maxDepth, 3));
    if (opt.kinectNoise)
        throw std::runtime_error(
            "--kinect-noise is for the indoor world; use --lidar for KITTI-like sparse depth");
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
    StreetWorld world(opt, lib, tracks, K);
    return output::runFrameLoop(opt, K, world);
}

}  // namespace synth
