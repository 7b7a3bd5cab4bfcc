// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The room grammar's builder: its state (plan, openings, spaces, placed furniture) and the placement
// primitives the recipes are written in (against a wall, in the centre, beside, in front of, on top).
// One builder makes one scene from one seed; every random draw comes from its Rng, in a fixed order,
// so that a seed gives the same room every time (SynthWorld.SeedsMakeTheRoomsOfTheRenderedFrames).
#pragma once

#include "room_types.hpp"
#include "scene_geometry.hpp"
#include "synth.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace synth { namespace room {

struct Placed
{
    int item;
    Vec3 pos;  // bottom centre
    double yaw;
    Box2 box;
    int wall = -1;
    double s = 0;  // position along the wall
    Role role;
};

// An 8-bit sRGB value (0-255) as linear light (gamma 2.2, as the renderer decodes material colours).
inline double linearFromSrgb8(double v)
{
    return std::pow(std::clamp(v / 255.0, 0.0, 1.0), 2.2);
}

// Adds the light that a closed room reflects onto itself (an integrating sphere) to the scene's
// ambient, for the lights inside [0, roomW] x [0, roomL]: the area-weighted mean linear-RGB
// reflectance of its shell, its floor's, and the share `kept` of the reflectance that openings and
// furniture leave (room_lighting.cpp).
void addBounceLight(Scene& s, const cv::Vec3d& shellReflectance, const cv::Vec3d& floorReflectance,
                    double kept);

class Builder
{
public:
    Builder(Library& lib, uint64_t seed) : lib_(lib), rng_(seed) {}
    Scene build(const SceneOptions& opt);

    // The furnishing recipes of the room types (room_recipes.cpp), named by the room-type table.
    void furnishLivingRoom();
    void furnishBedroom() { furnishBedroomOf(false); }
    void furnishKidsRoom() { furnishBedroomOf(true); }
    void furnishKitchen();
    void furnishBathroom();
    void furnishOffice();
    void furnishDiningRoom();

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
    int appearance_ = 2;  // SceneOptions::appearance
    Rng look_{0};  // appearance 3's draws (seeded per scene), apart from the room's stream
    // Area-weighted mean linear-RGB reflectance of floor, ceiling and walls, and the floor's alone
    // (set by shell() for appearance 3).
    cv::Vec3d shellReflectance_{0.5, 0.5, 0.5}, floorReflectance_{0.3, 0.3, 0.3};
    std::vector<Box2> onTopBoxes_;  // everything standing on furniture tops, so that nothing interpenetrates
    // A space behind one of the room's openings (Scene::Space), with its walls and the hole in the
    // wall that faces the room, in that wall's own coordinates.
    struct SpacePlan
    {
        std::string kind;
        double x0 = 0, y0 = 0, W = 0, L = 0;
        int frontWall = 0;
        Opening hole{0, 0, 0, 0, 0, true};
    };
    std::vector<SpacePlan> spaces_;
    struct RoomSurfaces
    {
        Surface wall, floor, ceiling;
    };

