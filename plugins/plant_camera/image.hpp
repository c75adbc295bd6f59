// A picture in memory (8-bit RGB, rows from the top) and its binary PPM (P6) file.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace plant_camera {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 3 bytes a pixel, row after row
  Image(int w, int h) : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, 0) {}
};

// Writes `path` through a temporary file and a rename, so a reader never sees half a picture.
// False (with why) if the file cannot be written.
bool write_ppm(const Image& img, const std::string& path, std::string& why);

}  // namespace plant_camera
