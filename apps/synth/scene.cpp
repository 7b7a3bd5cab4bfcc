// Seeded room grammar: room shell with doors/windows, furniture along walls and in the middle,
// chairs at tables, small objects on surfaces, ceiling/window lights; NYU-style camera sampling.
#include "scene_geometry.hpp"
#include "synth.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>

namespace synth {

// ---------------------------------------------------------------------------------------------
// Library
Library::Library(const AssetPaths& paths) : paths_(paths) {
    for (const std::string& f : paths.furniture) {
        try {
            auto v = loadFurnitureCatalog(f);
            items.insert(items.end(), v.begin(), v.end());
        } catch (const std::exception& e) {
            std::cerr << "tstdepth_synth: skipping " << f << ": " << e.what() << "\n";
        }
    }
    byRole.assign(size_t(Role::Count), {});
    for (size_t i = 0; i < items.size(); ++i) byRole[size_t(items[i].role)].push_back(int(i));
    if (!paths.jar.empty()) {
        for (const TextureItem& t : loadTextureCatalog(paths.jar)) {
            // Outdoor textures (grass, pebbles, paving, hedges, rough stone) do not belong in NYU-like rooms.
            const std::string& n = t.name;
            if (n == "Grass" || n == "Pebbles" || n == "Paving stone" || n == "Box tree" || n == "Stone") continue;
            if (t.category == "Floor") floorTextures.push_back(t);
            else if (t.category == "Wall") wallTextures.push_back(t);
        }
    }
    if (!paths.photoTextures.empty()) classifyPhotoTextures(zip(paths.photoTextures));
}

// ufoai-textures' interior building textures, by file name: carpets, floors, tiles and parquet for
// floors; wallpapers, plaster, wood panels, brick and concrete for walls; ceiling boards. Their
// normal/specular/gloss maps (_nm, _sm, _gm) and the sci-fi and outdoor folders are left out.
void Library::classifyPhotoTextures(const ZipArchive& pk3) {
    const std::string folder = "textures/tex_buildings/";
    auto starts = [](const std::string& s, const char* p) { return s.compare(0, std::strlen(p), p) == 0; };
    for (const std::string& name : pk3.names()) {
        if (name.compare(0, folder.size(), folder) != 0) continue;
        std::string base = name.substr(folder.size());
        if (base.find('/') != std::string::npos || base.size() < 5) continue;
        const std::string ext = base.substr(base.size() - 4);
        if (ext != ".jpg" && ext != ".png") continue;
        const std::string stem = base.substr(0, base.size() - 4);
        if (stem.size() > 3 && stem[stem.size() - 3] == '_' &&
            (stem.compare(stem.size() - 2, 2, "nm") == 0 || stem.compare(stem.size() - 2, 2, "sm") == 0 || stem.compare(stem.size() - 2, 2, "gm") == 0))
            continue;
        TextureItem t;
        t.name = stem;
        t.image = name;
        t.archive = pk3.path();
        if (starts(stem, "carpet") || starts(stem, "floor0") || starts(stem, "floor_wood") || starts(stem, "tile0")) {
            t.category = "Floor"; t.width = t.height = starts(stem, "carpet") ? 1.0 : 1.2;
            photoFloors.push_back(t);
        } else if (starts(stem, "wallpaper") || starts(stem, "wall0") || starts(stem, "wall_wood") || starts(stem, "wall_brick") ||
                   starts(stem, "japwall") || starts(stem, "concrete0")) {
            t.category = "Wall"; t.width = t.height = 1.5;
            photoWalls.push_back(t);
        } else if (starts(stem, "ceiling") || starts(stem, "woodceiling")) {
            t.category = "Ceiling"; t.width = t.height = 1.5;
            photoCeilings.push_back(t);
        }
    }
}

cv::Mat Library::photo(int i) {
    auto it = photos_.find(i);
    if (it != photos_.end()) return it->second;
    cv::Mat img = cv::imread(paths_.photos[size_t(i)], cv::IMREAD_COLOR);
    if (!img.empty() && img.cols > 1024) cv::resize(img, img, cv::Size(1024, std::max(1, img.rows * 1024 / img.cols)), 0, 0, cv::INTER_AREA);
    photos_[i] = img;
    return img;
}

std::string Library::photoCredit(const std::string& path) {
    const std::string file = std::filesystem::path(path).filename().string();
    if (path.find("/mate/") != std::string::npos) return "photo " + file + " (mate-backgrounds, GPL-2+)";
    return "photo " + file + " (lomiri-wallpapers, CC-BY-SA 4.0 / CC-BY 4.0; author in the file name)";
}

const ZipArchive& Library::zip(const std::string& path) {
    auto it = zips_.find(path);
    if (it != zips_.end()) return *it->second;
    auto z = std::make_unique<ZipArchive>(path);
    const ZipArchive& r = *z;
    zips_[path] = std::move(z);
    return r;
}

std::shared_ptr<Mesh> Library::mesh(int item) {
    auto it = meshes_.find(item);
    if (it != meshes_.end()) return it->second;
    std::shared_ptr<Mesh> m;
    try {
        const FurnitureItem& f = items[size_t(item)];
        m = loadFurnitureMesh(f, zip(f.archive));
    } catch (const std::exception& e) {
        std::cerr << "tstdepth_synth: cannot load " << items[size_t(item)].name << ": " << e.what() << "\n";
    }
    if (meshes_.size() > 600) meshes_.clear();  // bound memory; reload on demand
    meshes_[item] = m;
    return m;
}

cv::Mat Library::texture(const TextureItem& t) {
    const std::string key = t.archive + ":" + t.image;
    auto it = textures_.find(key);
    if (it != textures_.end()) return it->second;
    std::vector<uint8_t> bytes;
    cv::Mat img;
    if (zip(t.archive).read(t.image, bytes)) img = cv::imdecode(bytes, cv::IMREAD_COLOR);
    textures_[key] = img;
    return img;
}

cv::Mat Library::hdri(int i) {
    auto it = hdris_.find(i);
    if (it != hdris_.end()) return it->second;
    cv::Mat img = cv::imread(paths_.hdris[size_t(i)], cv::IMREAD_UNCHANGED);
    if (!img.empty()) {
        if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2RGB);
        else if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
        img.convertTo(img, CV_32FC3);
        if (img.cols > 1024) cv::resize(img, img, cv::Size(1024, 512), 0, 0, cv::INTER_AREA);
    }
    hdris_[i] = img;
    return img;
}

// ---------------------------------------------------------------------------------------------
namespace {

struct Placed {
    int item;
    Vec3 pos;  // bottom centre
    double yaw;
    Box2 box;
    int wall = -1;
    double s = 0;  // position along the wall
    Role role;
};

class Builder {
public:
    Builder(Library& lib, uint64_t seed) : lib_(lib), rng_(seed) {}
    Scene build(const SceneOptions& opt);

private:
    Library& lib_;
    Rng rng_;
    Scene sc_;
    double W_ = 4, L_ = 4, H_ = 2.6, T_ = 0.18;
    std::vector<Opening> openings_;
    std::vector<Box2> reserved_;  // door swing zones etc.
    std::vector<Placed> placed_;
    std::array<WallDef, 4> walls_;
    uint32_t nextId_ = 10;
    uint64_t texSeed_ = 0;
    std::vector<Box2> onTopBoxes_;  // everything standing on furniture tops, so that nothing interpenetrates
    // A space behind one of the room's openings (Scene::Space), with its walls and the hole in the
    // wall that faces the room, in that wall's own coordinates.
    struct SpacePlan {
        std::string kind;
        double x0 = 0, y0 = 0, W = 0, L = 0;
        int frontWall = 0;
        Opening hole{0, 0, 0, 0, 0, true};
    };
    std::vector<SpacePlan> spaces_;
    struct RoomSurfaces { Surface wall, floor, ceiling; };

