// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The street world: TORCS tracks as meshes, their roads as cross-sections, cars, sky and sun,
// KITTI's camera and LiDAR.
#include "street_world.hpp"
#include "sgi_image.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace synth { namespace street {

namespace fs = std::filesystem;

Intrinsics kittiCamera(int width, int height)
{
    Intrinsics k;
    k.width = 1242;
    k.height = 375;
    k.fx = k.fy = 721.5377;
    k.cx = 609.5593;
    k.cy = 172.854;
    return k.scaled(width, height);
}

std::vector<RoadSection> roadSections(const Ac3dModel& model)
{
    std::vector<RoadSection> out;
    for (const Ac3dObject& o : model.objects)
    {
        if (o.name.compare(0, 4, "TKMN") != 0)
            continue;
        for (const Ac3dSurface& s : o.surfaces)
        {
            if (s.kind != Ac3dSurface::TriangleStrip || s.refs.size() < 4)
                continue;
            std::vector<RoadSection> strip;
            for (size_t i = 0; i + 1 < s.refs.size(); i += 2)
            {
                const Vec3 a(acToWorld(o.vertices[size_t(s.refs[i])])),
                    b(acToWorld(o.vertices[size_t(s.refs[i + 1])]));
                RoadSection r;
                r.center = 0.5 * (a + b);
                Vec3 across(a[0] - b[0], a[1] - b[1], 0);
                r.width = cv::norm(a - b);
                if (cv::norm(across) < 0.5)
                    continue;  // a degenerate pair
                r.across = across / cv::norm(across);
                r.camber = std::atan2(a[2] - b[2], cv::norm(across));
                strip.push_back(r);
            }
            if (strip.size() < 2)
                continue;
            for (size_t i = 0; i < strip.size(); ++i)
            {
                const Vec3 d = i + 1 < strip.size() ? strip[i + 1].center - strip[i].center
                                                    : strip[i].center - strip[i - 1].center;
                Vec3 along(d[0], d[1], 0);
                const double n = cv::norm(along);
                strip[i].slope = n > 1e-3 ? std::atan2(d[2], n) : 0.0;
                // Perpendicular to the pair when the centres coincide (a pair repeated in the strip).
                strip[i].along = n > 1e-3 ? along / n : Vec3(-strip[i].across[1], strip[i].across[0], 0);
            }
            out.insert(out.end(), strip.begin(), strip.end());
        }
    }
    return out;
}

std::shared_ptr<Mesh> meshFromAc3d(const Ac3dModel& model,
                                   const std::function<cv::Mat(const std::string&)>& loadTexture)
{
    auto mesh = std::make_shared<Mesh>();
    std::map<std::string, int> textureIndex;  // name -> index into mesh->textures, -1 when unreadable
    std::map<std::pair<int, int>, std::vector<uint32_t>> groups;  // (texture, material) -> indices
    for (const Ac3dObject& o : model.objects)
    {
        int tex = -1;
        if (!o.texture.empty())
        {
            auto it = textureIndex.find(o.texture);
            if (it == textureIndex.end())
            {
                cv::Mat img = loadTexture(o.texture);
                int idx = -1;
                if (!img.empty())
                {
                    idx = int(mesh->textures.size());
                    mesh->textures.push_back(img);
                }
                it = textureIndex.emplace(o.texture, idx).first;
            }
            tex = it->second;
        }
        for (const Ac3dSurface& s : o.surfaces)
        {
            std::vector<uint32_t>& idx = groups[{tex, s.material}];
            for (const cv::Vec3i& t : surfaceTriangles(s))
            {
                Vec3 p[3];
                for (int k = 0; k < 3; ++k)
                    p[k] = Vec3(acToWorld(o.vertices[size_t(s.refs[size_t(t[k])])]));
                Vec3 fn = (p[1] - p[0]).cross(p[2] - p[0]);
                const double fl = cv::norm(fn);
                if (fl < 1e-12)
                    continue;
                fn /= fl;
                for (int k = 0; k < 3; ++k)
                {
                    const size_t r = size_t(t[k]);
                    const Vec3 n =
                        (s.smooth && !o.normals.empty()) ? Vec3(acToWorld(o.normals[size_t(s.refs[r])])) : fn;
                    const cv::Vec2f uv = s.uv[r].mul(o.texrep) + o.texoff;
                    idx.push_back(uint32_t(mesh->vertices.size() / 8));
                    mesh->addVertex(p[k], n, uv[0],
                                    1.0 - uv[1]);  // AC3D's v points up, the images' rows down
                }
            }
        }
    }
    for (auto& kv : groups)
    {
        if (kv.second.empty())
            continue;
        Material m;
        const Ac3dMaterial& am = model.materials[size_t(kv.first.second)];
        m.kd = am.rgb;
        m.ks = am.specular * 0.3f;
        m.ns = std::max(1.f, am.shininess);
        m.texture = kv.first.first;
        if (m.texture >= 0)
        {
            const cv::Mat& img = mesh->textures[size_t(m.texture)];
            if (img.channels() == 4)
            {
                std::vector<cv::Mat> ch;
                cv::split(img, ch);
                double minAlpha = 255;
                cv::minMaxLoc(ch[3], &minAlpha);
                m.alphaTest = minAlpha < 128;
            }
        }
        MeshGroup g;
        g.first = uint32_t(mesh->indices.size());
        g.count = uint32_t(kv.second.size());
        g.material = int(mesh->materials.size());
        mesh->materials.push_back(m);
        mesh->indices.insert(mesh->indices.end(), kv.second.begin(), kv.second.end());
        mesh->groups.push_back(g);
    }
    mesh->computeBounds();
    return mesh;
}

