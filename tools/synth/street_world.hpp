// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The street world (tstdepth_synth --world=street): KITTI-like driving frames on the TORCS race
// tracks (Debian package torcs-data), with TORCS cars on the road, an HDRI sky and a sun.
// World frame as indoors: metres, z up (the AC3D files' y up is turned to z up on loading).
#pragma once

#include "ac3d_reader.hpp"
#include "synth.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace synth { namespace street {

// KITTI's left colour camera (P2 of the raw recordings of 2011-09-26: 1242x375, fx = fy =
// 721.5377, principal point 609.5593, 172.854), scaled to a width x height image.
Intrinsics kittiCamera(int width, int height);
// The camera's height above the road (KITTI's recording car) and the range of the ground truth.
constexpr double kCameraHeight = 1.65;
constexpr double kDefaultMaxDepth = 80.0;

// AC3D (y up) to the world frame (z up): (x, y, z) -> (x, -z, y), a rotation.
inline cv::Vec3f acToWorld(const cv::Vec3f& p)
{
    return {p[0], -p[2], p[1]};
}

// One cross-section of a track's road, from the TORCS track generator's main-road strips (objects
// named TKMN...: vertices in pairs across the road, one pair per cross-section).
struct RoadSection
{
    Vec3 center;  // on the road surface
    Vec3 along;  // unit, horizontal, the direction to the next cross-section of its strip
    Vec3 across;  // unit, horizontal, from the centre to the pair's first vertex
    double width = 0;  // metres between the pair
    double slope = 0;  // radians, the road's rise along `along` (a car on it pitches with it)
    double camber = 0;  // radians, its rise along `across` (a car on it rolls with it)
};
// Cross-sections of every TKMN strip of `model` (in the world frame); strips need 2 pairs at least.
std::vector<RoadSection> roadSections(const Ac3dModel& model);

// The model as one mesh in the world frame: a group per (texture, material), the first texture of
// each object looked up by `loadTexture` (an empty Mat: untextured), textures with cut-out alpha
// (tree billboards) alpha-tested.
std::shared_ptr<Mesh> meshFromAc3d(const Ac3dModel& model,
                                   const std::function<cv::Mat(const std::string&)>& loadTexture);

struct Track
{
    std::string name, path;  // e.g. "street-1", its .acc
    std::shared_ptr<Mesh> mesh;
    std::vector<RoadSection> road;
    // The cross-section nearest to a point (horizontal distance); -1 when the track has none.
    int nearestSection(const Vec3& p) const;
    std::map<std::pair<int, int>, std::vector<int>> grid;  // 20 m cells -> sections
};

// TORCS's road tracks and cars, loaded lazily; HDRI skies from blender-data.
class StreetLibrary
{
public:
    // torcsRoot: /usr/share/games/torcs (tracks/road/*/NAME.acc, cars/*/NAME.acc, data/textures).
    explicit StreetLibrary(const std::string& torcsRoot = "/usr/share/games/torcs",
                           const std::string& hdriDir = "/usr/share/blender/datafiles/studiolights/world");
    const std::vector<std::string>& trackNames() const { return trackNames_; }
    size_t carCount() const { return carNames_.size(); }
    const std::string& carName(int i) const { return carNames_[size_t(i)]; }
    const Track& track(int i);  // throws when the track cannot be loaded or has no road
    std::shared_ptr<Mesh> car(int i);  // length along +x, width along y, wheels at z = 0, centred
    size_t hdriCount() const { return hdris_.size(); }
    const std::string& hdriPath(int i) const { return hdris_[size_t(i)]; }
    cv::Mat hdri(int i);  // float RGB, cached
    const std::string& root() const { return root_; }

private:
    std::string root_;
    std::vector<std::string> trackNames_, carNames_, hdris_;
    std::map<int, Track> tracks_;
    std::map<int, std::shared_ptr<Mesh>> cars_;
    std::map<int, cv::Mat> hdriCache_;
    std::map<std::string, cv::Mat> textures_;
    cv::Mat texture(const std::string& name, const std::vector<std::string>& dirs);
};

// A car placed in a view (for the metadata).
struct Vehicle
{
    int car = -1;
    Vec3 position;
    double yaw = 0;
    bool parked = false;
};

// The sky (an HDRI, or a plain colour without blender-data), the sun (a directional light with a
// shadow map around the camera) and the ambient light of one street scene.
Scene streetScene(StreetLibrary& lib, const Track& track, Rng& rng);
// A KITTI-like pose on the road: 1.65 m above a random point of a random lane, looking along the
// road (either way), pitched and rolled with the road's slope and camber plus the jitter of a car
// on its suspension; `sectionOut` the cross-section it stands on.
Mat4 sampleDrivingPose(const Track& track, Rng& rng, int* sectionOut = nullptr);
// Adds cars ahead of the camera (in the lanes, both directions) and parked at the road's sides;
// returns what was placed. Instance ids from 10.
std::vector<Vehicle> placeVehicles(Scene& scene, StreetLibrary& lib, const Track& track, const Mat4& pose,
                                   Rng& rng);

// A 64-beam spinning LiDAR's sampling of a dense depth map (Velodyne HDL-64E, as on KITTI's car:
// 32 beams from +2 to -8.33 degrees, 32 from -8.83 to -24.33, 0.09 degrees azimuth steps; beam
// elevations relative to the car, whose frame is the camera's rotated by `cameraFromLidar`).
// Origin at the camera centre; each ray keeps the depth of the pixel it lands in, all others 0.
cv::Mat lidarSample(const cv::Mat& depth, const Intrinsics& K, const Mat3& cameraFromLidar = Mat3::eye());
// The 64 beam elevations in degrees, top first.
std::vector<double> lidarBeamElevations();

// Depth in metres -> KITTI's 16-bit PNG code (metres x 256, rounded); 0 (invalid) for no depth and
// for depth beyond maxDepth (<= 255 m, the code's range).
cv::Mat depthToKitti(const cv::Mat& depthM, double maxDepth);

// A street view worth keeping: at least 35 % of the pixels with depth within maxDepth, at most 3 %
// nearer than 2 m (not inside a wall or a car), and the road seen below the horizon (90 % of the
// bottom tenth's middle third with depth).
bool acceptStreetView(const cv::Mat& depthM, double maxDepth);

}  // namespace street
}  // namespace synth