    int pickItem(Role r, double maxW = 1e9, double maxD = 1e9, double maxH = 1e9) {
        const auto& v = lib_.byRole[size_t(r)];
        std::vector<int> ok;
        for (int i : v) {
            const FurnitureItem& f = lib_.items[size_t(i)];
            if (f.width <= maxW && f.depth <= maxD && f.height <= maxH) ok.push_back(i);
        }
        if (ok.empty()) return -1;
        for (int tries = 0; tries < 4; ++tries) {
            int i = rng_.pick(ok);
            if (lib_.mesh(i)) return i;
        }
        return -1;
    }
    bool freeAt(const Box2& b, int ignore = -1, double margin = 0.02) const {
        if (b.x0 < -1e-6 || b.y0 < -1e-6 || b.x1 > W_ + 1e-6 || b.y1 > L_ + 1e-6) return false;
        for (size_t i = 0; i < placed_.size(); ++i)
            if (int(i) != ignore && placed_[i].box.overlaps(b, margin)) return false;
        for (const Box2& r : reserved_)
            if (r.overlaps(b)) return false;
        return true;
    }
    int commit(int item, const Vec3& pos, double yaw, const Box2& box, int wall = -1, double s = 0) {
        Placed p{item, pos, yaw, box, wall, s, lib_.items[size_t(item)].role};
        placed_.push_back(p);
        return int(placed_.size()) - 1;
    }
    // Against wall `w` at position s (centre along the wall); returns placed index or -1.
    int tryWall(int item, int w, double s, double gap = 0.02, bool check = true, double zOverride = -1) {
        const FurnitureItem& f = lib_.items[size_t(item)];
        const WallDef& wd = walls_[size_t(w)];
        if (s - f.width / 2 < 0.02 || s + f.width / 2 > wd.len - 0.02) return -1;
        double yaw = std::atan2(wd.n[0], -wd.n[1]);
        double z = zOverride >= 0 ? zOverride : f.elevation;
        Vec3 pos = wd.start + wd.dir * s + wd.n * (f.depth / 2 + gap) + Vec3(0, 0, z);
        Box2 b = footprint(pos, yaw, f.width, f.depth, z, f.height);
        if (check && !freeAt(b)) return -1;
        // Keep tall items out of window openings; keep everything out of door openings.
        for (const Opening& o : openings_) {
            if (o.wall != w) continue;
            if (s + f.width / 2 > o.s0 - 0.03 && s - f.width / 2 < o.s1 + 0.03 && (o.door || z + f.height > o.z0 - 0.03) && z < o.z1)
                return -1;
        }
        return commit(item, pos, yaw, b, w, s);
    }
    int placeAlongWall(int item, int tries = 25, int wall = -1) {
        if (item < 0) return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        for (int t = 0; t < tries; ++t) {
            int w = wall >= 0 ? wall : rng_.randint(4);
            double len = walls_[size_t(w)].len;
            if (len < f.width + 0.1) continue;
            double s = rng_.uniform(f.width / 2 + 0.05, len - f.width / 2 - 0.05);
            if (rng_.chance(0.3)) s = rng_.chance(0.5) ? f.width / 2 + 0.03 : len - f.width / 2 - 0.03;  // corner
            int r = tryWall(item, w, s);
            if (r >= 0) return r;
        }
        return -1;
    }
    int placeCentre(int item, double yawJitter = 0.15, int tries = 25) {
        if (item < 0) return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        for (int t = 0; t < tries; ++t) {
            double yaw = rng_.randint(4) * CV_PI / 2 + rng_.uniform(-yawJitter, yawJitter);
            double m = 0.6 + 0.5 * std::max(f.width, f.depth);
            if (W_ < 2 * m || L_ < 2 * m) return -1;
            Vec3 pos(rng_.uniform(m, W_ - m), rng_.uniform(m, L_ - m), f.elevation);
            Box2 b = footprint(pos, yaw, f.width, f.depth, f.elevation, f.height);
            if (freeAt(b, -1, 0.25)) return commit(item, pos, yaw, b);
        }
        return -1;
    }
    int placeAt(int item, const Vec3& pos, double yaw, int ignore = -1, double margin = 0.02) {
        if (item < 0) return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        Box2 b = footprint(pos, yaw, f.width, f.depth, pos[2], f.height);
        if (!freeAt(b, ignore, margin)) return -1;
        return commit(item, pos, yaw, b);
    }
    // Beside a wall-placed item (nightstands by a bed).
    void besides(int parent, Role r, int count) {
        if (parent < 0) return;
        const Placed p = placed_[size_t(parent)];
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        int item = pickItem(r, 0.7, 0.7, 0.9);
        if (item < 0 || p.wall < 0) return;
        const FurnitureItem& f = lib_.items[size_t(item)];
        for (int side = 0; side < 2 && count > 0; ++side) {
            double s = p.s + (side == 0 ? -1 : 1) * (pf.width / 2 + f.width / 2 + 0.05);
            if (tryWall(item, p.wall, s) >= 0) --count;
        }
    }
    void chairsAround(int table, int maxChairs) {
        if (table < 0) return;
        const Placed t = placed_[size_t(table)];
        const FurnitureItem& tf = lib_.items[size_t(t.item)];
        int chair = pickItem(rng_.chance(0.85) ? Role::Chair : Role::Stool, 0.7, 0.75, 1.2);
        if (chair < 0) return;
        const FurnitureItem& cf = lib_.items[size_t(chair)];
        struct S { double ox, oy, face; };
        std::vector<S> spots;
        double hw = tf.width / 2, hd = tf.depth / 2, inset = cf.depth * 0.5 - 0.12;
        int nW = tf.width > 1.3 ? 2 : 1;
        for (int k = 0; k < nW; ++k) {
            double ox = nW == 1 ? 0 : (k == 0 ? -tf.width / 4 : tf.width / 4);
            spots.push_back({ox, -(hd + inset), 0});          // chair in front of table edge -y
            spots.push_back({ox, hd + inset, CV_PI});
        }
        if (tf.depth > 0.7) { spots.push_back({-(hw + inset), 0, -CV_PI / 2}); spots.push_back({hw + inset, 0, CV_PI / 2}); }
        int n = 0;
        for (size_t i = 0; i < spots.size() && n < maxChairs; ++i) {
            if (rng_.chance(0.2)) continue;
            double c = std::cos(t.yaw), s = std::sin(t.yaw);
            Vec3 pos(t.pos[0] + c * spots[i].ox - s * spots[i].oy, t.pos[1] + s * spots[i].ox + c * spots[i].oy, 0);
            // Chair front (-y local) must face the table: chair yaw = table yaw + face + pi.
            double yaw = t.yaw + spots[i].face + rng_.uniform(-0.15, 0.15);
            if (spots[i].face == 0) yaw += 0;  // chair at -y side faces +y
            yaw += CV_PI;
            if (placeAt(chair, pos, yaw, table, 0.0) >= 0) ++n;
        }
    }
    int inFrontOf(int parent, Role r, double dist) {
        if (parent < 0) return -1;
        const Placed p = placed_[size_t(parent)];
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        int item = pickItem(r, 1.6, 1.0, 0.8);
        if (item < 0) return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        Vec3 front(std::sin(p.yaw), -std::cos(p.yaw), 0);
        Vec3 pos = p.pos + front * (pf.depth / 2 + dist + f.depth / 2);
        pos[2] = f.elevation;
        return placeAt(item, pos, p.yaw + (rng_.chance(0.5) ? 0 : CV_PI), -1, 0.05);
    }
    // Small objects on the top surface of a placed item.
    void onTop(int parent, const std::vector<Role>& roles, int count) {
        if (parent < 0) return;
        const Placed p = placed_[size_t(parent)];
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        if (pf.dropOnTop <= 0.2 || pf.dropOnTop > 1.9) return;
        const double top = p.pos[2] + pf.dropOnTop;
        for (int k = 0; k < count * 3 && count > 0; ++k) {
            int item = pickItem(roles[size_t(rng_.randint(int(roles.size())))], pf.width * 0.8, pf.depth * 0.8, 0.7);
            if (item < 0) continue;
            const FurnitureItem& f = lib_.items[size_t(item)];
            double ax = pf.width / 2 - f.width / 2 - 0.02, ay = pf.depth / 2 - f.depth / 2 - 0.02;
            if (ax < 0 || ay < 0) continue;
            double ox = rng_.uniform(-ax, ax), oy = rng_.uniform(-ay, ay);
            double c = std::cos(p.yaw), s = std::sin(p.yaw);
            Vec3 pos(p.pos[0] + c * ox - s * oy, p.pos[1] + s * ox + c * oy, top);
            double yaw = p.yaw + rng_.uniform(-0.6, 0.6);
            Box2 b = footprint(pos, yaw, f.width, f.depth, top, f.height);
            bool clash = false;
            for (const Box2& o : onTopBoxes_) clash = clash || o.overlaps(b, 0.01);
            if (clash) continue;
            onTopBoxes_.push_back(b);
            Placed q{item, pos, yaw, b, -1, 0, f.role};
            placed_.push_back(q);
            if (--count <= 0) break;
        }
    }
    void floorClutter(const std::vector<Role>& roles, int count) {
        for (int k = 0; k < count * 3 && count > 0; ++k) {
            int item = pickItem(roles[size_t(rng_.randint(int(roles.size())))], 0.9, 0.9, 1.0);
            if (item < 0) continue;
            int r = rng_.chance(0.5) ? placeAlongWall(item, 6) : placeCentre(item, 0.8, 6);
            if (r >= 0) --count;
        }
    }
    void chairAtDesk(int d) {
        if (d < 0) return;
        const Placed p = placed_[size_t(d)];
        int item = pickItem(rng_.chance(0.2) ? Role::Armchair : Role::Chair, 0.8, 0.8, 1.3);
        if (item < 0) return;
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        const FurnitureItem& cf = lib_.items[size_t(item)];
        Vec3 front(std::sin(p.yaw), -std::cos(p.yaw), 0);
        Vec3 pos = p.pos + front * (pf.depth / 2 + cf.depth * 0.5 - rng_.uniform(0.0, 0.2));
        pos[2] = 0;
        placeAt(item, pos, p.yaw + CV_PI + rng_.uniform(-0.5, 0.5), d, 0.0);
    }
    void addOpenings(int doors, int windows);
    void addSpaces(const std::string& type);
    void furnishSpace(const SpacePlan& sp);
    void clutter(const std::string& type);
    void bookStack(int parent);
    Surface textureSurface(const TextureItem& t, double scale);
    RoomSurfaces pickSurfaces();
    void addShellInstance(std::shared_ptr<Mesh> m, const std::string& label, uint32_t id);
    // An object instance with the next id; `item` is its catalog entry (-1: procedural).
    Instance& addObject(std::shared_ptr<Mesh> m, const Mat4& model, const std::string& label, const Vec3& center,
                        const Vec3& size, double yaw, int item = -1) {
        Instance in;
        in.mesh = std::move(m);
        in.model = model;
        in.id = nextId_++;
        in.label = label;
        in.item = item;
        in.center = center;
        in.size = size;
        in.yaw = yaw;
        sc_.instances.push_back(in);
        return sc_.instances.back();
    }
    void decorate(const std::string& type);
    cv::Mat pictureImage();
    void furnish(const std::string& type);
    void shell();
    void lights();
};

void Builder::addOpenings(int doors, int windows) {
    auto tryOpening = [&](int item, bool door) {
        if (item < 0) return;
        const FurnitureItem& f = lib_.items[size_t(item)];
        double scale = 1.0;
        if (!door && f.tags.find("Adjustable") != std::string::npos) scale = rng_.uniform(1.0, 1.8);
        double w = f.width * scale;
        for (int t = 0; t < 20; ++t) {
            int wi = rng_.randint(4);
            const WallDef& wd = walls_[size_t(wi)];
            if (wd.len < w + 0.6) continue;
            double s = rng_.uniform(0.3 + w / 2, wd.len - 0.3 - w / 2);
            double z0 = door ? 0.0 : (f.elevation > 0.2 ? f.elevation : rng_.uniform(0.75, 1.0));
            double z1 = std::min(z0 + f.height, H_ - 0.08);
            bool clash = false;
            for (const Opening& o : openings_)
                clash = clash || (o.wall == wi && s - w / 2 < o.s1 + 0.3 && s + w / 2 > o.s0 - 0.3);
            if (clash) continue;
            openings_.push_back({wi, s - w / 2, s + w / 2, z0, z1, door});
            double yaw = std::atan2(wd.n[0], -wd.n[1]);
            Vec3 pos = wd.start + wd.dir * s - wd.n * (T_ / 2) + Vec3(0, 0, z0);
            Instance in;
            in.mesh = lib_.mesh(item);
            in.model = placeMatrix(pos, yaw, scale, 1, (z1 - z0) / f.height);
            in.id = nextId_++;
            in.label = door ? "door" : "window";
            in.item = item;
            in.center = pos;
            in.size = Vec3(w, f.depth, z1 - z0);
            in.yaw = yaw;
            sc_.instances.push_back(in);
            if (door) {  // keep the floor in front of the door free
                Vec3 c = wd.start + wd.dir * s + wd.n * 0.45;
                reserved_.push_back(footprint(c, yaw, w + 0.1, 0.9, 0, 2.2));
            }
            return;
        }
    };
    for (int i = 0; i < doors; ++i) tryOpening(pickItem(Role::Door, 1.2, 0.4, 2.3), true);
    for (int i = 0; i < windows; ++i) tryOpening(pickItem(Role::Window, 1.6, 0.4, std::max(0.5, H_ - 1.0)), false);
}

// Spaces beyond the walls, so that views reach as far as NYU's (6-10 m): a corridor running away
// from the room, a neighbouring room behind a doorway, or the other wing of an open-plan space
// behind a wide opening (the plan becomes an L or a T). Each is an axis-aligned box outside the
// room, behind one wall and within that wall's extent, so two spaces never overlap.
void Builder::addSpaces(const std::string& type) {
    const bool openPlan = type == "living_room" || type == "kitchen" || type == "dining_room" || type == "office";
    std::vector<std::string> kinds;
    if (openPlan && rng_.chance(0.45)) kinds.push_back("open_plan");
    if (rng_.chance(type == "bathroom" ? 0.3 : 0.8)) kinds.push_back(rng_.chance(0.5) ? "corridor" : "room");
    if (W_ * L_ > 20 && rng_.chance(0.5)) kinds.push_back(rng_.chance(0.5) ? "corridor" : "room");
    for (const std::string& kind : kinds) {
        for (int t = 0; t < 20; ++t) {
            const int wi = rng_.randint(4);
            const WallDef& wd = walls_[size_t(wi)];
            double ow, oh, span, depth;  // opening width and height, the space's width along the wall, its depth
            if (kind == "open_plan") {
                if (wd.len < 2.4) continue;
                ow = rng_.uniform(1.8, std::min(4.5, wd.len - 0.4));
                oh = rng_.chance(0.5) ? H_ : std::min(H_ - 0.05, rng_.uniform(2.1, 2.45));
                span = std::min(wd.len, ow + rng_.uniform(0.4, 3.0));
                depth = rng_.uniform(2.5, 6.0);
            } else if (kind == "corridor") {
                ow = rng_.uniform(0.8, 1.3);
                oh = std::min(H_ - 0.1, rng_.uniform(2.0, 2.3));
                span = ow + rng_.uniform(0.3, 0.9);
                depth = rng_.uniform(3.0, 8.0);
            } else {
                ow = rng_.uniform(0.8, 1.6);
                oh = std::min(H_ - 0.1, rng_.uniform(2.0, 2.4));
                span = rng_.uniform(std::max(ow + 0.6, 2.4), 4.5);
                depth = rng_.uniform(2.5, 5.0);
            }
            if (span > wd.len || span < ow + 0.2) continue;
            double a0 = rng_.uniform(0.0, wd.len - span);
            if (rng_.chance(0.35)) a0 = rng_.chance(0.5) ? 0.0 : wd.len - span;  // flush with a corner
            const double s0 = rng_.uniform(a0 + 0.1, a0 + span - 0.1 - ow), s1 = s0 + ow;
            bool clash = false;
            for (const Opening& o : openings_)
                clash = clash || (o.wall == wi && o.s0 < a0 + span + 0.3 && o.s1 > a0 - 0.3);
            if (clash) continue;
            const Vec3 out = -wd.n;
            const Vec3 p0 = wd.start + wd.dir * a0 + out * T_, p1 = wd.start + wd.dir * (a0 + span) + out * (T_ + depth);
            SpacePlan sp;
            sp.kind = kind;
            sp.x0 = std::min(p0[0], p1[0]);
            sp.y0 = std::min(p0[1], p1[1]);
            sp.W = std::abs(p1[0] - p0[0]);
            sp.L = std::abs(p1[1] - p0[1]);
            const auto sw = wallDefs(sp.W, sp.L, sp.x0, sp.y0);
            for (int j = 0; j < 4; ++j)
                if (sw[size_t(j)].n.dot(out) > 0.9) sp.frontWall = j;
            const WallDef& fw = sw[size_t(sp.frontWall)];
            const double e0 = (wd.start + wd.dir * s0 - fw.start).dot(fw.dir), e1 = (wd.start + wd.dir * s1 - fw.start).dot(fw.dir);
            sp.hole = Opening{sp.frontWall, std::min(e0, e1), std::max(e0, e1), 0.0, oh, true};
            openings_.push_back(Opening{wi, s0, s1, 0.0, oh, true, int(spaces_.size())});
            const double yaw = std::atan2(wd.n[0], -wd.n[1]);
            reserved_.push_back(footprint(wd.start + wd.dir * (0.5 * (s0 + s1)) + wd.n * 0.45, yaw, ow + 0.1, 0.9, 0, 2.2));
            spaces_.push_back(sp);
            sc_.spaces.push_back({kind, cv::Rect2d(sp.x0, sp.y0, sp.W, sp.L), wd.start + wd.dir * (0.5 * (s0 + s1))});
            break;
        }
    }
}

// A few pieces of furniture against the space's walls (not the one facing the room), clear of the
// way in. They join placed_, so build() turns them into instances like the room's own.
void Builder::furnishSpace(const SpacePlan& sp) {
    static const std::vector<Role> roomRoles = {Role::Bookcase, Role::Cabinet, Role::Sofa, Role::Bed, Role::Desk, Role::Wardrobe,
                                                Role::Dresser, Role::Plant, Role::Shelves, Role::Armchair, Role::KitchenLow, Role::TvUnit};
    static const std::vector<Role> corridorRoles = {Role::Plant, Role::Cabinet, Role::Radiator, Role::Shelves, Role::Chair};
    const bool corridor = sp.kind == "corridor";
    const std::vector<Role>& roles = corridor ? corridorRoles : roomRoles;
    const int wanted = corridor ? rng_.randint(3) : 2 + rng_.randint(4);
    const auto walls = wallDefs(sp.W, sp.L, sp.x0, sp.y0);
    const WallDef& fw = walls[size_t(sp.frontWall)];
    std::vector<Box2> boxes = {footprint(fw.start + fw.dir * (0.5 * (sp.hole.s0 + sp.hole.s1)) + fw.n * 0.6, std::atan2(fw.n[0], -fw.n[1]),
                                         sp.hole.s1 - sp.hole.s0 + 0.4, 1.2, 0, 2.5)};
    for (int made = 0, tries = 0; made < wanted && tries < 30; ++tries) {
        const int item = pickItem(roles[size_t(rng_.randint(int(roles.size())))], corridor ? 1.2 : 2.4, corridor ? 0.45 : 1.0, H_ - 0.1);
        const int j = rng_.randint(4);
        if (item < 0 || j == sp.frontWall) continue;
        const FurnitureItem& f = lib_.items[size_t(item)];
        const WallDef& wd = walls[size_t(j)];
        if (wd.len < f.width + 0.1) continue;
        const double s = rng_.uniform(f.width / 2 + 0.03, wd.len - f.width / 2 - 0.03), yaw = std::atan2(wd.n[0], -wd.n[1]);
        const Vec3 pos = wd.start + wd.dir * s + wd.n * (f.depth / 2 + 0.02) + Vec3(0, 0, f.elevation);
        const Box2 b = footprint(pos, yaw, f.width, f.depth, f.elevation, f.height);
        if (b.x0 < sp.x0 || b.y0 < sp.y0 || b.x1 > sp.x0 + sp.W || b.y1 > sp.y0 + sp.L) continue;
        bool clash = false;
        for (const Box2& o : boxes) clash = clash || o.overlaps(b, 0.03);
        if (clash) continue;
        boxes.push_back(b);
        commit(item, pos, yaw, b);
        ++made;
    }
}

// NYU's rooms are cluttered: small objects on every table, counter, desk and shelf top, books in
// piles, things on the floor. Extra objects per furniture top and on the floor, by room type.
void Builder::clutter(const std::string& type) {
    struct Density { const char* type; double perTop, books; int floorItems; };
    static const Density table[] = {{"living_room", 2.0, 0.5, 4}, {"bedroom", 1.5, 0.4, 3}, {"kitchen", 2.5, 0.15, 2},
                                    {"bathroom", 1.5, 0.0, 1},    {"office", 2.5, 0.7, 4},  {"kids_room", 2.5, 0.4, 6},
                                    {"dining_room", 2.0, 0.3, 2}};
    Density d = table[0];
    for (const Density& t : table) if (type == t.type) d = t;
    const std::vector<Role> small = {Role::Small, Role::Small, Role::Small, Role::Electronics, Role::Plant, Role::TableLamp};
    const size_t n0 = placed_.size();
    for (size_t i = 0; i < n0; ++i) {
        const FurnitureItem& f = lib_.items[size_t(placed_[i].item)];
        if (f.dropOnTop <= 0.2 || f.dropOnTop > 1.9) continue;
        onTop(int(i), small, int(rng_.uniform(0.0, 2.0 * d.perTop) + 0.5));
        if (rng_.chance(d.books)) bookStack(int(i));
    }
    floorClutter({Role::Box, Role::Small, Role::Toy, Role::Plant}, rng_.randint(d.floorItems + 1));
}

// A pile of 1-6 books (plain coloured boxes of book sizes) at a free spot on a furniture top.
void Builder::bookStack(int parent) {
    const Placed p = placed_[size_t(parent)];
    const FurnitureItem& pf = lib_.items[size_t(p.item)];
    const double bw = rng_.uniform(0.14, 0.26), bd = rng_.uniform(0.18, 0.3);
    const double ax = pf.width / 2 - bd / 2 - 0.03, ay = pf.depth / 2 - bd / 2 - 0.03;
    if (ax < 0 || ay < 0) return;
    const double ox = rng_.uniform(-ax, ax), oy = rng_.uniform(-ay, ay), c = std::cos(p.yaw), sn = std::sin(p.yaw);
    const double top = p.pos[2] + pf.dropOnTop, yaw = p.yaw + rng_.uniform(-0.5, 0.5);
    const Vec3 base(p.pos[0] + c * ox - sn * oy, p.pos[1] + sn * ox + c * oy, top);
    const int books = 1 + rng_.randint(6);
    Box2 all = footprint(base, yaw, bd, bd, top, 0.06 * books);  // a square around any of the books' turns
    for (const Box2& o : onTopBoxes_) if (o.overlaps(all, 0.01)) return;
    onTopBoxes_.push_back(all);
    static const cv::Vec3d covers[] = {{40, 40, 150}, {140, 60, 30}, {30, 110, 40}, {200, 200, 200}, {30, 30, 30}, {60, 160, 200},
                                       {120, 40, 110}, {20, 90, 170}, {170, 150, 120}, {60, 60, 90}};
    double z = top;
    for (int b = 0; b < books; ++b) {
        const double w = bw * rng_.uniform(0.85, 1.1), dd = bd * rng_.uniform(0.85, 1.05), h = rng_.uniform(0.015, 0.055);
        Surface cover;
        cover.texture = paintTexture(covers[rng_.randint(10)] * rng_.uniform(0.7, 1.2), 0.04, 1.0, texSeed_++, 16);
        const Vec3 pos(base[0], base[1], z);
        addObject(boxMesh(cover, Vec3(-w / 2, -dd / 2, 0), Vec3(w / 2, dd / 2, h)), placeMatrix(pos, yaw + rng_.uniform(-0.25, 0.25)),
                  "books", pos, Vec3(w, dd, h), yaw);
        z += h;
    }
}

void Builder::furnish(const std::string& type) {
    const std::vector<Role> decor = {Role::Small, Role::Small, Role::Small, Role::TableLamp};
    auto wall = [&](Role r, double p, double maxW = 3.0, double maxH = 2.4) {
        if (!rng_.chance(p)) return -1;
        return placeAlongWall(pickItem(r, maxW, 1.0, std::min(maxH, H_ - 0.1)));
    };
    if (type == "living_room") {
        int sofa = wall(Role::Sofa, 0.95);
        if (rng_.chance(0.45)) {
            int rug = pickItem(Role::Rug, W_ - 1.0, L_ - 1.0);
            if (rug >= 0) {
                const FurnitureItem& f = lib_.items[size_t(rug)];
                Instance in;
                in.mesh = lib_.mesh(rug);
                Vec3 pos(W_ / 2 + rng_.uniform(-0.3, 0.3), L_ / 2 + rng_.uniform(-0.3, 0.3), 0.002);
                double yaw = rng_.randint(2) * CV_PI / 2;
                if (in.mesh && f.width < W_ - 0.4 && f.depth < L_ - 0.4) {
                    in.model = placeMatrix(pos, yaw); in.id = nextId_++; in.label = "rug"; in.item = rug;
                    in.center = pos; in.size = Vec3(f.width, f.depth, f.height); in.yaw = yaw;
                    sc_.instances.push_back(in);
                }
            }
        }
        int table = inFrontOf(sofa, Role::CoffeeTable, rng_.uniform(0.35, 0.6));
        onTop(table, decor, rng_.randint(4));
        for (int i = 0; i < rng_.randint(3); ++i) placeCentre(pickItem(Role::Armchair), 0.5);
        int tv = wall(Role::TvUnit, 0.5);
        if (tv < 0) { int cab = wall(Role::Cabinet, 0.7, 2.0, 1.2); onTop(cab, {Role::Tv, Role::Small, Role::Small}, 1 + rng_.randint(3)); }
        else onTop(tv, decor, rng_.randint(3));
        for (int i = 0; i < 1 + rng_.randint(3); ++i) onTop(wall(Role::Bookcase, 0.6), decor, rng_.randint(3));
        onTop(wall(Role::Shelves, 0.4), decor, rng_.randint(3));
        wall(Role::Dresser, 0.3);
        wall(Role::Piano, 0.08);
        for (int i = 0; i < rng_.randint(3); ++i) wall(Role::Plant, 0.7);
        wall(Role::FloorLamp, 0.5);
        wall(Role::Radiator, 0.3);
        if (rng_.chance(0.4)) chairsAround(placeCentre(pickItem(Role::DiningTable, 1.8, 1.2)), 4);
        floorClutter({Role::Box, Role::Small, Role::Toy, Role::Plant}, rng_.randint(4));
    } else if (type == "bedroom" || type == "kids_room") {
        bool kids = type == "kids_room";
        int bed = -1;
        for (int t = 0; t < 3 && bed < 0; ++t) bed = placeAlongWall(pickItem(kids && rng_.chance(0.4) ? Role::BabyBed : Role::Bed, kids ? 1.6 : 2.2), 25);
        besides(bed, Role::Nightstand, kids ? 1 : 2);
        for (size_t i = 0, n0 = placed_.size(); i < n0; ++i)
            if (placed_[i].role == Role::Nightstand) onTop(int(i), {Role::TableLamp, Role::Small}, 1 + rng_.randint(2));
        onTop(bed, {Role::Small}, rng_.randint(2));
        wall(Role::Wardrobe, 0.75);
        int dr = wall(Role::Dresser, 0.5);
        onTop(dr, decor, rng_.randint(4));
        if (rng_.chance(0.35)) { int d = wall(Role::Desk, 1.0, 1.6); onTop(d, decor, rng_.randint(4)); chairAtDesk(d); }
        wall(Role::Chair, 0.3);
        wall(Role::Bookcase, kids ? 0.6 : 0.3);
        wall(Role::Shelves, 0.3);
        wall(Role::Plant, 0.3);
        wall(Role::Radiator, 0.3);
        if (kids) floorClutter({Role::Toy, Role::Toy, Role::Small, Role::Box}, 2 + rng_.randint(4));
        else floorClutter({Role::Box, Role::Small}, rng_.randint(3));
    } else if (type == "kitchen") {
        // A run of low units along one or two walls, upper cabinets above, fridge at an end.
        int w0 = rng_.randint(4);
        for (int run = 0; run < (rng_.chance(0.5) ? 2 : 1); ++run) {
            int w = (w0 + run) % 4;
            double len = walls_[size_t(w)].len;
            double s = 0.02;
            if (rng_.chance(0.6)) {
                int fr = pickItem(Role::Fridge, 1.0, 0.9, H_ - 0.1);
                if (fr >= 0) { double fw = lib_.items[size_t(fr)].width; if (tryWall(fr, w, s + fw / 2) >= 0) s += fw + 0.01; }
            }
            int mainItem = -1;
            for (int t = 0; t < 12 && mainItem < 0; ++t) {
                int c = pickItem(Role::KitchenLow, 1.3, 0.8);
                if (c < 0) break;
                const std::string& nm = lib_.items[size_t(c)].name;
                if (nm.find("abinet") != std::string::npos || nm.find("rawer") != std::string::npos || nm.find("upboard") != std::string::npos) mainItem = c;
            }
            int upItem = rng_.chance(0.7) ? pickItem(Role::KitchenUpper, 1.3, 0.6) : -1;
            std::set<int> specials;
            for (int k = 0; k < 12 && mainItem >= 0; ++k) {
                int lowItem = mainItem;
                if (rng_.chance(0.3)) {
                    int other = pickItem(Role::KitchenLow, 1.3, 0.8);
                    if (other >= 0 && !specials.count(other)) { lowItem = other; specials.insert(other); }
                }
                const FurnitureItem& lf = lib_.items[size_t(lowItem)];
                if (s + lf.width > len - 0.02) break;
                int r = tryWall(lowItem, w, s + lf.width / 2);
                if (r >= 0) {
                    onTop(r, {Role::Small, Role::Small}, rng_.randint(3));
                    if (upItem >= 0 && lf.height < 1.3) {
                        const FurnitureItem& uf = lib_.items[size_t(upItem)];
                        double z = uf.elevation > 1.2 ? uf.elevation : 1.45;
                        if (z + uf.height < H_ - 0.02) tryWall(upItem, w, s + lf.width / 2, 0.02, true, z);
                    }
                    s += lf.width + 0.005;
                } else s += 0.3;
            }
        }
        wall(Role::KitchenHigh, 0.3);
        int table = placeCentre(pickItem(Role::DiningTable, 1.8, 1.2), 0.1);
        chairsAround(table, 2 + rng_.randint(3));
        onTop(table, {Role::Small}, 1 + rng_.randint(4));
        wall(Role::Plant, 0.2);
        wall(Role::Radiator, 0.2);
        floorClutter({Role::Small, Role::Box}, rng_.randint(2));
    } else if (type == "bathroom") {
        wall(Role::Bathtub, 0.75);
        wall(Role::Toilet, 0.9);
        int wb = wall(Role::Washbasin, 0.95);
        onTop(wb, {Role::Small}, rng_.randint(3));
        wall(Role::Shower, 0.35);
        wall(Role::Radiator, 0.4);
        wall(Role::Cabinet, 0.4, 1.0);
        wall(Role::Plant, 0.15);
        floorClutter({Role::Small}, rng_.randint(2));
    } else if (type == "office") {
        for (int i = 0; i < 1 + rng_.randint(3); ++i) {
            int d = wall(Role::Desk, 1.0, 2.4);
            onTop(d, {Role::Electronics, Role::Small, Role::Small, Role::TableLamp}, 1 + rng_.randint(4));
            chairAtDesk(d);
        }
        for (int i = 0; i < 1 + rng_.randint(3); ++i) wall(Role::Bookcase, 0.8);
        int cab = wall(Role::Cabinet, 0.5, 1.5);
        onTop(cab, decor, rng_.randint(3));
        wall(Role::Shelves, 0.4);
        wall(Role::Plant, 0.5);
        wall(Role::Radiator, 0.3);
        floorClutter({Role::Box, Role::Small}, rng_.randint(3));
    } else {  // dining_room
        int table = placeCentre(pickItem(Role::DiningTable, 2.4, 1.3), 0.05);
        chairsAround(table, 4 + rng_.randint(3));
        onTop(table, {Role::Small, Role::Small}, 2 + rng_.randint(4));
        int dr = wall(Role::Dresser, 0.7);
        onTop(dr, decor, rng_.randint(4));
        wall(Role::Cabinet, 0.5);
        wall(Role::Bookcase, 0.4);
        for (int i = 0; i < rng_.randint(3); ++i) wall(Role::Plant, 0.6);
        wall(Role::Radiator, 0.3);
    }
}

cv::Mat Builder::pictureImage() {
    const int w = 256, h = 192;
    cv::Mat img;
    const double u = rng_.uniform();
    const int kind = u < 0.45 ? 1 : u < 0.7 ? 0 : 2;  // 0 HDRI crop, 1 wallpaper photo, 2 abstract print
    if (kind == 1 && lib_.photoCount() > 0) {  // a photograph: a random crop of a wallpaper photo
        const int pi = rng_.randint(int(lib_.photoCount()));
        cv::Mat ph = lib_.photo(pi);
        if (!ph.empty()) {
            const double aspect = double(w) / h;
            int cw = int(ph.cols * rng_.uniform(0.4, 1.0)), ch = int(cw / aspect);
            if (ch > ph.rows) { ch = ph.rows; cw = int(ch * aspect); }
            const int x = rng_.randint(std::max(1, ph.cols - cw + 1)), y = rng_.randint(std::max(1, ph.rows - ch + 1));
            cv::resize(ph(cv::Rect(x, y, cw, ch)), img, cv::Size(w, h), 0, 0, cv::INTER_AREA);
            sc_.assetCredits.push_back(Library::photoCredit(lib_.photoPath(pi)));
        }
    }
    if (kind == 0 && lib_.hdriCount() > 0) {  // a "photo": crop of a (CC0) HDRI panorama
        cv::Mat pano = lib_.hdri(rng_.randint(int(lib_.hdriCount())));
        if (!pano.empty()) {
            int cw = int(pano.cols * rng_.uniform(0.12, 0.3)), ch = std::min(int(cw * 0.75), pano.rows / 3);
            int x = rng_.randint(std::max(1, pano.cols - cw)), y = int(pano.rows * rng_.uniform(0.28, 0.5));
            y = std::min(y, pano.rows - ch);
            cv::Mat crop;
            cv::resize(pano(cv::Rect(x, y, cw, ch)), crop, cv::Size(w, h), 0, 0, cv::INTER_AREA);
            cv::Scalar m = cv::mean(crop);
            double e = 0.45 / std::max(1e-4, (m[0] + m[1] + m[2]) / 3);
            crop.convertTo(crop, CV_32FC3, e);
            cv::min(crop, 1.0, crop);
            cv::pow(crop, 1.0 / 2.2, crop);
            crop.convertTo(img, CV_8UC3, 255.0);
            cv::cvtColor(img, img, cv::COLOR_RGB2BGR);
        }
    }
    if (img.empty()) {  // abstract print
        cv::RNG r(rng_.next());
        img = cv::Mat(h, w, CV_8UC3, cv::Scalar(r.uniform(120, 250), r.uniform(120, 250), r.uniform(120, 250)));
        int n = 3 + r.uniform(0, 8);
        for (int i = 0; i < n; ++i) {
            cv::Scalar c(r.uniform(0, 255), r.uniform(0, 255), r.uniform(0, 255));
            cv::Point p(r.uniform(0, w), r.uniform(0, h));
            if (r.uniform(0, 2) == 0) cv::circle(img, p, r.uniform(8, 70), c, -1, cv::LINE_AA);
            else cv::rectangle(img, p, p + cv::Point(r.uniform(10, 120), r.uniform(10, 90)), c, -1, cv::LINE_AA);
        }
        cv::GaussianBlur(img, img, cv::Size(0, 0), 1.2);
    }
    return img;
}

void Builder::decorate(const std::string& type) {
    // Framed pictures on free wall space (above low furniture).
    int nPic = type == "bathroom" ? rng_.randint(2) : rng_.randint(4);
    for (int k = 0; k < nPic; ++k) {
        double pw = rng_.chance(0.2) ? rng_.uniform(1.0, 1.6) : rng_.uniform(0.3, 1.0), ph = pw * rng_.uniform(0.6, 1.1), depth = 0.025;
        for (int t = 0; t < 15; ++t) {
            int wi = rng_.randint(4);
            const WallDef& wd = walls_[size_t(wi)];
            if (wd.len < pw + 0.4) continue;
            double sPos = rng_.uniform(0.2 + pw / 2, wd.len - 0.2 - pw / 2);
            double zc = rng_.uniform(1.3, 1.75), z0 = zc - ph / 2;
            if (z0 + ph > H_ - 0.15) continue;
            double yaw = std::atan2(wd.n[0], -wd.n[1]);
            Vec3 pos = wd.start + wd.dir * sPos + wd.n * (depth / 2 + 0.003) + Vec3(0, 0, z0);
            Box2 b = footprint(pos, yaw, pw, depth, z0, ph);
            if (!freeAt(b, -1, 0.05)) continue;
            bool clash = false;
            for (const Opening& o : openings_)
                clash = clash || (o.wall == wi && sPos + pw / 2 > o.s0 - 0.1 && sPos - pw / 2 < o.s1 + 0.1);
            if (clash) continue;
            reserved_.push_back(b);
            Surface frame;
            static const cv::Vec3d frames[] = {{30, 30, 30}, {235, 235, 235}, {40, 70, 110}, {60, 110, 160}, {170, 170, 170}};
            frame.texture = paintTexture(frames[rng_.randint(5)], 0.03, 1.0, rng_.next(), 16);
            auto m = boxMesh(frame, Vec3(-pw / 2, -depth / 2, 0), Vec3(pw / 2, depth / 2, ph));
            // The print, inset in the frame, 1 mm in front of its face (front = -y).
            const double border = std::min(pw, ph) * rng_.uniform(0.04, 0.15);
            Material pm;
            pm.texture = int(m->textures.size());
            pm.ns = 30;
            pm.ks = cv::Vec3f(0.08f, 0.08f, 0.08f);
            m->textures.push_back(pictureImage());
            m->materials.push_back(pm);
            uint32_t first = uint32_t(m->indices.size());
            const double y = -depth / 2 - 0.001;
            addQuad(*m, {-pw / 2 + border, y, border}, {pw / 2 - border, y, border}, {pw / 2 - border, y, ph - border},
                    {-pw / 2 + border, y, ph - border}, {0, -1, 0}, {0, 1}, {1, 1}, {1, 0}, {0, 0});
            m->groups.clear();
            m->groups.push_back({0, first, 0});
            m->groups.push_back({first, uint32_t(m->indices.size()) - first, 1});
            m->computeBounds();
            addObject(m, placeMatrix(pos, yaw), "picture", pos, Vec3(pw, depth, ph), yaw);
            break;
        }
    }
    // Curtains or blinds at windows.
    for (const Opening& o : openings_) {
        if (o.door || !rng_.chance(type == "bathroom" || type == "kitchen" ? 0.25 : 0.6)) continue;
        int item = pickItem(Role::Curtain);
        if (item < 0) continue;
        const FurnitureItem& f = lib_.items[size_t(item)];
        const WallDef& wd = walls_[size_t(o.wall)];
        const double yaw = std::atan2(wd.n[0], -wd.n[1]);
        const bool blind = f.name.find("lind") != std::string::npos;
        std::vector<std::pair<double, double>> pieces;  // (s centre, width)
        double top = std::min(H_ - 0.03, o.z1 + 0.15), bottom;
        if (blind) { pieces.push_back({0.5 * (o.s0 + o.s1), o.s1 - o.s0 + 0.05}); bottom = std::max(o.z0, top - rng_.uniform(0.3, 0.9) * (o.z1 - o.z0)); }
        else {
            double cw = rng_.uniform(0.35, 0.7);
            pieces.push_back({o.s0 - cw / 2 + 0.12, cw});
            pieces.push_back({o.s1 + cw / 2 - 0.12, cw});
            bottom = rng_.chance(0.6) ? 0.01 : std::max(0.01, o.z0 - 0.15);
        }
        for (auto& pc : pieces) {
            const double dz = 0.06 + f.depth / 2;
            Vec3 pos = wd.start + wd.dir * pc.first + wd.n * dz + Vec3(0, 0, bottom);
            Box2 b = footprint(pos, yaw, pc.second, f.depth, bottom, top - bottom);
            if (!freeAt(b, -1, 0.0)) continue;
            reserved_.push_back(b);
            Instance in;
            in.mesh = lib_.mesh(item);
            if (!in.mesh) continue;
            in.model = placeMatrix(pos, yaw, pc.second / f.width, 1.0, (top - bottom) / f.height);
            in.id = nextId_++;
            in.label = "curtain";
            in.item = item;
            in.center = pos;
            in.size = Vec3(pc.second, f.depth, top - bottom);
            in.yaw = yaw;
            sc_.instances.push_back(in);
        }
    }
}

Surface Builder::textureSurface(const TextureItem& t, double scale) {
    Surface s;
    s.texture = lib_.texture(t);
    s.tw = t.width * scale;
    s.th = t.height * scale;
    s.name = t.name;
    if (!s.texture.empty() && t.archive.find("ufoai") != std::string::npos) {
        // A colour tint per use, so that one photo texture serves several rooms.
        const cv::Scalar tint(rng_.uniform(0.8, 1.1), rng_.uniform(0.8, 1.1), rng_.uniform(0.8, 1.1));
        cv::multiply(s.texture, tint, s.texture);
        sc_.assetCredits.push_back("texture " + t.name + " (ufoai-textures, UFO: Alien Invasion team; GPL-2+ / CC-BY(-SA) 3.0)");
    }
    return s;
}

// Wall, floor and ceiling materials of one space: real-photo textures (ufoai-textures), Sweet Home
// 3D's textures, or procedural paint and carpet.
Builder::RoomSurfaces Builder::pickSurfaces() {
    auto paint = [&](double amp, double blur) {
        static const cv::Vec3d palette[] = {{215, 228, 238}, {200, 222, 236}, {185, 205, 225}, {225, 232, 235}, {230, 230, 228},
                                            {170, 200, 215}, {205, 210, 190}, {210, 205, 200}, {160, 190, 220}, {220, 225, 215},
                                            {175, 190, 200}, {140, 175, 210}, {200, 190, 175}, {180, 215, 230}};
        cv::Vec3d c = palette[rng_.randint(int(sizeof(palette) / sizeof(palette[0])))];
        double shade = rng_.uniform(0.85, 1.05);
        return paintTexture(c * shade, amp, blur, texSeed_++);
    };
    RoomSurfaces r;
    double u = rng_.uniform();
    if (!lib_.photoWalls.empty() && u < 0.3) r.wall = textureSurface(rng_.pick(lib_.photoWalls), rng_.uniform(0.7, 1.4));
    else if (!lib_.wallTextures.empty() && u < 0.5) r.wall = textureSurface(rng_.pick(lib_.wallTextures), 1.0);
    if (r.wall.texture.empty()) { r.wall.texture = paint(0.025, 6); r.wall.tw = r.wall.th = 1.3; r.wall.name = "paint"; }
    u = rng_.uniform();
    if (!lib_.photoFloors.empty() && u < 0.35) r.floor = textureSurface(rng_.pick(lib_.photoFloors), rng_.uniform(0.6, 1.4));
    else if (!lib_.floorTextures.empty() && u < 0.8) r.floor = textureSurface(rng_.pick(lib_.floorTextures), 1.0);
    if (r.floor.texture.empty()) {  // carpet
        static const cv::Vec3d carpets[] = {{150, 165, 175}, {120, 130, 140}, {110, 120, 125}, {90, 100, 120}, {160, 170, 170}, {100, 90, 80}};
        r.floor.texture = paintTexture(carpets[rng_.randint(6)] * rng_.uniform(0.8, 1.1), 0.08, 1.2, texSeed_++);
        r.floor.tw = r.floor.th = 0.6;
        r.floor.name = "carpet";
    }
    if (!lib_.photoCeilings.empty() && rng_.chance(0.12)) r.ceiling = textureSurface(rng_.pick(lib_.photoCeilings), rng_.uniform(0.8, 1.3));
    if (r.ceiling.texture.empty()) {
        r.ceiling.texture = paintTexture(cv::Vec3d(232, 236, 238), 0.015, 5, texSeed_++);
        r.ceiling.tw = r.ceiling.th = 1.5;
        r.ceiling.name = "ceiling";
    }
    return r;
}

void Builder::addShellInstance(std::shared_ptr<Mesh> m, const std::string& label, uint32_t id) {
    Instance in;
    in.mesh = std::move(m);
    in.id = id;
    in.label = label;
    in.size = Vec3(W_, L_, H_);
    in.center = Vec3(W_ / 2, L_ / 2, H_ / 2);
    sc_.instances.push_back(in);
}

void Builder::shell() {
    const RoomSurfaces room = pickSurfaces();
    addShellInstance(planeMesh(room.floor, W_, L_, 0.0, true), "floor", 1);
    addShellInstance(planeMesh(room.ceiling, W_, L_, H_, false), "ceiling", 2);
    Surface board;
    board.texture = paintTexture(rng_.chance(0.6) ? cv::Vec3d(235, 238, 240) : cv::Vec3d(60, 90, 120), 0.02, 2, texSeed_++, 64);
    for (int w = 0; w < 4; ++w) {
        std::vector<Opening> ops;
        for (const Opening& o : openings_) if (o.wall == w) ops.push_back(o);
        addShellInstance(wallMesh(room.wall, walls_[size_t(w)], H_, ops, T_), "wall", uint32_t(3 + w));
        // Baseboard segments between door openings.
        const WallDef& wd = walls_[size_t(w)];
        std::vector<std::pair<double, double>> segs = {{0, wd.len}};
        for (const Opening& o : ops) {
            if (!o.door) continue;
            std::vector<std::pair<double, double>> next;
            for (auto& sg : segs) {
                if (o.s1 <= sg.first || o.s0 >= sg.second) { next.push_back(sg); continue; }
                if (o.s0 > sg.first) next.push_back({sg.first, o.s0});
                if (o.s1 < sg.second) next.push_back({o.s1, sg.second});
            }
            segs = next;
        }
        for (auto& sg : segs) {
            if (sg.second - sg.first < 0.05) continue;
            Vec3 a = wd.start + wd.dir * sg.first, b = wd.start + wd.dir * sg.second + wd.n * 0.015;
            Vec3 lo(std::min(a[0], b[0]), std::min(a[1], b[1]), 0), hi(std::max(a[0], b[0]), std::max(a[1], b[1]), 0.08);
            addShellInstance(boxMesh(board, lo, hi), "baseboard", 7);
        }
    }
    // Dark backing behind door leaves (a corridor wall); spaces have their own walls.
    Surface back;
    back.texture = paintTexture(cv::Vec3d(120, 130, 140), 0.02, 3, texSeed_++, 64);
    for (const Opening& o : openings_) {
        if (!o.door || o.space >= 0) continue;
        const WallDef& wd = walls_[size_t(o.wall)];
        Vec3 a = wd.start + wd.dir * (o.s0 - 0.2) - wd.n * (T_ + 0.6), b = wd.start + wd.dir * (o.s1 + 0.2) - wd.n * (T_ + 0.62);
        Vec3 lo(std::min(a[0], b[0]), std::min(a[1], b[1]), 0), hi(std::max(a[0], b[0]), std::max(a[1], b[1]), o.z1 + 0.3);
        addShellInstance(boxMesh(back, lo, hi), "corridor", 8);
    }
    // The spaces behind openings: an open-plan wing continues the room's materials.
    for (const SpacePlan& sp : spaces_) {
        const RoomSurfaces m = sp.kind == "open_plan" ? room : pickSurfaces();
        addShellInstance(planeMesh(m.floor, sp.W, sp.L, 0.0, true, sp.x0, sp.y0), "floor", 1);
        addShellInstance(planeMesh(m.ceiling, sp.W, sp.L, H_, false, sp.x0, sp.y0), "ceiling", 2);
        const auto sw = wallDefs(sp.W, sp.L, sp.x0, sp.y0);
        for (int j = 0; j < 4; ++j) {
            std::vector<Opening> ops;
            if (j == sp.frontWall) ops.push_back(sp.hole);
            addShellInstance(wallMesh(m.wall, sw[size_t(j)], H_, ops, 0.0), "wall", uint32_t(3 + j));
        }
    }
    sc_.openings.clear();
    for (const Opening& o : openings_) sc_.openings.push_back(cv::Rect2d(o.s0, o.z0, o.s1 - o.s0, o.z1 - o.z0));
}

// Linear-RGB colour of a light of colour temperature `kelvin` (2700-6500 K), normalised to a red of 1:
// the blackbody colours of the usual 8-bit sRGB table (2700 K: 255,169,87 ... 6500 K: 255,249,253),
// linearised and interpolated.
cv::Vec3f kelvinColor(double kelvin) {
    static const double K[] = {2700, 3000, 3500, 4000, 5000, 6500};
    static const double G[] = {169, 180, 196, 209, 228, 249}, B[] = {87, 107, 137, 163, 206, 253};
    kelvin = std::clamp(kelvin, K[0], K[5]);
    int i = 0;
    while (i < 4 && kelvin > K[i + 1]) ++i;
    const double t = (kelvin - K[i]) / (K[i + 1] - K[i]);
    auto lin = [](double v) { return std::pow(v / 255.0, 2.2); };
    return cv::Vec3f(1.f, float(lin(G[i] + t * (G[i + 1] - G[i]))), float(lin(B[i] + t * (B[i + 1] - B[i]))));
}

void Builder::lights() {
    // Ceiling lamps along the room's long side, a light in each space behind an opening, daylight
    // at a window; at most kMaxLights in all. Colour temperatures vary by lamp (2700-4500 K).
    const double area = W_ * L_;
    bool window = false;
    for (const Opening& o : openings_) window = window || !o.door;
    int nCeil = area > 40 ? 2 + (rng_.chance(0.4) ? 1 : 0) : (area > 16 && rng_.chance(0.5)) ? 2 : 1;
    nCeil = std::max(1, std::min(nCeil, kMaxLights - int(spaces_.size()) - (window ? 1 : 0)));
    const double lampKelvin = rng_.uniform(2700, 4500);
    const bool alongX = W_ > L_;
    for (int i = 0; i < nCeil; ++i) {
        const double f = (i + 0.5) / nCeil;
        Vec3 pos(alongX ? W_ * f : W_ / 2, alongX ? L_ / 2 : L_ * f, 0);
        pos[0] += rng_.uniform(-0.3, 0.3);
        pos[1] += rng_.uniform(-0.3, 0.3);
        int item = rng_.chance(0.85) ? pickItem(Role::CeilingLamp, 1.2, 1.2, std::min(0.9, H_ - 1.9)) : -1;
        double bottom = H_ - 0.05;
        if (item >= 0) {
            const FurnitureItem& fi = lib_.items[size_t(item)];
            Instance in;
            in.mesh = lib_.mesh(item);
            bottom = H_ - fi.height;
            Vec3 p(pos[0], pos[1], bottom);
            in.model = placeMatrix(p, rng_.uniform(0, CV_PI));
            in.id = nextId_++;
            in.label = "ceiling_lamp";
            in.item = item;
            in.center = p;
            in.size = Vec3(fi.width, fi.depth, fi.height);
            in.castShadow = false;
            sc_.instances.push_back(in);
        }
        Light L;
        L.position = Vec3(pos[0], pos[1], std::max(1.7, bottom - 0.08));
        L.color = kelvinColor(lampKelvin + rng_.uniform(-200, 200));
        L.intensity = float(rng_.uniform(5.0, 9.0) * std::sqrt(std::max(1.0, area / 16.0)) / nCeil);
        sc_.lights.push_back(L);
    }
    for (const SpacePlan& sp : spaces_) {
        if (int(sc_.lights.size()) >= kMaxLights - (window ? 1 : 0)) break;
        Light L;
        L.position = Vec3(sp.x0 + sp.W / 2, sp.y0 + sp.L / 2, H_ - 0.1);
        L.color = kelvinColor(rng_.uniform(2700, 5000));
        L.intensity = float(rng_.uniform(2.0, 7.0));
        sc_.lights.push_back(L);
    }
    // Daylight through a window, if any: a cool light just inside the opening.
    for (const Opening& o : openings_) {
        if (o.door || int(sc_.lights.size()) >= kMaxLights) continue;
        const WallDef& wd = walls_[size_t(o.wall)];
        Light L;
        L.position = wd.start + wd.dir * (0.5 * (o.s0 + o.s1)) + wd.n * 0.25 + Vec3(0, 0, 0.5 * (o.z0 + o.z1) + 0.2);
        L.color = kelvinColor(rng_.uniform(5500, 6500));
        L.color[2] *= 1.05f;
        L.intensity = float(rng_.uniform(2.0, 7.0));
        sc_.lights.push_back(L);
        break;
    }
    double amb = rng_.uniform(0.12, 0.35);
    sc_.ambientSky = cv::Vec3f(float(amb * 1.0), float(amb * 1.0), float(amb * 1.05));
    sc_.ambientGround = cv::Vec3f(float(amb * 0.55), float(amb * 0.5), float(amb * 0.45));
}

Scene Builder::build(const SceneOptions& opt) {
    static const char* types[] = {"living_room", "bedroom", "kitchen", "bathroom", "office", "kids_room", "dining_room"};
    static const double weights[] = {0.24, 0.24, 0.16, 0.1, 0.12, 0.07, 0.07};
    std::string type = opt.roomType;
    if (type.empty()) {
        double u = rng_.uniform(), acc = 0;
        type = types[0];
        for (int i = 0; i < 7; ++i) { acc += weights[i]; if (u < acc) { type = types[i]; break; } }
    }
    sc_ = Scene();
    sc_.roomType = type;
    // Plan sizes as in real homes and offices: 2 x 2.5 m bathrooms up to 8 x 12 m open-plan living
    // rooms and offices (skewed towards the smaller sizes), ceilings 2.4-3.2 m.
    auto skewed = [&](double lo, double hi) { return lo + (hi - lo) * std::pow(rng_.uniform(), 1.2); };
    if (type == "bathroom") { W_ = rng_.uniform(2.0, 3.2); L_ = rng_.uniform(2.5, 3.8); }
    else if (type == "kitchen") { W_ = rng_.uniform(2.6, 5.5); L_ = skewed(3.0, 6.5); }
    else if (type == "living_room") { W_ = skewed(3.5, 8.0); L_ = skewed(4.0, 12.0); }
    else if (type == "office") { W_ = skewed(3.0, 8.0); L_ = skewed(3.5, 10.0); }
    else if (type == "dining_room") { W_ = rng_.uniform(3.0, 6.0); L_ = skewed(3.5, 7.0); }
    else if (type == "kids_room") { W_ = rng_.uniform(2.8, 4.5); L_ = rng_.uniform(3.0, 4.5); }
    else { W_ = rng_.uniform(2.8, 5.0); L_ = skewed(3.0, 6.5); }
    if (rng_.chance(0.5)) std::swap(W_, L_);
    H_ = skewed(2.4, 3.2);
    sc_.roomW = W_; sc_.roomL = L_; sc_.roomH = H_;
    texSeed_ = rng_.next();
    walls_ = wallDefs(W_, L_);
    addOpenings(1 + (rng_.chance(0.15) ? 1 : 0), type == "bathroom" ? rng_.randint(2) : 1 + rng_.randint(2) - (rng_.chance(0.15) ? 1 : 0));
    addSpaces(type);
    furnish(type);
    for (const SpacePlan& sp : spaces_) furnishSpace(sp);
    clutter(type);
    decorate(type);
    shell();
    lights();
    for (const Placed& p : placed_) {
        const FurnitureItem& f = lib_.items[size_t(p.item)];
        Instance in;
        in.mesh = lib_.mesh(p.item);
        if (!in.mesh) continue;
        in.model = placeMatrix(p.pos, p.yaw);
        in.id = nextId_++;
        in.label = roleName(f.role);
        in.item = p.item;
        in.center = p.pos;
        in.size = Vec3(f.width, f.depth, f.height);
        in.yaw = p.yaw;
        in.castShadow = !(f.role == Role::CeilingLamp);
        sc_.instances.push_back(in);
    }
    if (lib_.hdriCount() > 0) {
        sc_.hdri = rng_.randint(int(lib_.hdriCount()));
        sc_.hdriYaw = rng_.uniform(0, 2 * CV_PI);
    }
    return sc_;
}

}  // namespace