namespace {
constexpr double kGridCell = 20.0;
std::pair<int, int> cellOf(const Vec3& p)
{
    return {int(std::floor(p[0] / kGridCell)), int(std::floor(p[1] / kGridCell))};
}
}  // namespace

int Track::nearestSection(const Vec3& p) const
{
    const auto c = cellOf(p);
    int best = -1;
    double bestD = 1e300;
    for (int ring = 0; ring < 64 && (best < 0 || ring <= 1 + int(std::sqrt(bestD) / kGridCell)); ++ring)
        for (int dx = -ring; dx <= ring; ++dx)
            for (int dy = -ring; dy <= ring; ++dy)
            {
                if (std::max(std::abs(dx), std::abs(dy)) != ring)
                    continue;
                auto it = grid.find({c.first + dx, c.second + dy});
                if (it == grid.end())
                    continue;
                for (int i : it->second)
                {
                    const Vec3 d = road[size_t(i)].center - p;
                    const double d2 = d[0] * d[0] + d[1] * d[1];
                    if (d2 < bestD)
                        bestD = d2, best = i;
                }
            }
    return best;
}

StreetLibrary::StreetLibrary(const std::string& torcsRoot, const std::string& hdriDir) : root_(torcsRoot)
{
    std::error_code ec;
    const fs::path roads = fs::path(torcsRoot) / "tracks" / "road";
    if (fs::is_directory(roads, ec))
        for (const auto& e : fs::directory_iterator(roads, ec))
            if (fs::exists(e.path() / (e.path().filename().string() + ".acc"), ec))
                trackNames_.push_back(e.path().filename().string());
    std::sort(trackNames_.begin(), trackNames_.end());
    const fs::path cars = fs::path(torcsRoot) / "cars";
    if (fs::is_directory(cars, ec))
        for (const auto& e : fs::directory_iterator(cars, ec))
        {
            const std::string n = e.path().filename().string();
            // car1-ow1 is an open-wheel racer, unlike anything on a street.
            if (n != "car1-ow1" && fs::exists(e.path() / (n + ".acc"), ec))
                carNames_.push_back(n);
        }
    std::sort(carNames_.begin(), carNames_.end());
    for (const char* n : {"city", "courtyard", "forest", "sunrise", "sunset"})
    {
        const fs::path p = fs::path(hdriDir) / (std::string(n) + ".exr");
        if (fs::exists(p, ec))
            hdris_.push_back(p.string());
    }
}

