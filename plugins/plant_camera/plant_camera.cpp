// plant_camera: a virtual photographer. At the first frame, every `interval` seconds of sim time
// and on request it takes the plant as it stands (a frozen copy of the world's ray geometry and
// every entity's colour) and renders and writes the PPM picture on a thread of its own: a
// picture costs the frame about a millisecond, not the 0.1 to 0.4 s of rendering, which overran
// realtime frames. One picture is in the making at a time. On the frames in between it only
// compares two numbers.
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <limits>
#include <optional>

#include "camera.hpp"
#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/thread_priority.hpp"
#include "emulator/world.hpp"
#include "image.hpp"
#include "renderer.hpp"

namespace {

using namespace emu;
using namespace plant_camera;

class PlantCamera final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    CameraSpec spec;
    spec.eye = p.get_vec3("eye");
    spec.target = p.get_vec3("target");
    spec.up = p.get_vec3("up");
    spec.fov_deg = p.get_double("fov_deg");
    spec.ortho_width = p.get_double("ortho_width");
    spec.width = int(p.get_int("width"));
    spec.height = int(p.get_int("height"));
    spec.orthographic = p.get_string("projection") == "orthographic";
    try {
      camera_.emplace(spec);
    } catch (const std::invalid_argument& e) {
      // The camera names the key first ("target: ..."): point the error at that key's line.
      const std::string why = e.what();
      const std::string key = why.substr(0, why.find(':'));
      throw p.error(p.has(key) ? key : "eye", "parameter '" + key + "'" + why.substr(key.size()));
    }
    interval_ = p.get_double("interval");
    light_.max_distance = p.get_double("max_distance");
    const Vec3 sun = p.get_vec3("sun");
    if (!(sun.norm() > 0)) throw p.invalid("sun", "must be a non-zero direction");
    light_.sun = sun.normalized();
    light_.ambient = p.get_double("ambient");
    light_.supersample = int(p.get_int("supersample"));
    out_dir_ = p.get_string("out_dir");
    if (out_dir_.empty() && !ctx.out_dir().empty()) out_dir_ = ctx.out_dir() + "/pictures";
    if (out_dir_.empty()) throw p.invalid("out_dir", "no folder for the pictures (give out_dir, or run with --out)");
    std::error_code ec;
    std::filesystem::create_directories(out_dir_, ec);
    if (ec) throw p.invalid("out_dir", "cannot create '" + out_dir_ + "': " + ec.message());
    // Device names may hold slashes; a file name may not.
    for (char c : ctx.name()) file_stem_ += (c == '/' ? '_' : c);
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      snapshot_srv_ = nh->advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
          "snapshot", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& r) {
            snapshot_ = true;  // calls are delivered at frame start: this frame's post_step renders
            r.success = true;
            r.message = "a picture at the end of this frame";
            return true;
          });
    }
  }

  ~PlantCamera() override { finish_picture(false); }  // the last picture is written before the emulator ends

  void post_step(const StepInfo& info) override {
    if (in_making_.valid() && in_making_.wait_for(std::chrono::seconds(0)) == std::future_status::ready)
      finish_picture(true);
    // Slack for sim times such as 0.1 * 3 that land a hair below the interval's multiple.
    // on the run's own time: a reset run takes its pictures where the first run took them
    const bool due = info.run_time + 1e-9 >= next_due_;
    if (!due && !snapshot_) return;
    snapshot_ = false;
    if (due) next_due_ = (std::floor((info.run_time + 1e-9) / interval_) + 1) * interval_;
    take_picture(info.frame);
  }

  void reset() override {
    finish_picture(true);
    next_due_ = -std::numeric_limits<double>::infinity();
    snapshot_ = false;
    pictures_ = 0;
    last_ms_ = 0;
    last_file_.clear();
  }

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("pictures", std::to_string(pictures_));
    out.emplace_back("last_render_ms", std::to_string(last_ms_));
    out.emplace_back("last_file", last_file_);
  }

 private:
  struct Made {
    std::string file, error;
    double ms = 0;
  };

  void take_picture(std::uint64_t frame) {
    finish_picture(true);  // the one before is written first
    char number[32];
    std::snprintf(number, sizeof number, "%06llu", static_cast<unsigned long long>(frame));
    const std::string file = file_stem_ + "_" + number + ".ppm";
    // said at the frame it shows, so the event log repeats run after run
    ctx_->event("picture", JsonFields().add("file", file));
    ++pictures_;
    in_making_ =
        std::async(std::launch::async, [rays = ctx_->world().freeze_rays(), colors = entity_colors(ctx_->world()),
                                        camera = *camera_, light = light_, path = out_dir_ + "/" + file, file] {
          run_at_normal_priority();  // never at the sim thread's real-time priority (--sim-priority)
          // wall time for diagnostics only: it never reaches the event log
          const auto t0 = std::chrono::steady_clock::now();
          Made made{file, "", 0};
          write_ppm(render(*rays, colors, camera, light), path, made.error);
          made.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          return made;
        });
  }

  // Waits for the picture in the making, if any; `report`: a failed write becomes an event.
  void finish_picture(bool report) {
    if (!in_making_.valid()) return;
    const Made made = in_making_.get();
    last_ms_ = made.ms;
    if (made.error.empty())
      last_file_ = made.file;
    else if (report)
      ctx_->event("write_failed", JsonFields().add("file", made.file).add("error", made.error));
  }

  DeviceContext* ctx_ = nullptr;
  std::optional<Camera> camera_;
  Lighting light_;
  double interval_ = 5;
  double next_due_ = -std::numeric_limits<double>::infinity();  // the first frame is due
  bool snapshot_ = false;
  std::string out_dir_, file_stem_, last_file_;
  unsigned long pictures_ = 0;
  double last_ms_ = 0;
  std::future<Made> in_making_;
  ros::ServiceServer snapshot_srv_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<PlantCamera>("plant_camera");
  t.doc =
      "renders the plant with the ray mirror every `interval` s to <out_dir>/<name>_<frame>.ppm; /<name>/snapshot "
      "(Trigger)";
  t.priority =  // Late in each phase: the picture shows the frame as the other devices left it.
      100;
  t.params = {
      emu::ParamSpec{"eye", ParamType::Vec3, "", "where the camera stands (world, m)"}.in(-1e4, 1e4),
      emu::ParamSpec{"target", ParamType::Vec3, "", "the point it looks at (world, m)"}.in(-1e4, 1e4),
      emu::ParamSpec{"up", ParamType::Vec3, "[0, 0, 1]", "up in the picture (along the view: world +y is up)"}.in(-1e3,
                                                                                                                  1e3),
      emu::ParamSpec{"projection", ParamType::String, "perspective", "perspective or orthographic"}.one_of(
          {"perspective", "orthographic"}),
      emu::ParamSpec{"fov_deg", ParamType::Double, "45", "vertical field of view (perspective, degrees)"}.in(1, 170),
      emu::ParamSpec{"ortho_width", ParamType::Double, "10", "m across the picture (orthographic)"}.above_zero(1e4),
      emu::ParamSpec{"width", ParamType::Int, "800", "pixels"}.in(1, 8192),
      emu::ParamSpec{"height", ParamType::Int, "500", "pixels"}.in(1, 8192),
      emu::ParamSpec{"interval", ParamType::Double, "5", "s of sim time between pictures (one at the first frame too)"}
          .above_zero(1e6),
      {"out_dir", ParamType::String, "''", "folder for the pictures (created; '': <--out folder>/pictures)"},
      emu::ParamSpec{"max_distance", ParamType::Double, "200", "m: farther is sky, and shadows from farther are lost"}
          .above_zero(1e5),
      emu::ParamSpec{"sun", ParamType::Vec3, "[-0.45, -0.3, 1]", "direction towards the sun (world)"}.in(-1e3, 1e3),
      emu::ParamSpec{"ambient", ParamType::Double, "0.35", "share of light in the shade (0 to 1)"}.in(0, 1),
      emu::ParamSpec{"supersample", ParamType::Int, "1", "rays per pixel along each axis: 1 off, 2 to 4 anti-aliased"}
          .in(1, 4),
  };
  registry.add(std::move(t));
}