Scene buildScene(Library& lib, uint64_t seed, const SceneOptions& opt) {
    Builder b(lib, seed);
    return b.build(opt);
}

Scene emptyRoom(double w, double l, double h) {
    Scene s;
    s.roomType = "empty";
    s.roomW = w; s.roomL = l; s.roomH = h;
    Surface plain;
    plain.texture = cv::Mat(4, 4, CV_8UC3, cv::Scalar(200, 200, 200));
    auto add = [&](std::shared_ptr<Mesh> m, const std::string& label, uint32_t id) {
        Instance in; in.mesh = std::move(m); in.id = id; in.label = label; s.instances.push_back(in);
    };
    add(planeMesh(plain, w, l, 0.0, true), "floor", 1);
    add(planeMesh(plain, w, l, h, false), "ceiling", 2);
    auto walls = wallDefs(w, l);
    for (int i = 0; i < 4; ++i) add(wallMesh(plain, walls[size_t(i)], h, {}, 0.1), "wall", uint32_t(3 + i));
    Light L;
    L.position = Vec3(w / 2, l / 2, h - 0.1);
    s.lights.push_back(L);
    return s;
}

// ---------------------------------------------------------------------------------------------
Mat4 cameraPose(const Vec3& p, double yaw, double pitch, double roll) {
    Vec3 f(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    Vec3 x = f.cross(Vec3(0, 0, 1));
    x /= cv::norm(x);
    Vec3 y = f.cross(x);
    double c = std::cos(roll), s = std::sin(roll);
    Vec3 xr = x * c + y * s, yr = -x * s + y * c;
    return Mat4(xr[0], yr[0], f[0], p[0], xr[1], yr[1], f[1], p[1], xr[2], yr[2], f[2], p[2], 0, 0, 0, 1);
}

// NYU's hand-held Kinect: 0.9-1.8 m high, pitch -35..+10 degrees, roll within +-5 degrees. 60 %
// of the poses stand near a wall looking across the room (as a person filming a room does); half of
// the poses in a room with a space beyond an opening look into that space.
Mat4 sampleCameraPose(const Scene& s, Rng& rng) {
    const double maxPitch = 10.0 * CV_PI / 180, minPitch = -35.0 * CV_PI / 180, maxRoll = 5.0 * CV_PI / 180;
    for (int t = 0; t < 100; ++t) {
        const double m = 0.35;
        Vec3 p(rng.uniform(m, s.roomW - m), rng.uniform(m, s.roomL - m), rng.uniform(0.9, 1.8));
        Vec3 target(rng.uniform(0.2, s.roomW - 0.2), rng.uniform(0.2, s.roomL - 0.2), rng.uniform(0.2, 1.1));
        if (rng.chance(0.6)) {  // near one wall, looking at the far half of the room
            const int w = rng.randint(4);
            const double d = rng.uniform(m, std::min(1.2, 0.5 * std::min(s.roomW, s.roomL)));
            const double fx = rng.uniform(0.5, 1.0) * s.roomW - 0.2, fy = rng.uniform(0.5, 1.0) * s.roomL - 0.2;
            if (w == 0) { p[1] = d; target[1] = fy; }
            else if (w == 1) { p[0] = s.roomW - d; target[0] = s.roomW - fx; }
            else if (w == 2) { p[1] = s.roomL - d; target[1] = s.roomL - fy; }
            else { p[0] = d; target[0] = fx; }
        }
        bool inside = false;
        for (const Instance& in : s.instances) {
            if (in.item < 0 || in.label == "rug" || in.label == "door" || in.label == "window") continue;
            double r = 0.5 * std::max(in.size[0], in.size[1]) + 0.25;
            if (std::abs(p[0] - in.center[0]) < r && std::abs(p[1] - in.center[1]) < r && in.center[2] < p[2] + 0.3 &&
                in.center[2] + in.size[2] > p[2] - 1.2)
                inside = true;
        }
        if (inside) continue;
        if (!s.spaces.empty() && rng.chance(0.5)) {  // through an opening, at a point inside the space
            const Scene::Space& sp = s.spaces[size_t(rng.randint(int(s.spaces.size())))];
            target = Vec3(sp.plan.x + sp.plan.width * rng.uniform(0.25, 0.75), sp.plan.y + sp.plan.height * rng.uniform(0.25, 0.75),
                          rng.uniform(0.4, 1.4));
        }
        Vec3 d = target - p;
        double horiz = std::hypot(d[0], d[1]);
        if (horiz < 1.5) continue;
        double yaw = std::atan2(d[1], d[0]) + rng.uniform(-0.15, 0.15);
        double pitch = std::atan2(d[2], horiz) + rng.uniform(-0.12, 0.12);
        pitch = std::clamp(pitch, minPitch, maxPitch);
        double roll = std::clamp(rng.normal() * 0.035, -maxRoll, maxRoll);
        return cameraPose(p, yaw, pitch, roll);
    }
    return cameraPose(Vec3(0.4, 0.4, 1.3), std::atan2(s.roomL, s.roomW), -0.2, 0);
}

}  // namespace synth