cv::Mat StreetLibrary::texture(const std::string& name, const std::vector<std::string>& dirs)
{
    const std::string base = fs::path(name).filename().string();
    for (const std::string& d : dirs)
    {
        const fs::path p = fs::path(d) / base;
        std::error_code ec;
        if (!fs::exists(p, ec))
            continue;
        const std::string key = p.string();
        auto it = textures_.find(key);
        if (it != textures_.end())
            return it->second;
        cv::Mat img;
        const std::string ext = p.extension().string();
        try
        {
            img = (ext == ".rgb" || ext == ".rgba" || ext == ".sgi" || ext == ".bw")
                      ? readSgiImage(key)
                      : cv::imread(key, cv::IMREAD_UNCHANGED);
        }
        catch (const std::exception&)
        {
            img.release();  // an unreadable texture leaves the surface in its material colour
        }
        if (!img.empty() && img.depth() != CV_8U)
            img.release();
        if (!img.empty() && img.channels() == 1)
            cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
        const int maxSide = 512;
        if (!img.empty() && std::max(img.cols, img.rows) > maxSide)
        {
            const double s = double(maxSide) / std::max(img.cols, img.rows);
            cv::resize(img, img, cv::Size(), s, s, cv::INTER_AREA);
        }
        textures_[key] = img;
        return img;
    }
    return cv::Mat();
}

const Track& StreetLibrary::track(int i)
{
    if (i < 0 || size_t(i) >= trackNames_.size())
        throw std::runtime_error("no track " + std::to_string(i));
    auto it = tracks_.find(i);
    if (it != tracks_.end())
        return it->second;
    Track t;
    t.name = trackNames_[size_t(i)];
    const fs::path dir = fs::path(root_) / "tracks" / "road" / t.name;
    t.path = (dir / (t.name + ".acc")).string();
    const Ac3dModel model = readAc3dFile(t.path);
    const std::vector<std::string> dirs = {dir.string(), (fs::path(root_) / "data" / "textures").string()};
    t.mesh = meshFromAc3d(model, [&](const std::string& n) { return texture(n, dirs); });
    t.road = roadSections(model);
    if (t.road.empty())
        throw std::runtime_error(t.path + " has no main-road strips (TKMN objects): not a TORCS road track");
    for (size_t k = 0; k < t.road.size(); ++k)
        t.grid[cellOf(t.road[k].center)].push_back(int(k));
    return tracks_.emplace(i, std::move(t)).first->second;
}

std::shared_ptr<Mesh> StreetLibrary::car(int i)
{
    auto it = cars_.find(i);
    if (it != cars_.end())
        return it->second;
    const fs::path dir = fs::path(root_) / "cars" / carNames_[size_t(i)];
    const Ac3dModel model = readAc3dFile((dir / (carNames_[size_t(i)] + ".acc")).string());
    const std::vector<std::string> dirs = {dir.string(), (fs::path(root_) / "data" / "textures").string()};
    std::shared_ptr<Mesh> m = meshFromAc3d(model, [&](const std::string& n) { return texture(n, dirs); });
    // Centre it over the origin, wheels at z = 0 (TORCS cars: length along x already).
    const Vec3 shift(-(m->bmin[0] + m->bmax[0]) / 2, -(m->bmin[1] + m->bmax[1]) / 2, -m->bmin[2]);
    for (size_t v = 0; v + 7 < m->vertices.size(); v += 8)
        for (int k = 0; k < 3; ++k)
            m->vertices[v + size_t(k)] += float(shift[k]);
    m->computeBounds();
    cars_[i] = m;
    return m;
}

// The street camera sees about a quarter of the panorama (81 degrees) across 1280 px: keep the file's resolution.
cv::Mat StreetLibrary::hdri(int i)
{
    auto it = hdriCache_.find(i);
    if (it != hdriCache_.end())
        return it->second;
    cv::Mat img = loadHdriRgb(hdris_[size_t(i)]);
    hdriCache_[i] = img;
    return img;
}

