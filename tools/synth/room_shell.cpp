// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The room's shell: doors and windows, the spaces beyond openings (corridor, neighbouring room,
// open-plan wing) and their furniture, wall / floor / ceiling materials, walls with reveals,
// baseboards.
#include "room_builder.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace synth { namespace room {

void Builder::addOpenings(int doors, int windows)
{
    auto tryOpening = [&](int item, bool door) {
        if (item < 0)
            return;
        const FurnitureItem& f = lib_.items[size_t(item)];
        double scale = 1.0;
        if (!door && f.tags.find("Adjustable") != std::string::npos)
            scale = rng_.uniform(1.0, 1.8);
        double w = f.width * scale;
        for (int t = 0; t < 20; ++t)
        {
            int wi = rng_.randint(4);
            const WallDef& wd = walls_[size_t(wi)];
            if (wd.len < w + 0.6)
                continue;
            double s = rng_.uniform(0.3 + w / 2, wd.len - 0.3 - w / 2);
            double z0 = door ? 0.0 : (f.elevation > 0.2 ? f.elevation : rng_.uniform(0.75, 1.0));
            double z1 = std::min(z0 + f.height, H_ - 0.08);
            bool clash = false;
            for (const Opening& o : openings_)
                clash = clash || (o.wall == wi && s - w / 2 < o.s1 + 0.3 && s + w / 2 > o.s0 - 0.3);
            if (clash)
                continue;
            openings_.push_back({wi, s - w / 2, s + w / 2, z0, z1, door});
            double yaw = std::atan2(wd.n[0], -wd.n[1]);
            Vec3 pos = wd.start + wd.dir * s - wd.n * (T_ / 2) + Vec3(0, 0, z0);
            addObject(lib_.mesh(item), placeMatrix(pos, yaw, scale, 1, (z1 - z0) / f.height),
                      door ? "door" : "window", pos, Vec3(w, f.depth, z1 - z0), yaw, item);
            if (door)
            {  // keep the floor in front of the door free
                Vec3 c = wd.start + wd.dir * s + wd.n * 0.45;
                reserved_.push_back(footprint(c, yaw, w + 0.1, 0.9, 0, 2.2));
            }
            return;
        }
    };
    for (int i = 0; i < doors; ++i)
        tryOpening(pickItem(Role::Door, 1.2, 0.4, 2.3), true);
    for (int i = 0; i < windows; ++i)
        tryOpening(pickItem(Role::Window, 1.6, 0.4, std::max(0.5, H_ - 1.0)), false);
}

