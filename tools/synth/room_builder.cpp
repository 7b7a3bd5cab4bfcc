// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// One scene from one seed: the room type and plan, then shell, furniture, clutter, decoration and
// lights in a fixed order (room_shell.cpp, room_recipes.cpp, room_decoration.cpp, room_lighting.cpp).
#include "room_builder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace synth {
namespace room {

Scene Builder::build(const SceneOptions& opt)
{
    const std::vector<RoomType>& types = roomTypes();
    const RoomType* type = &types[0];
    if (opt.roomType.empty())
    {
        double u = rng_.uniform(), acc = 0;
        for (const RoomType& t : types)
        {
            acc += t.weight;
            if (u < acc)
            {
                type = &t;
                break;
            }
        }
    }
    else
    {
        type = findRoomType(opt.roomType);
        if (!type)
            throw std::runtime_error("unknown room type '" + opt.roomType + "': choose one of " +
                                     roomTypeNames());
    }
    if (opt.appearance < 2 || opt.appearance > 4)
        throw std::runtime_error("unknown appearance " + std::to_string(opt.appearance) +
                                 ": choose 2, 3 or 4");
    appearance_ = opt.appearance;
    sc_ = Scene();
    sc_.roomType = type->name;
    // Plan sizes as in real homes and offices: 2 x 2.5 m bathrooms up to 8 x 12 m open-plan living
    // rooms and offices (skewed towards the smaller sizes), ceilings 2.4-3.2 m.
    auto skewed = [&](double lo, double hi) { return lo + (hi - lo) * std::pow(rng_.uniform(), 1.2); };
    auto draw = [&](const PlanRange& r) { return r.skewed ? skewed(r.lo, r.hi) : rng_.uniform(r.lo, r.hi); };
    W_ = draw(type->width);
    L_ = draw(type->length);
    if (rng_.chance(0.5))
        std::swap(W_, L_);
    H_ = skewed(2.4, 3.2);
    sc_.roomW = W_;
    sc_.roomL = L_;
    sc_.roomH = H_;
    texSeed_ = rng_.next();
    look_ = Rng(texSeed_ ^ 0x6c6f6f6b76330000ull);
    walls_ = wallDefs(W_, L_);
    addOpenings(1 + (rng_.chance(0.15) ? 1 : 0),
                type->fewWindows ? rng_.randint(2) : 1 + rng_.randint(2) - (rng_.chance(0.15) ? 1 : 0));
    addSpaces(*type);
    (this->*(type->furnish))();
    for (const SpacePlan& sp : spaces_)
        furnishSpace(sp);
    clutter(*type);
    decorate(*type);
    shell();
    lights();
    if (appearance_ >= 4)
        unevenLamps();
    if (appearance_ >= 3)
        bounceAmbient();
    for (const Placed& p : placed_)
    {
        const FurnitureItem& f = lib_.items[size_t(p.item)];
        std::shared_ptr<Mesh> mesh = lib_.mesh(p.item);
        if (!mesh)
            continue;
        addObject(mesh, placeMatrix(p.pos, p.yaw), roleName(f.role), p.pos, Vec3(f.width, f.depth, f.height),
                  p.yaw, p.item)
            .castShadow = f.role != Role::CeilingLamp;
    }
    if (lib_.hdriCount() > 0)
    {
        sc_.hdri = rng_.randint(int(lib_.hdriCount()));
        sc_.hdriYaw = rng_.uniform(0, 2 * CV_PI);
    }
    return sc_;
}

}  // namespace room

Scene buildScene(Library& lib, uint64_t seed, const SceneOptions& opt)
{
    room::Builder b(lib, seed);
    return b.build(opt);
}

Scene emptyRoom(double w, double l, double h)
{
    Scene s;
    s.roomType = "empty";
    s.roomW = w;
    s.roomL = l;
    s.roomH = h;
    Surface plain;
    plain.texture = cv::Mat(4, 4, CV_8UC3, cv::Scalar(200, 200, 200));
    auto add = [&](std::shared_ptr<Mesh> m, const std::string& label, uint32_t id) {
        Instance in;
        in.mesh = std::move(m);
        in.id = id;
        in.label = label;
        s.instances.push_back(in);
    };
    add(planeMesh(plain, w, l, 0.0, true), "floor", 1);
    add(planeMesh(plain, w, l, h, false), "ceiling", 2);
    auto walls = wallDefs(w, l);
    for (int i = 0; i < 4; ++i)
        add(wallMesh(plain, walls[size_t(i)], h, {}, 0.1), "wall", uint32_t(3 + i));
    Light L;
    L.position = Vec3(w / 2, l / 2, h - 0.1);
    s.lights.push_back(L);
    return s;
}

}  // namespace synth