    int pickItem(Role r, double maxW = 1e9, double maxD = 1e9, double maxH = 1e9)
    {
        const auto& v = lib_.byRole[size_t(r)];
        std::vector<int> ok;
        for (int i : v)
        {
            const FurnitureItem& f = lib_.items[size_t(i)];
            if (f.width <= maxW && f.depth <= maxD && f.height <= maxH)
                ok.push_back(i);
        }
        if (ok.empty())
            return -1;
        for (int tries = 0; tries < 4; ++tries)
        {
            int i = rng_.pick(ok);
            if (lib_.mesh(i))
                return i;
        }
        return -1;
    }
    bool freeAt(const Box2& b, int ignore = -1, double margin = 0.02) const
    {
        if (b.x0 < -1e-6 || b.y0 < -1e-6 || b.x1 > W_ + 1e-6 || b.y1 > L_ + 1e-6)
            return false;
        for (size_t i = 0; i < placed_.size(); ++i)
            if (int(i) != ignore && placed_[i].box.overlaps(b, margin))
                return false;
        for (const Box2& r : reserved_)
            if (r.overlaps(b))
                return false;
        return true;
    }
    int commit(int item, const Vec3& pos, double yaw, const Box2& box, int wall = -1, double s = 0)
    {
        Placed p{item, pos, yaw, box, wall, s, lib_.items[size_t(item)].role};
        placed_.push_back(p);
        return int(placed_.size()) - 1;
    }
    // Against wall `w` at position s (centre along the wall); returns placed index or -1.
    int tryWall(int item, int w, double s, double gap = 0.02, bool check = true, double zOverride = -1)
    {
        const FurnitureItem& f = lib_.items[size_t(item)];
        const WallDef& wd = walls_[size_t(w)];
        if (s - f.width / 2 < 0.02 || s + f.width / 2 > wd.len - 0.02)
            return -1;
        double yaw = std::atan2(wd.n[0], -wd.n[1]);
        double z = zOverride >= 0 ? zOverride : f.elevation;
        Vec3 pos = wd.start + wd.dir * s + wd.n * (f.depth / 2 + gap) + Vec3(0, 0, z);
        Box2 b = footprint(pos, yaw, f.width, f.depth, z, f.height);
        if (check && !freeAt(b))
            return -1;
        // Keep tall items out of window openings; keep everything out of door openings.
        for (const Opening& o : openings_)
        {
            if (o.wall != w)
                continue;
            if (s + f.width / 2 > o.s0 - 0.03 && s - f.width / 2 < o.s1 + 0.03 &&
                (o.door || z + f.height > o.z0 - 0.03) && z < o.z1)
                return -1;
        }
        return commit(item, pos, yaw, b, w, s);
    }
    int placeAlongWall(int item, int tries = 25, int wall = -1)
    {
        if (item < 0)
            return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        for (int t = 0; t < tries; ++t)
        {
            int w = wall >= 0 ? wall : rng_.randint(4);
            double len = walls_[size_t(w)].len;
            if (len < f.width + 0.1)
                continue;
            double s = rng_.uniform(f.width / 2 + 0.05, len - f.width / 2 - 0.05);
            if (rng_.chance(0.3))
                s = rng_.chance(0.5) ? f.width / 2 + 0.03 : len - f.width / 2 - 0.03;  // corner
            int r = tryWall(item, w, s);
            if (r >= 0)
                return r;
        }
        return -1;
    }
    int placeCentre(int item, double yawJitter = 0.15, int tries = 25)
    {
        if (item < 0)
            return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        for (int t = 0; t < tries; ++t)
        {
            double yaw = rng_.randint(4) * CV_PI / 2 + rng_.uniform(-yawJitter, yawJitter);
            double m = 0.6 + 0.5 * std::max(f.width, f.depth);
            if (W_ < 2 * m || L_ < 2 * m)
                return -1;
            Vec3 pos(rng_.uniform(m, W_ - m), rng_.uniform(m, L_ - m), f.elevation);
            Box2 b = footprint(pos, yaw, f.width, f.depth, f.elevation, f.height);
            if (freeAt(b, -1, 0.25))
                return commit(item, pos, yaw, b);
        }
        return -1;
    }
    int placeAt(int item, const Vec3& pos, double yaw, int ignore = -1, double margin = 0.02)
    {
        if (item < 0)
            return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        Box2 b = footprint(pos, yaw, f.width, f.depth, pos[2], f.height);
        if (!freeAt(b, ignore, margin))
            return -1;
        return commit(item, pos, yaw, b);
    }
    // Beside a wall-placed item (nightstands by a bed).
    void besides(int parent, Role r, int count)
    {
        if (parent < 0)
            return;
        const Placed p = placed_[size_t(parent)];
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        int item = pickItem(r, 0.7, 0.7, 0.9);
        if (item < 0 || p.wall < 0)
            return;
        const FurnitureItem& f = lib_.items[size_t(item)];
        for (int side = 0; side < 2 && count > 0; ++side)
        {
            double s = p.s + (side == 0 ? -1 : 1) * (pf.width / 2 + f.width / 2 + 0.05);
            if (tryWall(item, p.wall, s) >= 0)
                --count;
        }
    }
    void chairsAround(int table, int maxChairs)
    {
        if (table < 0)
            return;
        const Placed t = placed_[size_t(table)];
        const FurnitureItem& tf = lib_.items[size_t(t.item)];
        int chair = pickItem(rng_.chance(0.85) ? Role::Chair : Role::Stool, 0.7, 0.75, 1.2);
        if (chair < 0)
            return;
        const FurnitureItem& cf = lib_.items[size_t(chair)];
        struct S
        {
            double ox, oy, face;
        };
        std::vector<S> spots;
        double hw = tf.width / 2, hd = tf.depth / 2, inset = cf.depth * 0.5 - 0.12;
        int nW = tf.width > 1.3 ? 2 : 1;
        for (int k = 0; k < nW; ++k)
        {
            double ox = nW == 1 ? 0 : (k == 0 ? -tf.width / 4 : tf.width / 4);
            spots.push_back({ox, -(hd + inset), 0});  // chair in front of table edge -y
            spots.push_back({ox, hd + inset, CV_PI});
        }
        if (tf.depth > 0.7)
        {
            spots.push_back({-(hw + inset), 0, -CV_PI / 2});
            spots.push_back({hw + inset, 0, CV_PI / 2});
        }
        int n = 0;
        for (size_t i = 0; i < spots.size() && n < maxChairs; ++i)
        {
            if (rng_.chance(0.2))
                continue;
            double c = std::cos(t.yaw), s = std::sin(t.yaw);
            Vec3 pos(t.pos[0] + c * spots[i].ox - s * spots[i].oy,
                     t.pos[1] + s * spots[i].ox + c * spots[i].oy, 0);
            // Chair front (-y local) must face the table: chair yaw = table yaw + face + pi.
            double yaw = t.yaw + spots[i].face + rng_.uniform(-0.15, 0.15);
            if (spots[i].face == 0)
                yaw += 0;  // chair at -y side faces +y
            yaw += CV_PI;
            if (placeAt(chair, pos, yaw, table, 0.0) >= 0)
                ++n;
        }
    }
    int inFrontOf(int parent, Role r, double dist)
    {
        if (parent < 0)
            return -1;
        const Placed p = placed_[size_t(parent)];
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        int item = pickItem(r, 1.6, 1.0, 0.8);
        if (item < 0)
            return -1;
        const FurnitureItem& f = lib_.items[size_t(item)];
        Vec3 front(std::sin(p.yaw), -std::cos(p.yaw), 0);
        Vec3 pos = p.pos + front * (pf.depth / 2 + dist + f.depth / 2);
        pos[2] = f.elevation;
        return placeAt(item, pos, p.yaw + (rng_.chance(0.5) ? 0 : CV_PI), -1, 0.05);
    }
    // Small objects on the top surface of a placed item.
    void onTop(int parent, const std::vector<Role>& roles, int count)
    {
        if (parent < 0)
            return;
        const Placed p = placed_[size_t(parent)];
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        if (pf.dropOnTop <= 0.2 || pf.dropOnTop > 1.9)
            return;
        const double top = p.pos[2] + pf.dropOnTop;
        for (int k = 0; k < count * 3 && count > 0; ++k)
        {
            int item =
                pickItem(roles[size_t(rng_.randint(int(roles.size())))], pf.width * 0.8, pf.depth * 0.8, 0.7);
            if (item < 0)
                continue;
            const FurnitureItem& f = lib_.items[size_t(item)];
            double ax = pf.width / 2 - f.width / 2 - 0.02, ay = pf.depth / 2 - f.depth / 2 - 0.02;
            if (ax < 0 || ay < 0)
                continue;
            double ox = rng_.uniform(-ax, ax), oy = rng_.uniform(-ay, ay);
            double c = std::cos(p.yaw), s = std::sin(p.yaw);
            Vec3 pos(p.pos[0] + c * ox - s * oy, p.pos[1] + s * ox + c * oy, top);
            double yaw = p.yaw + rng_.uniform(-0.6, 0.6);
            Box2 b = footprint(pos, yaw, f.width, f.depth, top, f.height);
            bool clash = false;
            for (const Box2& o : onTopBoxes_)
                clash = clash || o.overlaps(b, 0.01);
            if (clash)
                continue;
            onTopBoxes_.push_back(b);
            Placed q{item, pos, yaw, b, -1, 0, f.role};
            placed_.push_back(q);
            if (--count <= 0)
                break;
        }
    }
    void floorClutter(const std::vector<Role>& roles, int count)
    {
        for (int k = 0; k < count * 3 && count > 0; ++k)
        {
            int item = pickItem(roles[size_t(rng_.randint(int(roles.size())))], 0.9, 0.9, 1.0);
            if (item < 0)
                continue;
            int r = rng_.chance(0.5) ? placeAlongWall(item, 6) : placeCentre(item, 0.8, 6);
            if (r >= 0)
                --count;
        }
    }
    void chairAtDesk(int d)
    {
        if (d < 0)
            return;
        const Placed p = placed_[size_t(d)];
        int item = pickItem(rng_.chance(0.2) ? Role::Armchair : Role::Chair, 0.8, 0.8, 1.3);
        if (item < 0)
            return;
        const FurnitureItem& pf = lib_.items[size_t(p.item)];
        const FurnitureItem& cf = lib_.items[size_t(item)];
        Vec3 front(std::sin(p.yaw), -std::cos(p.yaw), 0);
        Vec3 pos = p.pos + front * (pf.depth / 2 + cf.depth * 0.5 - rng_.uniform(0.0, 0.2));
        pos[2] = 0;
        placeAt(item, pos, p.yaw + CV_PI + rng_.uniform(-0.5, 0.5), d, 0.0);
    }
    void addOpenings(int doors, int windows);
    void addSpaces(const RoomType& type);
    void furnishSpace(const SpacePlan& sp);
    void clutter(const RoomType& type);
    void bookStack(int parent);
    Surface textureSurface(const TextureItem& t, double scale);
    RoomSurfaces pickSurfaces();
    void plainerWalls(Surface& wall);
    void addShellInstance(std::shared_ptr<Mesh> m, const std::string& label, uint32_t id);
    // An object instance with the next id; `item` is its catalog entry (-1: procedural).
    Instance& addObject(std::shared_ptr<Mesh> m, const Mat4& model, const std::string& label,
                        const Vec3& center, const Vec3& size, double yaw, int item = -1)
    {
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
    void decorate(const RoomType& type);
    cv::Mat pictureImage();
    void furnishBedroomOf(bool kids);
    // With chance p, an item of role r (within maxW wide, maxH high) against a random wall; its
    // placed index, or -1.
    int againstWall(Role r, double p, double maxW = 3.0, double maxH = 2.4)
    {
        if (!rng_.chance(p))
            return -1;
        return placeAlongWall(pickItem(r, maxW, 1.0, std::min(maxH, H_ - 0.1)));
    }
    void shell();
    void lights();
    // Appearance 3: the room's inter-reflected light as a uniform ambient (room_lighting.cpp).
    void bounceAmbient();
    // Appearance 4: every light's intensity scaled by its own log-normal factor (room_lighting.cpp).
    void unevenLamps();
};

}  // namespace room
}  // namespace synth