// Spaces beyond the walls, so that views reach as far as NYU's (6-10 m): a corridor running away
// from the room, a neighbouring room behind a doorway, or the other wing of an open-plan space
// behind a wide opening (the plan becomes an L or a T). Each is an axis-aligned box outside the
// room, behind one wall and within that wall's extent, so two spaces never overlap.
void Builder::addSpaces(const RoomType& type)
{
    const bool openPlan = type.openPlan;
    std::vector<std::string> kinds;
    if (openPlan && rng_.chance(0.45))
        kinds.push_back("open_plan");
    if (rng_.chance(type.spaceChance))
        kinds.push_back(rng_.chance(0.5) ? "corridor" : "room");
    if (W_ * L_ > 20 && rng_.chance(0.5))
        kinds.push_back(rng_.chance(0.5) ? "corridor" : "room");
    for (const std::string& kind : kinds)
    {
        for (int t = 0; t < 20; ++t)
        {
            const int wi = rng_.randint(4);
            const WallDef& wd = walls_[size_t(wi)];
            double ow, oh, span,
                depth;  // opening width and height, the space's width along the wall, its depth
            if (kind == "open_plan")
            {
                if (wd.len < 2.4)
                    continue;
                ow = rng_.uniform(1.8, std::min(4.5, wd.len - 0.4));
                oh = rng_.chance(0.5) ? H_ : std::min(H_ - 0.05, rng_.uniform(2.1, 2.45));
                span = std::min(wd.len, ow + rng_.uniform(0.4, 3.0));
                depth = rng_.uniform(2.5, 6.0);
            }
            else if (kind == "corridor")
            {
                ow = rng_.uniform(0.8, 1.3);
                oh = std::min(H_ - 0.1, rng_.uniform(2.0, 2.3));
                span = ow + rng_.uniform(0.3, 0.9);
                depth = rng_.uniform(3.0, 8.0);
            }
            else
            {
                ow = rng_.uniform(0.8, 1.6);
                oh = std::min(H_ - 0.1, rng_.uniform(2.0, 2.4));
                span = rng_.uniform(std::max(ow + 0.6, 2.4), 4.5);
                depth = rng_.uniform(2.5, 5.0);
            }
            if (span > wd.len || span < ow + 0.2)
                continue;
            double a0 = rng_.uniform(0.0, wd.len - span);
            if (rng_.chance(0.35))
                a0 = rng_.chance(0.5) ? 0.0 : wd.len - span;  // flush with a corner
            const double s0 = rng_.uniform(a0 + 0.1, a0 + span - 0.1 - ow), s1 = s0 + ow;
            bool clash = false;
            for (const Opening& o : openings_)
                clash = clash || (o.wall == wi && o.s0 < a0 + span + 0.3 && o.s1 > a0 - 0.3);
            if (clash)
                continue;
            const Vec3 out = -wd.n;
            const Vec3 p0 = wd.start + wd.dir * a0 + out * T_,
                       p1 = wd.start + wd.dir * (a0 + span) + out * (T_ + depth);
            SpacePlan sp;
            sp.kind = kind;
            sp.x0 = std::min(p0[0], p1[0]);
            sp.y0 = std::min(p0[1], p1[1]);
            sp.W = std::abs(p1[0] - p0[0]);
            sp.L = std::abs(p1[1] - p0[1]);
            const auto sw = wallDefs(sp.W, sp.L, sp.x0, sp.y0);
            for (int j = 0; j < 4; ++j)
                if (sw[size_t(j)].n.dot(out) > 0.9)
                    sp.frontWall = j;
            const WallDef& fw = sw[size_t(sp.frontWall)];
            const double e0 = (wd.start + wd.dir * s0 - fw.start).dot(fw.dir),
                         e1 = (wd.start + wd.dir * s1 - fw.start).dot(fw.dir);
            sp.hole = Opening{sp.frontWall, std::min(e0, e1), std::max(e0, e1), 0.0, oh, true};
            openings_.push_back(Opening{wi, s0, s1, 0.0, oh, true, int(spaces_.size())});
            const double yaw = std::atan2(wd.n[0], -wd.n[1]);
            reserved_.push_back(
                footprint(wd.start + wd.dir * (0.5 * (s0 + s1)) + wd.n * 0.45, yaw, ow + 0.1, 0.9, 0, 2.2));
            spaces_.push_back(sp);
            sc_.spaces.push_back(
                {kind, cv::Rect2d(sp.x0, sp.y0, sp.W, sp.L), wd.start + wd.dir * (0.5 * (s0 + s1))});
            break;
        }
    }
}

