// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_synth: synthetic NYU-like indoor RGB-D generator.
// World frame: metres, right-handed, Z up, floor at z = 0. Camera frame: OpenCV (x right, y down,
// z forward). Object frame (after Sweet Home 3D normalisation): x = width, y = depth (front faces
// -y), z = height, origin at the centre of the bottom face.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

namespace synth {

using Vec3 = cv::Vec3d;
using Mat4 = cv::Matx44d;
using Mat3 = cv::Matx33d;

// ---------------------------------------------------------------------------------------------
// Deterministic random numbers (independent of the standard library's distributions).
class Rng
{
public:
    explicit Rng(uint64_t seed) : s_(seed ? seed : 0x9E3779B97F4A7C15ull) { next(); }
    uint64_t next()
    {  // splitmix64
        uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    int randint(int n) { return n <= 0 ? 0 : int(next() % uint64_t(n)); }  // [0, n)
    bool chance(double p) { return uniform() < p; }
    double normal()
    {  // Box-Muller
        double u1 = std::max(uniform(), 1e-300), u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * CV_PI * u2);
    }
    template <class T>
    const T& pick(const std::vector<T>& v)
    {
        return v[size_t(randint(int(v.size())))];
    }

private:
    uint64_t s_;
};
uint64_t hashCombine(uint64_t a, uint64_t b);

// ---------------------------------------------------------------------------------------------
// Camera intrinsics (pixel centres at integer coordinates, OpenCV convention).
struct Intrinsics
{
    int width = 640, height = 480;
    double fx = 518.8579, fy = 519.4696, cx = 325.5824, cy = 253.7362;
    static Intrinsics nyu() { return Intrinsics(); }
    Intrinsics scaled(int w, int h) const;
    cv::Point2d project(const Vec3& pc) const { return {fx * pc[0] / pc[2] + cx, fy * pc[1] / pc[2] + cy}; }
    Vec3 backproject(double u, double v, double z) const { return {(u - cx) / fx * z, (v - cy) / fy * z, z}; }
};

// ---------------------------------------------------------------------------------------------
// Catalogs (Sweet Home 3D .sh3f furniture libraries and the jar's texture catalog).
std::map<std::string, std::string> parseJavaProperties(const std::string& latin1Text);

class ZipArchive
{
public:
    explicit ZipArchive(const std::string& path);
    ~ZipArchive();
    ZipArchive(const ZipArchive&) = delete;
    ZipArchive& operator=(const ZipArchive&) = delete;
    bool ok() const { return za_ != nullptr; }
    const std::string& path() const { return path_; }
    // Reads an entry; resolves leading '/', "./", "..", case and a basename fallback in `dir`.
    bool read(const std::string& name, std::vector<uint8_t>& out) const;
    std::string resolve(const std::string& name, const std::string& dir = std::string()) const;
    const std::vector<std::string>& names() const { return names_; }

private:
    void* za_ = nullptr;
    std::string path_;
    std::vector<std::string> names_;
    std::map<std::string, std::string> lower_;
    mutable std::mutex mu_;
};

enum class Role
{
    Other,
    Bed,
    BabyBed,
    Sofa,
    Armchair,
    Chair,
    Stool,
    DiningTable,
    CoffeeTable,
    Desk,
    Wardrobe,
    Bookcase,
    Shelves,
    Cabinet,
    Dresser,
    Nightstand,
    TvUnit,
    Tv,
    Piano,
    KitchenLow,
    KitchenHigh,
    KitchenUpper,
    Fridge,
    Oven,
    Bathtub,
    Shower,
    Toilet,
    Washbasin,
    Plant,
    FloorLamp,
    TableLamp,
    CeilingLamp,
    WallLamp,
    Small,
    Toy,
    Door,
    Window,
    Rug,
    Radiator,
    Electronics,
    Box,
    Curtain,
    Count
};
const char* roleName(Role r);

struct FurnitureItem
{
    std::string catalog;  // catalog display name
    std::string archive;  // .sh3f path
    std::string license;  // catalog licence line
    std::string id, name, category, tags, creator, model;  // model: entry inside the archive
    double width = 0, depth = 0, height = 0;  // metres (box the model is stretched to)
    double elevation = 0;  // metres above floor
    double dropOnTop = -1;  // metres above the bottom; < 0: nothing on top
    bool hasRotation = false;
    Mat3 modelRotation = Mat3::eye();  // row-major, applied to OBJ coordinates
    bool doorOrWindow = false, movable = true, light = false;
    Role role = Role::Other;
    bool ccBy() const;
};

Role classifyFurniture(const FurnitureItem& f);
// Parses one .sh3f (or any zip with PluginFurnitureCatalog.properties). Throws on error.
std::vector<FurnitureItem> loadFurnitureCatalog(const std::string& sh3fPath);

struct TextureItem
{
    std::string name, category, image;  // image entry inside the archive
    double width = 0.5, height = 0.5;  // metres
    std::string archive;
};
std::vector<TextureItem> loadTextureCatalog(const std::string& jarPath);

struct AssetPaths
{
    std::vector<std::string> furniture;  // .sh3f files
    std::string jar;  // sweethome3d.jar (textures); may be empty
    std::vector<std::string> hdris;  // equirectangular .exr window views; may be empty
    std::vector<std::string> photos;  // wallpaper photographs (posters, photo prints); may be empty
    std::string
        photoTextures;  // ufoai-textures' 0textures.pk3 (a zip of photo-derived textures); may be empty
    static AssetPaths discover(const std::string& furnitureDir = "/usr/share/sweethome3d/furniture");
    // The optional asset packages that are missing, as "what (Debian package)" lines; empty when all are there.
    std::vector<std::string> missingOptional() const;
};


// ---------------------------------------------------------------------------------------------
// Meshes.
struct Material
{
    cv::Vec3f kd{0.7f, 0.7f, 0.7f}, ks{0, 0, 0}, ke{0, 0, 0};
    float ns = 10.f, opacity = 1.f;
    int texture = -1;  // index into Mesh::textures
    bool alphaTest = false;  // texture alpha cut-out (leaves, ...)
};
struct MeshGroup
{
    uint32_t first = 0, count = 0;
    int material = 0;
};
struct Mesh
{
    std::vector<float> vertices;  // x y z nx ny nz u v, object frame
    std::vector<uint32_t> indices;
    std::vector<MeshGroup> groups;
    std::vector<Material> materials;
    std::vector<cv::Mat> textures;  // BGR or BGRA 8-bit, top row first
    cv::Vec3d bmin{0, 0, 0}, bmax{0, 0, 0};
    size_t triangles() const { return indices.size() / 3; }
    void addVertex(const Vec3& p, const Vec3& n, double u, double v);
    void computeBounds();
};

// Loads the item's model from its archive and normalises it to the item's box (object frame).
std::shared_ptr<Mesh> loadFurnitureMesh(const FurnitureItem& item, const ZipArchive& zip,
                                        int maxTexture = 512);

// ---------------------------------------------------------------------------------------------
// Scenes.
struct Instance
{
    std::shared_ptr<Mesh> mesh;
    Mat4 model = Mat4::eye();  // object -> world
    uint32_t id = 0;  // instance id written to the instance image (0 = background)
    std::string label;  // role / "wall" / "floor" ...
    int item = -1;  // index into Library::items, -1 for room geometry
    cv::Vec3d center{0, 0, 0}, size{0, 0, 0};
    double yaw = 0;
    bool castShadow = true;
};
constexpr int kMaxLights = 4;  // lights the renderer shades (each with a shadow map); the rest are ignored
struct Light
{
    Vec3 position{0, 0, 2.5};
    cv::Vec3f color{1, 1, 1};
    float intensity = 10.f;  // W-ish; auto-exposure normalises
    bool shadow = true;
    // A sun: far away (position = direction x distance), its shadow map orthographic over the
    // scene's shadowFocus +- shadowRadius instead of a room-sized perspective one.
    bool directional = false;
};
struct Scene
{
    std::string roomType;
    double roomW = 4, roomL = 4, roomH = 2.6;  // x extent, y extent, ceiling height
    std::vector<Instance> instances;
    std::vector<Light> lights;
    cv::Vec3f ambientSky{0.25f, 0.26f, 0.3f}, ambientGround{0.12f, 0.1f, 0.08f};
    int hdri = -1;  // index into Library::hdris, -1: plain sky colour
    double hdriYaw = 0;
    cv::Vec3f skyColor{0.6f, 0.7f, 0.9f};
    std::vector<cv::Rect2d> openings;  // unused by the renderer, for metadata
    // Spaces beyond the room's walls, seen through openings: a corridor, a neighbouring room, or
    // the other wing of an open-plan (L-shaped) space. Plan boxes in world metres.
    struct Space
    {
        std::string kind;
        cv::Rect2d plan;
        Vec3 doorway;
    };
    std::vector<Space> spaces;
    std::vector<std::string> assetCredits;  // attribution lines of the photos / textures this scene uses
    Vec3 shadowFocus{0, 0, 0};  // where a directional light's shadow map is centred (street views)
    double shadowRadius = 60;  // and its half-width, metres
};

// An equirectangular HDRI as float RGB (EXR / HDR, 3 or 4 channels), shrunk to maxWidth x
// maxWidth/2 when wider (0 keeps its size); empty when the file cannot be read.
cv::Mat loadHdriRgb(const std::string& path, int maxWidth = 0);

// Library: catalogs + lazily loaded meshes, textures and HDRIs (single-threaded use).
class Library
{
public:
    explicit Library(const AssetPaths& paths);
    std::vector<FurnitureItem> items;
    std::vector<TextureItem> floorTextures, wallTextures;
    std::vector<TextureItem> photoFloors, photoWalls, photoCeilings;  // ufoai-textures entries
    size_t photoCount() const { return paths_.photos.size(); }
    const std::string& photoPath(int i) const { return paths_.photos[size_t(i)]; }
    cv::Mat photo(int i);  // 8-bit BGR, at most 1024 px wide, cached
    static std::string photoCredit(const std::string& path);  // attribution line of a wallpaper photo
    std::vector<std::vector<int>> byRole;  // Role -> item indices
    std::shared_ptr<Mesh> mesh(int item);
    cv::Mat texture(const TextureItem& t);  // decoded, cached
    cv::Mat hdri(int i);  // float RGB, cached
    size_t hdriCount() const { return paths_.hdris.size(); }
    const std::string& hdriPath(int i) const { return paths_.hdris[size_t(i)]; }
    size_t loadedMeshes() const { return meshes_.size(); }

private:
    AssetPaths paths_;
    std::map<std::string, std::unique_ptr<ZipArchive>> zips_;
    std::map<int, std::shared_ptr<Mesh>> meshes_;
    std::map<std::string, cv::Mat> textures_;
    std::map<int, cv::Mat> hdris_;
    std::map<int, cv::Mat> photos_;
    const ZipArchive& zip(const std::string& path);
    void classifyPhotoTextures(const ZipArchive& pk3);
};

struct SceneOptions
{
    std::string roomType;  // empty: random
    // The rooms' look. 2: the v2 world as first rendered (direct lamp light, a weak ambient). 3: the
    // light that the room's surfaces reflect onto each other, and plainer, whiter paint
    // (doc/synthetic_data.md, "Appearance 3"). 4: appearance 3 with unevenly bright lamps, a wider
    // range of bounce light, and a camera that meters to mid-grey (meteringFor()). The geometry
    // does not depend on it.
    int appearance = 2;
};
Scene buildScene(Library& lib, uint64_t seed, const SceneOptions& opt = SceneOptions());
// Empty box room (floor, ceiling, four walls; plain materials), no furniture.
Scene emptyRoom(double w, double l, double h);

// Camera pose sampling: world_from_camera (OpenCV camera frame).
Mat4 cameraPose(const Vec3& position, double yaw, double pitch, double roll);
Mat4 sampleCameraPose(const Scene& s, Rng& rng);

// ---------------------------------------------------------------------------------------------
// Renderer (EGL surfaceless + OpenGL 4.5 core; Mesa llvmpipe on CPU-only machines).
struct RenderSettings
{
    int msaa = 4;
    int shadowSize = 1024;
    bool ssao = true;
    bool shadows = true;
};
struct RenderOutput
{
    cv::Mat depth;  // CV_32F metres along the optical axis, 0 = nothing (background)
    cv::Mat instance;  // CV_32S instance ids
    cv::Mat color;  // CV_32FC3 linear RGB (HDR), empty for depth-only
};

class Renderer
{
public:
    // Throws std::runtime_error with an explanation (and the Debian package) when EGL/GL fail.
    Renderer(const Intrinsics& K, const RenderSettings& rs = RenderSettings());
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;
    static bool available(std::string* why = nullptr);
    std::string glRenderer() const;
    void setScene(const Scene& scene, Library* lib);  // uploads meshes, builds shadow maps
    // The same with the sky's HDRI (float RGB, equirectangular) from `hdriImage(scene.hdri)`.
    void setScene(const Scene& scene, const std::function<cv::Mat(int)>& hdriImage);
    // Depth + instance pass only (cheap; used to accept/reject views).
    void renderGeometry(const Mat4& worldFromCamera, RenderOutput& out);
    // Full colour pass, after renderGeometry for the same pose.
    void renderColor(const Mat4& worldFromCamera, RenderOutput& out);
    const Intrinsics& intrinsics() const { return K_; }
    struct Impl;

private:
    Intrinsics K_;
    std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------------------------
// Generator (CLI back end).
struct GeneratorOptions
{
    std::string output;
    int count = 10;
    uint64_t seed = 0;
    int viewsPerScene = 5;
    int width = 640, height = 480;
    int threads = 2;  // llvmpipe rasteriser threads + writer threads
    bool jpeg = false;  // rgb as JPEG (quality 95) instead of PNG
    bool kinectNoise = false;  // Kinect-style depth noise and holes in the written depth
    double sensorNoise = 0.01;  // RGB noise sigma (0..1 scale), 0 disables
    bool blur = true;  // slight optical blur
    bool progress = true;
    std::string roomType;  // force a room type
    int appearance = 2;  // indoor: SceneOptions::appearance (2, 3 or 4)
    int maxScenesPerRoomType = 0;
    std::string furnitureDir = "/usr/share/sweethome3d/furniture";
    bool resume = false;  // continue the run in `output` (same options) instead of refusing a used folder
    bool allowMissingAssets = false;  // render without the optional photo / texture / HDRI packages
    RenderSettings render;
    // The street world (--world=street): TORCS tracks, KITTI's camera and depth encoding.
    std::string world = "indoor";  // "indoor" or "street"
    std::string torcsDir = "/usr/share/games/torcs";
    std::string track;  // force one TORCS road track (its folder name); empty: all
    double maxDepth = 80;  // street: depth beyond this is written as invalid (0), as KITTI's range
    bool lidar = false;  // street: also a 64-beam LiDAR-like sparse depth per frame (list_lidar.txt)
};
struct GeneratorStats
{
    int frames = 0, scenes = 0, rejected = 0;
    double seconds = 0;
    bool interrupted = false;
};
// Throws std::runtime_error with a message that names the fix (bad options, missing packages, an
// unwritable folder). Stops after the frame in progress once requestStop() is called (a signal
// handler may call it); list.txt then lists every frame written, and `resume` continues.
GeneratorStats runGenerator(const GeneratorOptions& opt);
// The street world's loop (runGenerator calls it for world == "street").
GeneratorStats runStreetGenerator(const GeneratorOptions& opt);
void requestStop();

// Contact sheet of the first frames of a generated folder: RGB | depth (turbo, 0-8 m indoors, 0-80 m
// for street frames) pairs, 320 pixels wide each.
cv::Mat contactSheet(const std::string& dir, int maxFrames = 12, int pairsPerRow = 2);

// The camera's auto-exposure: it maps the frame's log-average luminance to key x exp(spread x
// N(0, 1)) before the filmic curve.
struct Metering
{
    double key = 0.30;
    double spread = 0.25;
};
// Appearances 2 and 3 (and the street world): key 0.30, about 1.3 stops brighter than a camera's
// mid-grey (the filmic curve maps 0.30 to sRGB 0.69). Appearance 4: key 0.15, one stop darker,
// and a wider spread (0.35), so that its frames span both (doc/synthetic_data.md, "Appearance 4").
Metering meteringFor(int appearance);
// Post-processing: linear HDR -> 8-bit sRGB BGR (auto-exposure, filmic curve, colour cast, noise).
cv::Mat toneMap(const cv::Mat& linearRgb, Rng& rng, double sensorNoise, bool blur,
                const Metering& metering = Metering());
// Kinect-like depth degradation (disparity quantisation, edge holes, far dropout).
cv::Mat kinectDepth(const cv::Mat& depthM, const cv::Mat& instance, Rng& rng);
// Depth in metres -> 16-bit millimetres (0 invalid, > 65.535 m invalid).
cv::Mat depthToMillimetres(const cv::Mat& depthM);

}  // namespace synth
