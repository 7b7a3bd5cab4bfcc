// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The room-type table. Order and values are part of the world's definition: a seed draws its room
// type by accumulating the weights in this order, so reordering or retuning changes every frame.
#include "room_types.hpp"
#include "room_builder.hpp"

namespace synth { namespace room {

const std::vector<RoomType>& roomTypes()
{
    // clang-format off: one row per room type, in columns
    //                        weight  width              length              few    open   space  pics curtain top  books floor median  recipe
    static const std::vector<RoomType> types = {
        {"living_room",
         0.24,
         {3.5, 8.0, true},
         {4.0, 12.0, true},
         false,
         true,
         0.8,
         4,
         0.6,
         2.0,
         0.5,
         4,
         1.2f,
         &Builder::furnishLivingRoom},
        {"bedroom",
         0.24,
         {2.8, 5.0, false},
         {3.0, 6.5, true},
         false,
         false,
         0.8,
         4,
         0.6,
         1.5,
         0.4,
         3,
         1.2f,
         &Builder::furnishBedroom},
        {"kitchen",
         0.16,
         {2.6, 5.5, false},
         {3.0, 6.5, true},
         false,
         true,
         0.8,
         4,
         0.25,
         2.5,
         0.15,
         2,
         1.2f,
         &Builder::furnishKitchen},
        {"bathroom",
         0.1,
         {2.0, 3.2, false},
         {2.5, 3.8, false},
         true,
         false,
         0.3,
         2,
         0.25,
         1.5,
         0.0,
         1,
         1.0f,
         &Builder::furnishBathroom},
        {"office",
         0.12,
         {3.0, 8.0, true},
         {3.5, 10.0, true},
         false,
         true,
         0.8,
         4,
         0.6,
         2.5,
         0.7,
         4,
         1.2f,
         &Builder::furnishOffice},
        {"kids_room",
         0.07,
         {2.8, 4.5, false},
         {3.0, 4.5, false},
         false,
         false,
         0.8,
         4,
         0.6,
         2.5,
         0.4,
         6,
         1.2f,
         &Builder::furnishKidsRoom},
        {"dining_room",
         0.07,
         {3.0, 6.0, false},
         {3.5, 7.0, true},
         false,
         true,
         0.8,
         4,
         0.6,
         2.0,
         0.3,
         2,
         1.2f,
         &Builder::furnishDiningRoom},
    };
    // clang-format on
    return types;
}

std::string roomTypeNames()
{
    std::string names;
    for (const RoomType& t : roomTypes())
        names += (names.empty() ? "" : " ") + std::string(t.name);
    return names;
}

const RoomType* findRoomType(const std::string& name)
{
    for (const RoomType& t : roomTypes())
        if (name == t.name)
            return &t;
    return nullptr;
}

}  // namespace room
}  // namespace synth