// A few pieces of furniture against the space's walls (not the one facing the room), clear of the
// way in. They join placed_, so build() turns them into instances like the room's own.
void Builder::furnishSpace(const SpacePlan& sp)
{
    static const std::vector<Role> roomRoles = {Role::Bookcase, Role::Cabinet,    Role::Sofa,
                                                Role::Bed,      Role::Desk,       Role::Wardrobe,
                                                Role::Dresser,  Role::Plant,      Role::Shelves,
                                                Role::Armchair, Role::KitchenLow, Role::TvUnit};
    static const std::vector<Role> corridorRoles = {Role::Plant, Role::Cabinet, Role::Radiator, Role::Shelves,
                                                    Role::Chair};
    const bool corridor = sp.kind == "corridor";
    const std::vector<Role>& roles = corridor ? corridorRoles : roomRoles;
    const int wanted = corridor ? rng_.randint(3) : 2 + rng_.randint(4);
    const auto walls = wallDefs(sp.W, sp.L, sp.x0, sp.y0);
    const WallDef& fw = walls[size_t(sp.frontWall)];
    std::vector<Box2> boxes = {footprint(fw.start + fw.dir * (0.5 * (sp.hole.s0 + sp.hole.s1)) + fw.n * 0.6,
                                         std::atan2(fw.n[0], -fw.n[1]), sp.hole.s1 - sp.hole.s0 + 0.4, 1.2, 0,
                                         2.5)};
    for (int made = 0, tries = 0; made < wanted && tries < 30; ++tries)
    {
        const int item = pickItem(roles[size_t(rng_.randint(int(roles.size())))], corridor ? 1.2 : 2.4,
                                  corridor ? 0.45 : 1.0, H_ - 0.1);
        const int j = rng_.randint(4);
        if (item < 0 || j == sp.frontWall)
            continue;
        const FurnitureItem& f = lib_.items[size_t(item)];
        const WallDef& wd = walls[size_t(j)];
        if (wd.len < f.width + 0.1)
            continue;
        const double s = rng_.uniform(f.width / 2 + 0.03, wd.len - f.width / 2 - 0.03),
                     yaw = std::atan2(wd.n[0], -wd.n[1]);
        const Vec3 pos = wd.start + wd.dir * s + wd.n * (f.depth / 2 + 0.02) + Vec3(0, 0, f.elevation);
        const Box2 b = footprint(pos, yaw, f.width, f.depth, f.elevation, f.height);
        if (b.x0 < sp.x0 || b.y0 < sp.y0 || b.x1 > sp.x0 + sp.W || b.y1 > sp.y0 + sp.L)
            continue;
        bool clash = false;
        for (const Box2& o : boxes)
            clash = clash || o.overlaps(b, 0.03);
        if (clash)
            continue;
        boxes.push_back(b);
        commit(item, pos, yaw, b);
        ++made;
    }
}

Surface Builder::textureSurface(const TextureItem& t, double scale)
{
    Surface s;
    s.texture = lib_.texture(t);
    s.tw = t.width * scale;
    s.th = t.height * scale;
    s.name = t.name;
    if (!s.texture.empty() && t.archive.find("ufoai") != std::string::npos)
    {
        // A colour tint per use, so that one photo texture serves several rooms. Appearance 2
        // tinted the library's cached image in place, so tints compounded over a run's scenes;
        // appearance 3 tints a copy.
        const cv::Scalar tint(rng_.uniform(0.8, 1.1), rng_.uniform(0.8, 1.1), rng_.uniform(0.8, 1.1));
        if (appearance_ >= 3)
            s.texture = s.texture.clone();
        cv::multiply(s.texture, tint, s.texture);
        sc_.assetCredits.push_back("texture " + t.name +
                                   " (ufoai-textures, UFO: Alien Invasion team; GPL-2+ / CC-BY(-SA) 3.0)");
    }
    return s;
}

// A wall paint colour (BGR): off-whites, pale tints, greys.
static cv::Vec3d paintColor(Rng& rng)
{
    static const cv::Vec3d palette[] = {{215, 228, 238}, {200, 222, 236}, {185, 205, 225}, {225, 232, 235},
                                        {230, 230, 228}, {170, 200, 215}, {205, 210, 190}, {210, 205, 200},
                                        {160, 190, 220}, {220, 225, 215}, {175, 190, 200}, {140, 175, 210},
                                        {200, 190, 175}, {180, 215, 230}};
    return palette[rng.randint(int(sizeof(palette) / sizeof(palette[0])))];
}

