// The colour an entity is painted with, from its tags: what a scene, a plugin or a URDF said.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>

#include "emulator/pose.hpp"

namespace emu {
class World;
}

namespace plant_camera {

using Rgb = emu::Vec3;  // 0..1 per channel

// A colour name (red, steel, darkgrey, ...) or "#rrggbb". Unknown names get a colour of their
// own from a hash of the name, so the same name looks the same in every picture.
Rgb named_color(const std::string& name);

// From tags["rgb"] ("r,g,b", 0..1, as URDF links carry) or tags["color"]; false if neither.
bool color_from_tags(const std::map<std::string, std::string>& tags, Rgb& out);

extern const Rgb kLightGrey;  // what has no colour of its own

// The entity's colour, else its nearest ancestor's, else light grey.
Rgb entity_color(const emu::World& world, std::uint32_t entity);

// Every entity's colour, as the world stands: taken on the sim thread for a picture rendered
// off it.
std::unordered_map<std::uint32_t, Rgb> entity_colors(const emu::World& world);

}  // namespace plant_camera
