// Worlds for the benchmarks: a static field and a fleet of kinematic entities that a device
// moves every frame, built in code so the benchmark does not measure YAML parsing.
#pragma once
#include <cmath>
#include <memory>

#include "emulator/emulator.hpp"

namespace bench {

using namespace emu;

// Moves every kinematic entity whose name starts with "mover_" along its own circle.
class Movers final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    ctx.world().for_each([&](const Entity& e) {
      if (e.name().rfind("mover_", 0) == 0) ids_.push_back(e.id);
    });
  }
  void pre_step(const StepInfo& i) override {
    World& w = ctx_->world();
    for (size_t k = 0; k < ids_.size(); ++k) {
      const double a = i.sim_time + 0.001 * k;
      const double cx = double(k % 100) * 2.0 - 100, cy = double(k / 100) * 2.0 - 100;
      w.set_local_pose(ids_[k], Pose(Vec3(cx + 0.5 * std::cos(a), cy + 0.5 * std::sin(a), 2.0), Quat::Identity()));
    }
  }

 private:
  DeviceContext* ctx_ = nullptr;
  std::vector<EntityId> ids_;
};

inline DeviceRegistry registry() {
  DeviceRegistry r;
  auto t = DeviceType::of<Movers>("movers");
  t.doc = "moves mover_* entities in circles";
  t.origin = "bench";
  r.add(std::move(t));
  return r;
}

// n_static boxes on a grid (static geometry never moves), n_kinematic movers above them.
inline Scene scene(int n_static, int n_kinematic, bool with_device) {
  Scene s;
  s.settings.name = "bench";
  s.settings.physics.physics_dt = 1.0 / (s.settings.frame_rate * s.settings.substeps);
  for (int i = 0; i < n_static; ++i) {
    EntitySpec e;
    e.name = "static_" + std::to_string(i);
    e.pose = Pose(Vec3((i % 100) * 2.0 - 100, (i / 100) * 2.0 - 100, 0.25), Quat::Identity());
    e.shapes.push_back(Shape::box(Vec3(0.5, 0.5, 0.5)));
    s.entities.push_back(e);
    s.entity_where.push_back({"bench", 0});
  }
  for (int i = 0; i < n_kinematic; ++i) {
    EntitySpec e;
    e.name = "mover_" + std::to_string(i);
    e.body = BodyType::Kinematic;
    e.pose = Pose(Vec3((i % 100) * 2.0 - 100, (i / 100) * 2.0 - 100, 2.0), Quat::Identity());
    e.shapes.push_back(Shape::box(Vec3(0.3, 0.3, 0.3)));
    s.entities.push_back(e);
    s.entity_where.push_back({"bench", 0});
  }
  if (with_device) {
    DeviceSpec d;
    d.type = "movers";
    d.name = "movers";
    s.devices.push_back(d);
  }
  return s;
}

}  // namespace bench