Scene streetScene(StreetLibrary& lib, const Track& track, Rng& rng)
{
    Scene s;
    s.roomType = "street-" + track.name;
    Instance ti;
    ti.mesh = track.mesh;
    ti.id = 1;
    ti.label = "track";
    ti.item = -1;
    s.instances.push_back(ti);
    s.hdri = lib.hdriCount() ? rng.randint(int(lib.hdriCount())) : -1;
    s.hdriYaw = rng.uniform(0, 2 * CV_PI);
    // Daylight: the sun 20-65 degrees high, warm to neutral; a blue sky's ambient, dimmer from below.
    const double elev = rng.uniform(20, 65) * CV_PI / 180, azim = rng.uniform(0, 2 * CV_PI);
    const double dist = 5000;
    Light sun;
    sun.directional = true;
    sun.position =
        Vec3(std::cos(elev) * std::cos(azim), std::cos(elev) * std::sin(azim), std::sin(elev)) * dist;
    const float warm = float(rng.uniform(0, 0.25));
    sun.color = cv::Vec3f(1.f, 1.f - 0.3f * warm, 1.f - 0.6f * warm);
    sun.intensity = float(rng.uniform(2.5, 5.0) * dist * dist);
    s.lights.push_back(sun);
    const float amb = float(rng.uniform(0.35, 0.7));
    s.ambientSky = cv::Vec3f(0.75f, 0.85f, 1.0f) * amb;
    s.ambientGround = cv::Vec3f(0.45f, 0.42f, 0.38f) * amb;
    s.skyColor = cv::Vec3f(0.45f, 0.6f, 0.9f);
    s.assetCredits.push_back("track " + track.name + ": TORCS (torcs-data; GPL-2+ / Free Art License), " +
                             fs::path(track.path).filename().string());
    if (s.hdri >= 0)
        s.assetCredits.push_back("sky " + fs::path(lib.hdriPath(s.hdri)).filename().string() +
                                 ": Blender studio light (blender-data; CC0, Greg Zaal / HDRI Haven)");
    return s;
}

Mat4 sampleDrivingPose(const Track& track, Rng& rng, int* sectionOut)
{
    const int si = rng.randint(int(track.road.size()));
    const RoadSection& r = track.road[size_t(si)];
    // A lane centre: a quarter of the width either side of the middle, +-0.4 m.
    const double lateral = (rng.chance(0.5) ? 1 : -1) * r.width * 0.25 + rng.uniform(-0.4, 0.4);
    const Vec3 ground = r.center + r.across * lateral;
    const double way = rng.chance(0.5) ? 1 : -1;
    const Vec3 dir = r.along * way;
    const double yaw = std::atan2(dir[1], dir[0]) + rng.normal() * 2.0 * CV_PI / 180;
    // Looking along -along, the slope falls and the camber's side is on the left.
    const double pitch = way * r.slope + rng.normal() * 1.0 * CV_PI / 180,
                 roll = way * r.camber + rng.normal() * 0.7 * CV_PI / 180;
    if (sectionOut)
        *sectionOut = si;
    return cameraPose(ground + Vec3(0, 0, kCameraHeight), yaw, pitch, roll);
}

std::vector<Vehicle> placeVehicles(Scene& scene, StreetLibrary& lib, const Track& track, const Mat4& pose,
                                   Rng& rng)
{
    std::vector<Vehicle> placed;
    if (lib.carCount() == 0)
        return placed;
    const Vec3 cam(pose(0, 3), pose(1, 3), pose(2, 3));
    Vec3 fwd(pose(0, 2), pose(1, 2), 0);
    fwd /= std::max(1e-9, cv::norm(fwd));
    const int n = rng.randint(9);  // 0-8 cars
    uint32_t nextId = 10;
    for (int k = 0, tries = 0; k < n && tries < 40; ++tries)
    {
        const bool parked = rng.chance(0.4);
        const double ahead = rng.uniform(7, 60), side = rng.uniform(-6, 6);
        const Vec3 guess = cam + fwd * ahead + Vec3(-fwd[1], fwd[0], 0) * side;
        const int si = track.nearestSection(guess);
        if (si < 0)
            continue;
        const RoadSection& r = track.road[size_t(si)];
        const double half = r.width / 2;
        const double lateral = parked ? (rng.chance(0.5) ? 1 : -1) * (half - 1.1)
                                      : (rng.chance(0.5) ? 1 : -1) * r.width * 0.25 + rng.uniform(-0.3, 0.3);
        const Vec3 p = r.center + r.across * lateral;
        const Vec3 d = p - cam;
        if (std::hypot(d[0], d[1]) < 6.5)
            continue;  // not on top of the camera's own car
        bool clash = false;
        for (const Vehicle& v : placed)
            clash |= std::hypot(v.position[0] - p[0], v.position[1] - p[1]) < 5.5;
        if (clash)
            continue;
        Vehicle v;
        v.car = rng.randint(int(lib.carCount()));
        v.position = p;
        v.parked = parked;
        const Vec3 dir = rng.chance(0.5) ? r.along : -r.along;
        v.yaw = std::atan2(dir[1], dir[0]) + rng.normal() * (parked ? 3.0 : 1.5) * CV_PI / 180;
        Instance in;
        in.mesh = lib.car(v.car);
        const double c = std::cos(v.yaw), s = std::sin(v.yaw);
        in.model = Mat4(c, -s, 0, p[0], s, c, 0, p[1], 0, 0, 1, p[2], 0, 0, 0, 1);
        in.id = nextId++;
        in.label = "car";
        in.center = p;
        in.size = in.mesh->bmax - in.mesh->bmin;
        in.yaw = v.yaw;
        scene.instances.push_back(in);
        placed.push_back(v);
        ++k;
    }
    return placed;
}

