#include "palette.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "emulator/emulator.hpp"  // stable_hash
#include "emulator/world.hpp"

namespace plant_camera {

const Rgb kLightGrey(0.72, 0.72, 0.72);

namespace {

// Hue (0..1) at fixed saturation and value: bright enough to read, never grey.
Rgb from_hue(double h) {
  const double s = 0.6, v = 0.8;
  const double x = h * 6;
  const int i = int(x) % 6;
  const double f = x - std::floor(x);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0:
      return Rgb(v, t, p);
    case 1:
      return Rgb(q, v, p);
    case 2:
      return Rgb(p, v, t);
    case 3:
      return Rgb(p, q, v);
    case 4:
      return Rgb(t, p, v);
    default:
      return Rgb(v, p, q);
  }
}

}  // namespace

Rgb named_color(const std::string& name_in) {
  static const std::unordered_map<std::string, Rgb> palette = {
      {"white", {0.92, 0.92, 0.9}},     {"lightgrey", {0.75, 0.75, 0.75}}, {"grey", {0.55, 0.55, 0.55}},
      {"darkgrey", {0.3, 0.3, 0.32}},   {"black", {0.08, 0.08, 0.08}},     {"red", {0.8, 0.12, 0.1}},
      {"darkred", {0.5, 0.06, 0.05}},   {"green", {0.15, 0.62, 0.2}},      {"darkgreen", {0.08, 0.38, 0.12}},
      {"blue", {0.15, 0.32, 0.82}},     {"darkblue", {0.07, 0.15, 0.5}},   {"lightblue", {0.55, 0.72, 0.92}},
      {"cyan", {0.1, 0.7, 0.8}},        {"magenta", {0.8, 0.15, 0.7}},     {"purple", {0.5, 0.2, 0.7}},
      {"pink", {0.95, 0.6, 0.7}},       {"yellow", {0.92, 0.8, 0.12}},     {"orange", {0.95, 0.5, 0.1}},
      {"brown", {0.55, 0.35, 0.18}},    {"beige", {0.85, 0.78, 0.6}},      {"steel", {0.6, 0.64, 0.7}},
      {"aluminium", {0.78, 0.8, 0.82}}, {"silver", {0.78, 0.8, 0.82}},     {"copper", {0.75, 0.45, 0.25}},
      {"wood", {0.7, 0.52, 0.3}},
  };
  std::string name;
  for (char c : name_in)
    if (c != ' ' && c != '_' && c != '-') name += char(std::tolower(static_cast<unsigned char>(c)));
  if (name == "gray") name = "grey";
  if (name.size() > 4 && name.compare(name.size() - 4, 4, "gray") == 0) name.replace(name.size() - 4, 4, "grey");
  if (name == "aluminum") name = "aluminium";
  auto f = palette.find(name);
  if (f != palette.end()) return f->second;
  unsigned r, g, b;
  if (name.size() == 7 && name[0] == '#' && std::sscanf(name.c_str() + 1, "%2x%2x%2x", &r, &g, &b) == 3)
    return Rgb(r, g, b) / 255.0;
  return from_hue(double(emu::stable_hash(name) % 3600) / 3600.0);
}

bool color_from_tags(const std::map<std::string, std::string>& tags, Rgb& out) {
  auto rgb = tags.find("rgb");
  if (rgb != tags.end()) {
    double r, g, b;
    if (std::sscanf(rgb->second.c_str(), " %lf , %lf , %lf", &r, &g, &b) == 3) {
      out = Rgb(r, g, b).cwiseMax(0.0).cwiseMin(1.0);
      return true;
    }
  }
  auto named = tags.find("color");
  if (named != tags.end() && !named->second.empty()) {
    out = named_color(named->second);
    return true;
  }
  return false;
}

Rgb entity_color(const emu::World& world, std::uint32_t entity) {
  for (const emu::Entity* e = world.get(entity); e; e = e->parent ? world.get(e->parent) : nullptr) {
    Rgb c;
    if (color_from_tags(e->spec.tags, c)) return c;
  }
  return kLightGrey;
}

std::unordered_map<std::uint32_t, Rgb> entity_colors(const emu::World& world) {
  std::unordered_map<std::uint32_t, Rgb> out;
  world.for_each([&](const emu::Entity& e) { out[e.id] = entity_color(world, e.id); });
  return out;
}

}  // namespace plant_camera
