#include "image.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace plant_camera {

bool write_ppm(const Image& img, const std::string& path, std::string& why) {
  const std::string tmp = path + ".part";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    why = tmp + ": " + std::strerror(errno);
    return false;
  }
  std::fprintf(f, "P6\n%d %d\n255\n", img.width, img.height);
  const bool ok = std::fwrite(img.rgb.data(), 1, img.rgb.size(), f) == img.rgb.size();
  if (std::fclose(f) != 0 || !ok) {
    why = tmp + ": write failed";
    std::remove(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    why = path + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace plant_camera