std::vector<double> lidarBeamElevations()
{
    std::vector<double> e;
    for (int i = 0; i < 32; ++i)
        e.push_back(2.0 - i * (2.0 + 8.33) / 31.0);
    for (int i = 0; i < 32; ++i)
        e.push_back(-8.83 - i * (24.33 - 8.83) / 31.0);
    return e;
}

cv::Mat lidarSample(const cv::Mat& depth, const Intrinsics& K, const Mat3& cameraFromLidar)
{
    CV_Assert(depth.type() == CV_32F && depth.rows == K.height && depth.cols == K.width);
    cv::Mat out(depth.size(), CV_32F, cv::Scalar(0));
    const double step = 0.09 * CV_PI / 180;
    for (double elevDeg : lidarBeamElevations())
    {
        const double e = elevDeg * CV_PI / 180;
        for (double a = -CV_PI / 2; a <= CV_PI / 2; a += step)
        {
            // LiDAR frame as the camera's: x right, y down, z forward.
            const Vec3 d =
                cameraFromLidar * Vec3(std::cos(e) * std::sin(a), -std::sin(e), std::cos(e) * std::cos(a));
            if (d[2] <= 1e-6)
                continue;
            const int u = int(std::lround(K.fx * d[0] / d[2] + K.cx)),
                      v = int(std::lround(K.fy * d[1] / d[2] + K.cy));
            if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows)
                continue;
            out.at<float>(v, u) = depth.at<float>(v, u);
        }
    }
    return out;
}

cv::Mat depthToKitti(const cv::Mat& d, double maxDepth)
{
    CV_Assert(d.type() == CV_32F && maxDepth > 0 && maxDepth <= 255.0);
    cv::Mat out(d.size(), CV_16U);
    for (int y = 0; y < d.rows; ++y)
    {
        const float* s = d.ptr<float>(y);
        uint16_t* o = out.ptr<uint16_t>(y);
        for (int x = 0; x < d.cols; ++x)
            o[x] = (s[x] > 0 && s[x] <= maxDepth) ? uint16_t(std::lround(double(s[x]) * 256.0)) : uint16_t(0);
    }
    return out;
}

bool acceptStreetView(const cv::Mat& d, double maxDepth)
{
    CV_Assert(d.type() == CV_32F);
    size_t valid = 0, nearPx = 0;
    for (int y = 0; y < d.rows; ++y)
    {
        const float* p = d.ptr<float>(y);
        for (int x = 0; x < d.cols; ++x)
        {
            valid += p[x] > 0 && p[x] <= maxDepth;
            nearPx += p[x] > 0 && p[x] < 2.0f;
        }
    }
    const double n = double(d.total());
    if (valid < 0.35 * n || nearPx > 0.03 * n)
        return false;
    const cv::Rect road(d.cols / 3, d.rows - std::max(1, d.rows / 10), std::max(1, d.cols / 3),
                        std::max(1, d.rows / 10));
    const cv::Mat bottom = d(road);
    return cv::countNonZero(bottom > 0) >= 0.9 * double(bottom.total());
}

}  // namespace street
}  // namespace synth
