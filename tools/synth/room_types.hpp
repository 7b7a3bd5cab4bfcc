// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The room types of the indoor world as data: how often each is drawn, its plan sizes, what may lie
// beyond its openings, its windows, pictures, curtains and clutter, and its furnishing recipe
// (room_recipes.cpp). The numbers follow NYU Depth V2's scenes (doc/synthetic_data.md).
#pragma once

#include <string>
#include <vector>

namespace synth { namespace room {

class Builder;

// A plan dimension in metres: uniform in [lo, hi], or skewed towards lo (lo + (hi - lo) u^1.2),
// as the sizes of real rooms are.
struct PlanRange
{
    double lo, hi;
    bool skewed;
};

struct RoomType
{
    const char* name;
    double weight;  // share of the rooms drawn when no type is forced
    PlanRange width, length;  // the plan (swapped half of the time)
    bool fewWindows;  // 0-1 windows instead of 0-2
    bool openPlan;  // may continue into an open-plan wing
    double spaceChance;  // chance of a corridor or a neighbouring room behind an opening
    int pictureDraws;  // framed pictures: uniform in [0, pictureDraws)
    double curtainChance;  // per window
    double clutterPerTop;  // mean small objects per furniture top
    double bookPileChance;  // per furniture top
    int floorItems;  // clutter on the floor: uniform in [0, floorItems]
    float minMedianDepth;  // a view whose median depth is nearer (m) is not kept
    void (Builder::*furnish)();  // the recipe
};

// All room types, in the order their weights are accumulated.
const std::vector<RoomType>& roomTypes();
// The type of this name, or nullptr.
const RoomType* findRoomType(const std::string& name);
// "living_room bedroom ...", for help texts.
std::string roomTypeNames();

}  // namespace room
}  // namespace synth
