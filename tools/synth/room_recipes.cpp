// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The furnishing recipe of each room type, written in the builder's placement primitives: what
// stands where, and how likely. The order of the calls is the order of the random draws: changing
// it changes the rooms that every seed makes.
#include "room_builder.hpp"

#include <set>
#include <string>
#include <vector>

namespace synth { namespace room {

namespace {
const std::vector<Role> kDecor = {Role::Small, Role::Small, Role::Small, Role::TableLamp};
}

void Builder::furnishLivingRoom()
{
    int sofa = againstWall(Role::Sofa, 0.95);
    if (rng_.chance(0.45))
    {
        int rug = pickItem(Role::Rug, W_ - 1.0, L_ - 1.0);
        if (rug >= 0)
        {
            const FurnitureItem& f = lib_.items[size_t(rug)];
            std::shared_ptr<Mesh> mesh = lib_.mesh(rug);
            Vec3 pos(W_ / 2 + rng_.uniform(-0.3, 0.3), L_ / 2 + rng_.uniform(-0.3, 0.3), 0.002);
            double yaw = rng_.randint(2) * CV_PI / 2;
            if (mesh && f.width < W_ - 0.4 && f.depth < L_ - 0.4)
                addObject(mesh, placeMatrix(pos, yaw), "rug", pos, Vec3(f.width, f.depth, f.height), yaw,
                          rug);
        }
    }
    int table = inFrontOf(sofa, Role::CoffeeTable, rng_.uniform(0.35, 0.6));
    onTop(table, kDecor, rng_.randint(4));
    for (int i = 0; i < rng_.randint(3); ++i)
        placeCentre(pickItem(Role::Armchair), 0.5);
    int tv = againstWall(Role::TvUnit, 0.5);
    if (tv < 0)
    {
        int cab = againstWall(Role::Cabinet, 0.7, 2.0, 1.2);
        onTop(cab, {Role::Tv, Role::Small, Role::Small}, 1 + rng_.randint(3));
    }
    else
        onTop(tv, kDecor, rng_.randint(3));
    for (int i = 0; i < 1 + rng_.randint(3); ++i)
        onTop(againstWall(Role::Bookcase, 0.6), kDecor, rng_.randint(3));
    onTop(againstWall(Role::Shelves, 0.4), kDecor, rng_.randint(3));
    againstWall(Role::Dresser, 0.3);
    againstWall(Role::Piano, 0.08);
    for (int i = 0; i < rng_.randint(3); ++i)
        againstWall(Role::Plant, 0.7);
    againstWall(Role::FloorLamp, 0.5);
    againstWall(Role::Radiator, 0.3);
    if (rng_.chance(0.4))
        chairsAround(placeCentre(pickItem(Role::DiningTable, 1.8, 1.2)), 4);
    floorClutter({Role::Box, Role::Small, Role::Toy, Role::Plant}, rng_.randint(4));
}

void Builder::furnishBedroomOf(bool kids)
{
    int bed = -1;
    for (int t = 0; t < 3 && bed < 0; ++t)
        bed = placeAlongWall(pickItem(kids && rng_.chance(0.4) ? Role::BabyBed : Role::Bed, kids ? 1.6 : 2.2),
                             25);
    besides(bed, Role::Nightstand, kids ? 1 : 2);
    for (size_t i = 0, n0 = placed_.size(); i < n0; ++i)
        if (placed_[i].role == Role::Nightstand)
            onTop(int(i), {Role::TableLamp, Role::Small}, 1 + rng_.randint(2));
    onTop(bed, {Role::Small}, rng_.randint(2));
    againstWall(Role::Wardrobe, 0.75);
    int dr = againstWall(Role::Dresser, 0.5);
    onTop(dr, kDecor, rng_.randint(4));
    if (rng_.chance(0.35))
    {
        int d = againstWall(Role::Desk, 1.0, 1.6);
        onTop(d, kDecor, rng_.randint(4));
        chairAtDesk(d);
    }
    againstWall(Role::Chair, 0.3);
    againstWall(Role::Bookcase, kids ? 0.6 : 0.3);
    againstWall(Role::Shelves, 0.3);
    againstWall(Role::Plant, 0.3);
    againstWall(Role::Radiator, 0.3);
    if (kids)
        floorClutter({Role::Toy, Role::Toy, Role::Small, Role::Box}, 2 + rng_.randint(4));
    else
        floorClutter({Role::Box, Role::Small}, rng_.randint(3));
}

void Builder::furnishKitchen()
{
    // A run of low units along one or two walls, upper cabinets above, fridge at an end.
    int w0 = rng_.randint(4);
    for (int run = 0; run < (rng_.chance(0.5) ? 2 : 1); ++run)
    {
        int w = (w0 + run) % 4;
        double len = walls_[size_t(w)].len;
        double s = 0.02;
        if (rng_.chance(0.6))
        {
            int fr = pickItem(Role::Fridge, 1.0, 0.9, H_ - 0.1);
            if (fr >= 0)
            {
                double fw = lib_.items[size_t(fr)].width;
                if (tryWall(fr, w, s + fw / 2) >= 0)
                    s += fw + 0.01;
            }
        }
        int mainItem = -1;
        for (int t = 0; t < 12 && mainItem < 0; ++t)
        {
            int c = pickItem(Role::KitchenLow, 1.3, 0.8);
            if (c < 0)
                break;
            const std::string& nm = lib_.items[size_t(c)].name;
            if (nm.find("abinet") != std::string::npos || nm.find("rawer") != std::string::npos ||
                nm.find("upboard") != std::string::npos)
                mainItem = c;
        }
        int upItem = rng_.chance(0.7) ? pickItem(Role::KitchenUpper, 1.3, 0.6) : -1;
        std::set<int> specials;
        for (int k = 0; k < 12 && mainItem >= 0; ++k)
        {
            int lowItem = mainItem;
            if (rng_.chance(0.3))
            {
                int other = pickItem(Role::KitchenLow, 1.3, 0.8);
                if (other >= 0 && !specials.count(other))
                {
                    lowItem = other;
                    specials.insert(other);
                }
            }
            const FurnitureItem& lf = lib_.items[size_t(lowItem)];
            if (s + lf.width > len - 0.02)
                break;
            int r = tryWall(lowItem, w, s + lf.width / 2);
            if (r >= 0)
            {
                onTop(r, {Role::Small, Role::Small}, rng_.randint(3));
                if (upItem >= 0 && lf.height < 1.3)
                {
                    const FurnitureItem& uf = lib_.items[size_t(upItem)];
                    double z = uf.elevation > 1.2 ? uf.elevation : 1.45;
                    if (z + uf.height < H_ - 0.02)
                        tryWall(upItem, w, s + lf.width / 2, 0.02, true, z);
                }
                s += lf.width + 0.005;
            }
            else
                s += 0.3;
        }
    }
    againstWall(Role::KitchenHigh, 0.3);
    int table = placeCentre(pickItem(Role::DiningTable, 1.8, 1.2), 0.1);
    chairsAround(table, 2 + rng_.randint(3));
    onTop(table, {Role::Small}, 1 + rng_.randint(4));
    againstWall(Role::Plant, 0.2);
    againstWall(Role::Radiator, 0.2);
    floorClutter({Role::Small, Role::Box}, rng_.randint(2));
}

void Builder::furnishBathroom()
{
    againstWall(Role::Bathtub, 0.75);
    againstWall(Role::Toilet, 0.9);
    int wb = againstWall(Role::Washbasin, 0.95);
    onTop(wb, {Role::Small}, rng_.randint(3));
    againstWall(Role::Shower, 0.35);
    againstWall(Role::Radiator, 0.4);
    againstWall(Role::Cabinet, 0.4, 1.0);
    againstWall(Role::Plant, 0.15);
    floorClutter({Role::Small}, rng_.randint(2));
}

void Builder::furnishOffice()
{
    for (int i = 0; i < 1 + rng_.randint(3); ++i)
    {
        int d = againstWall(Role::Desk, 1.0, 2.4);
        onTop(d, {Role::Electronics, Role::Small, Role::Small, Role::TableLamp}, 1 + rng_.randint(4));
        chairAtDesk(d);
    }
    for (int i = 0; i < 1 + rng_.randint(3); ++i)
        againstWall(Role::Bookcase, 0.8);
    int cab = againstWall(Role::Cabinet, 0.5, 1.5);
    onTop(cab, kDecor, rng_.randint(3));
    againstWall(Role::Shelves, 0.4);
    againstWall(Role::Plant, 0.5);
    againstWall(Role::Radiator, 0.3);
    floorClutter({Role::Box, Role::Small}, rng_.randint(3));
}

void Builder::furnishDiningRoom()
{
    int table = placeCentre(pickItem(Role::DiningTable, 2.4, 1.3), 0.05);
    chairsAround(table, 4 + rng_.randint(3));
    onTop(table, {Role::Small, Role::Small}, 2 + rng_.randint(4));
    int dr = againstWall(Role::Dresser, 0.7);
    onTop(dr, kDecor, rng_.randint(4));
    againstWall(Role::Cabinet, 0.5);
    againstWall(Role::Bookcase, 0.4);
    for (int i = 0; i < rng_.randint(3); ++i)
        againstWall(Role::Plant, 0.6);
    againstWall(Role::Radiator, 0.3);
}

}  // namespace room
}  // namespace synth