// Wall, floor and ceiling materials of one space: real-photo textures (ufoai-textures), Sweet Home
// 3D's textures, or procedural paint and carpet.
Builder::RoomSurfaces Builder::pickSurfaces()
{
    auto paint = [&](double amp, double blur) {
        cv::Vec3d c = paintColor(rng_);
        double shade = rng_.uniform(0.85, 1.05);
        return paintTexture(c * shade, amp, blur, texSeed_++);
    };
    RoomSurfaces r;
    double u = rng_.uniform();
    if (!lib_.photoWalls.empty() && u < 0.3)
        r.wall = textureSurface(rng_.pick(lib_.photoWalls), rng_.uniform(0.7, 1.4));
    else if (!lib_.wallTextures.empty() && u < 0.5)
        r.wall = textureSurface(rng_.pick(lib_.wallTextures), 1.0);
    if (r.wall.texture.empty())
    {
        r.wall.texture = paint(0.025, 6);
        r.wall.tw = r.wall.th = 1.3;
        r.wall.name = "paint";
    }
    if (appearance_ >= 3)
        plainerWalls(r.wall);
    u = rng_.uniform();
    if (!lib_.photoFloors.empty() && u < 0.35)
        r.floor = textureSurface(rng_.pick(lib_.photoFloors), rng_.uniform(0.6, 1.4));
    else if (!lib_.floorTextures.empty() && u < 0.8)
        r.floor = textureSurface(rng_.pick(lib_.floorTextures), 1.0);
    if (r.floor.texture.empty())
    {  // carpet
        static const cv::Vec3d carpets[] = {{150, 165, 175}, {120, 130, 140}, {110, 120, 125},
                                            {90, 100, 120},  {160, 170, 170}, {100, 90, 80}};
        r.floor.texture =
            paintTexture(carpets[rng_.randint(6)] * rng_.uniform(0.8, 1.1), 0.08, 1.2, texSeed_++);
        r.floor.tw = r.floor.th = 0.6;
        r.floor.name = "carpet";
    }
    if (!lib_.photoCeilings.empty() && rng_.chance(0.12))
        r.ceiling = textureSurface(rng_.pick(lib_.photoCeilings), rng_.uniform(0.8, 1.3));
    if (r.ceiling.texture.empty())
    {
        r.ceiling.texture = paintTexture(cv::Vec3d(232, 236, 238), 0.015, 5, texSeed_++);
        r.ceiling.tw = r.ceiling.th = 1.5;
        r.ceiling.name = "ceiling";
    }
    return r;
}

// Appearance 3: most real rooms have plain white or off-white emulsion walls, which a camera sees
// without grain at any distance; the v2 walls were tinted, grainy or photo-textured more often.
// A third of the photo- or texture-walled rooms are painted instead, and paint is white in 60 % of
// the rooms, with 10-100 % of v2's grain. The draws come from the look's own stream, so the v2
// draws, and with them the rooms, lights, floors and views of a seed, stay as they are.
void Builder::plainerWalls(Surface& wall)
{
    static const cv::Vec3d whites[] = {{242, 244, 245}, {236, 240, 243}, {232, 238, 242},
                                       {238, 238, 236}, {225, 230, 232}, {244, 242, 238}};
    const bool painted = wall.name == "paint";
    if (!painted && !look_.chance(1.0 / 3.0))
        return;
    cv::Vec3d c = look_.chance(0.6) ? whites[look_.randint(int(sizeof(whites) / sizeof(whites[0])))]
                                    : paintColor(look_);
    wall.texture =
        paintTexture(c * look_.uniform(0.9, 1.04), 0.025 * look_.uniform(0.1, 1.0), 6, look_.next());
    wall.tw = wall.th = 1.3;
    wall.name = "paint";
}

void Builder::addShellInstance(std::shared_ptr<Mesh> m, const std::string& label, uint32_t id)
{
    Instance in;
    in.mesh = std::move(m);
    in.id = id;
    in.label = label;
    in.size = Vec3(W_, L_, H_);
    in.center = Vec3(W_ / 2, L_ / 2, H_ / 2);
    sc_.instances.push_back(in);
}

void Builder::shell()
{
    const RoomSurfaces room = pickSurfaces();
    if (appearance_ >= 3)
    {  // the shell's mean reflectance, for the bounce light (textures are sRGB, BGR order)
        auto linear = [](const Surface& sf) {
            const cv::Scalar m = cv::mean(sf.texture);
            return cv::Vec3d(linearFromSrgb8(m[2]), linearFromSrgb8(m[1]), linearFromSrgb8(m[0]));
        };
        const double flat = W_ * L_, walls = 2 * (W_ + L_) * H_;
        floorReflectance_ = linear(room.floor);
        shellReflectance_ =
            (floorReflectance_ * flat + linear(room.ceiling) * flat + linear(room.wall) * walls) *
            (1.0 / (2 * flat + walls));
    }
    addShellInstance(planeMesh(room.floor, W_, L_, 0.0, true), "floor", 1);
    addShellInstance(planeMesh(room.ceiling, W_, L_, H_, false), "ceiling", 2);
    Surface board;
    board.texture = paintTexture(rng_.chance(0.6) ? cv::Vec3d(235, 238, 240) : cv::Vec3d(60, 90, 120), 0.02,
                                 2, texSeed_++, 64);
    for (int w = 0; w < 4; ++w)
    {
        std::vector<Opening> ops;
        for (const Opening& o : openings_)
            if (o.wall == w)
                ops.push_back(o);
        addShellInstance(wallMesh(room.wall, walls_[size_t(w)], H_, ops, T_), "wall", uint32_t(3 + w));
        // Baseboard segments between door openings.
        const WallDef& wd = walls_[size_t(w)];
        std::vector<std::pair<double, double>> segs = {{0, wd.len}};
        for (const Opening& o : ops)
        {
            if (!o.door)
                continue;
            std::vector<std::pair<double, double>> next;
            for (auto& sg : segs)
            {
                if (o.s1 <= sg.first || o.s0 >= sg.second)
                {
                    next.push_back(sg);
                    continue;
                }
                if (o.s0 > sg.first)
                    next.push_back({sg.first, o.s0});
                if (o.s1 < sg.second)
                    next.push_back({o.s1, sg.second});
            }
            segs = next;
        }
        for (auto& sg : segs)
        {
            if (sg.second - sg.first < 0.05)
                continue;
            Vec3 a = wd.start + wd.dir * sg.first, b = wd.start + wd.dir * sg.second + wd.n * 0.015;
            Vec3 lo(std::min(a[0], b[0]), std::min(a[1], b[1]), 0),
                hi(std::max(a[0], b[0]), std::max(a[1], b[1]), 0.08);
            addShellInstance(boxMesh(board, lo, hi), "baseboard", 7);
        }
    }
    // Dark backing behind door leaves (a corridor wall); spaces have their own walls.
    Surface back;
    back.texture = paintTexture(cv::Vec3d(120, 130, 140), 0.02, 3, texSeed_++, 64);
    for (const Opening& o : openings_)
    {
        if (!o.door || o.space >= 0)
            continue;
        const WallDef& wd = walls_[size_t(o.wall)];
        Vec3 a = wd.start + wd.dir * (o.s0 - 0.2) - wd.n * (T_ + 0.6),
             b = wd.start + wd.dir * (o.s1 + 0.2) - wd.n * (T_ + 0.62);
        Vec3 lo(std::min(a[0], b[0]), std::min(a[1], b[1]), 0),
            hi(std::max(a[0], b[0]), std::max(a[1], b[1]), o.z1 + 0.3);
        addShellInstance(boxMesh(back, lo, hi), "corridor", 8);
    }
    // The spaces behind openings: an open-plan wing continues the room's materials.
    for (const SpacePlan& sp : spaces_)
    {
        const RoomSurfaces m = sp.kind == "open_plan" ? room : pickSurfaces();
        addShellInstance(planeMesh(m.floor, sp.W, sp.L, 0.0, true, sp.x0, sp.y0), "floor", 1);
        addShellInstance(planeMesh(m.ceiling, sp.W, sp.L, H_, false, sp.x0, sp.y0), "ceiling", 2);
        const auto sw = wallDefs(sp.W, sp.L, sp.x0, sp.y0);
        for (int j = 0; j < 4; ++j)
        {
            std::vector<Opening> ops;
            if (j == sp.frontWall)
                ops.push_back(sp.hole);
            addShellInstance(wallMesh(m.wall, sw[size_t(j)], H_, ops, 0.0), "wall", uint32_t(3 + j));
        }
    }
    sc_.openings.clear();
    for (const Opening& o : openings_)
        sc_.openings.push_back(cv::Rect2d(o.s0, o.z0, o.s1 - o.s0, o.z1 - o.z0));
}

}  // namespace room
}  // namespace synth
