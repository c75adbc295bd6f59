// The feeder comparison's plain-ODE engine: the emulator's feeder scene written directly against
// ODE, as one would without the emulator, so that the comparison can say what the emulator's
// core costs on top of the physics library it uses. The same ODE library and the same physics
// choices as the emulator's World (world settings, three broad-phase spaces, contact surfaces,
// the plate as a body-less geom whose velocity becomes the contacts' surface motion, sleeping),
// none of its bookkeeping (entities, geom tags, the pair sort, contact events, devices, logs).
//
//   bench_feeder_ode INPUT.yaml   (written by ode_feeder.py) -> one JSON line on stdout
//
// Timed as the emulator's frame is and as the other engines' steps are, both: `wall_s` is the
// vibration's frames whole (the plate's motion, the steps, reading the rings' poses),
// `steps_wall_s` the physics steps only.
#include <ode/ode.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

namespace {

struct Geom {  // what the callback needs of a geom, kept where dGeomGetData points
  double friction;
  bool plate;
};

struct Sim {
  dWorldID world;
  dSpaceID dynamic, statics, kinematic;
  dJointGroupID contacts;
  int max_contacts;
  dGeomID plate;
  double plate_v[3] = {0, 0, 0};
  bool plate_moving = false;
};

Sim sim;

void near(void*, dGeomID a, dGeomID b) {
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, nullptr, &near);
    return;
  }
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (ba && ba == bb) return;
  const bool awake_a = ba && dBodyIsEnabled(ba), awake_b = bb && dBodyIsEnabled(bb);
  const bool plate = a == sim.plate || b == sim.plate;
  if (!awake_a && !awake_b && !(plate && sim.plate_moving)) return;  // asleep on something still
  dContact c[64];
  const int n = dCollide(a, b, std::min(sim.max_contacts, 64), &c[0].geom, sizeof(dContact));
  if (n <= 0) return;
  if (plate && sim.plate_moving) {  // the moving plate wakes what it touches
    if (ba && !awake_a) dBodyEnable(ba);
    if (bb && !awake_b) dBodyEnable(bb);
  }
  const auto* ga = static_cast<const Geom*>(dGeomGetData(a));
  const auto* gb = static_cast<const Geom*>(dGeomGetData(b));
  for (int i = 0; i < n; ++i) {
    c[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c[i].surface.mu = std::min(ga->friction, gb->friction);
    c[i].surface.soft_erp = 0.2;
    c[i].surface.soft_cfm = 1e-5;
    if (plate) {
      // the plate's velocity as the contact's surface motion: tangential, and along the normal
      // (which points into g1: a plate that is g2 pushes along it)
      const double* nr = c[i].geom.normal;
      const double vn = sim.plate_v[0] * nr[0] + sim.plate_v[1] * nr[1] + sim.plate_v[2] * nr[2];
      const double vt[3] = {sim.plate_v[0] - vn * nr[0], sim.plate_v[1] - vn * nr[1], sim.plate_v[2] - vn * nr[2]};
      const double speed = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
      if (speed > 1e-9) {
        c[i].surface.mode |= dContactFDir1 | dContactMotion1;
        for (int k = 0; k < 3; ++k) c[i].fdir1[k] = vt[k] / speed;
        c[i].surface.motion1 = speed;
      }
      if (std::abs(vn) > 1e-9) {
        c[i].surface.mode |= dContactMotionN;
        c[i].surface.motionN = a == sim.plate ? -vn : vn;
      }
    }
    dJointAttach(dJointCreateContact(sim.world, sim.contacts, &c[i]), ba, bb);
  }
}

void step(double dt) {
  dSpaceCollide(sim.dynamic, nullptr, &near);
  dSpaceCollide2(reinterpret_cast<dGeomID>(sim.dynamic), reinterpret_cast<dGeomID>(sim.kinematic), nullptr, &near);
  dSpaceCollide2(reinterpret_cast<dGeomID>(sim.dynamic), reinterpret_cast<dGeomID>(sim.statics), nullptr, &near);
  dWorldQuickStep(sim.world, dt);
  dJointGroupEmpty(sim.contacts);
}

std::vector<double> vec(const YAML::Node& n) { return n.as<std::vector<double>>(); }

void quat(const std::vector<double>& xyzw, dQuaternion q) {  // ODE's order is w, x, y, z
  q[0] = xyzw[3], q[1] = xyzw[0], q[2] = xyzw[1], q[3] = xyzw[2];
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s INPUT.yaml (written by ode_feeder.py)\n", argv[0]);
    return 2;
  }
  const YAML::Node in = YAML::LoadFile(argv[1]);
  const YAML::Node s = in["settings"];
  const double dt = s["physics_dt"].as<double>();
  const int per_frame = s["steps_per_frame"].as<int>(), settle = s["settle_steps"].as<int>(),
            vibrate = s["vibrate_steps"].as<int>();
  dInitODE2(0);
  sim.world = dWorldCreate();
  const auto g = vec(s["gravity"]);
  dWorldSetGravity(sim.world, g[0], g[1], g[2]);
  dWorldSetERP(sim.world, s["erp"].as<double>());
  dWorldSetCFM(sim.world, s["cfm"].as<double>());
  dWorldSetContactSurfaceLayer(sim.world, 0.0005);
  dWorldSetContactMaxCorrectingVel(sim.world, 1.0);
  dWorldSetQuickStepNumIterations(sim.world, s["solver_iterations"].as<int>());
  const bool sleep = s["auto_disable"].as<bool>();
  if (sleep) {
    dWorldSetAutoDisableFlag(sim.world, 1);
    dWorldSetAutoDisableLinearThreshold(sim.world, 0.01);
    dWorldSetAutoDisableAngularThreshold(sim.world, 0.01);
    dWorldSetAutoDisableSteps(sim.world, 20);
  }
  sim.max_contacts = s["max_contacts"].as<int>();
  sim.dynamic = dSweepAndPruneSpaceCreate(nullptr, dSAP_AXES_XYZ);
  dVector3 c0 = {0, 0, 0, 0}, ext = {400, 400, 400, 0};
  sim.statics = dQuadTreeSpaceCreate(nullptr, c0, ext, 7);
  sim.kinematic = dSweepAndPruneSpaceCreate(nullptr, dSAP_AXES_XYZ);
  sim.contacts = dJointGroupCreate(0);
  std::vector<Geom> tags;
  tags.reserve(in["statics"].size() + 2);
  for (const auto& b : in["statics"]) {
    const auto c = vec(b["centre"]), h = vec(b["half"]);
    dGeomID geom = dCreateBox(sim.statics, 2 * h[0], 2 * h[1], 2 * h[2]);
    dGeomSetPosition(geom, c[0], c[1], c[2]);
    dQuaternion q;
    quat(vec(b["quat"]), q);
    dGeomSetQuaternion(geom, q);
    tags.push_back({b["friction"].as<double>(), false});
    dGeomSetData(geom, &tags.back());
  }
  const YAML::Node p = in["plate"];
  const auto pc = vec(p["centre"]), ph = vec(p["half"]);
  sim.plate = dCreateBox(sim.kinematic, 2 * ph[0], 2 * ph[1], 2 * ph[2]);
  dGeomSetPosition(sim.plate, pc[0], pc[1], pc[2]);
  tags.push_back({p["friction"].as<double>(), true});
  dGeomSetData(sim.plate, &tags.back());
  // the O-ring: capsules on one body, its mass at uniform density (as the emulator's World)
  const YAML::Node r = in["ring"];
  const double ring_mass = r["mass"].as<double>();
  static Geom ring_tag{r["friction"].as<double>(), false};
  std::vector<dBodyID> rings;
  for (const auto& pose : in["rings"]) {
    const auto xyz = vec(pose["xyz"]);
    dBodyID body = dBodyCreate(sim.world);
    dMass total;
    dMassSetZero(&total);
    for (const auto& cap : r["capsules"]) {
      const double radius = cap["radius"].as<double>(), length = cap["length"].as<double>();
      const auto at = vec(cap["centre"]);
      dQuaternion q;
      quat(vec(cap["quat"]), q);
      dMass m;
      dMassSetCapsule(&m, 1.0, 3, radius, length);
      dMatrix3 R;
      dRfromQ(R, q);
      dMassRotate(&m, R);
      dMassTranslate(&m, at[0], at[1], at[2]);
      dMassAdd(&total, &m);
      dGeomID geom = dCreateCapsule(sim.dynamic, radius, length);
      dGeomSetData(geom, &ring_tag);
      dGeomSetBody(geom, body);
      dGeomSetOffsetPosition(geom, at[0], at[1], at[2]);  // the ring's centre is its centre of mass
      dGeomSetOffsetQuaternion(geom, q);
    }
    dMassTranslate(&total, -total.c[0], -total.c[1], -total.c[2]);
    dMassAdjust(&total, ring_mass);
    dBodySetMass(body, &total);
    dBodySetAutoDisableFlag(body, sleep ? 1 : 0);
    dBodySetPosition(body, xyz[0], xyz[1], xyz[2]);
    dQuaternion q;
    quat(vec(pose["quat"]), q);
    dBodySetQuaternion(body, q);
    rings.push_back(body);
  }
  // per vibration step: the plate's offset at its end and its velocity over it (read before the
  // timing starts)
  std::vector<std::vector<double>> offsets, velocities;
  for (const auto& w : in["plate_motion"]) offsets.push_back(vec(w[0])), velocities.push_back(vec(w[1]));
  if (vibrate <= 0 || per_frame <= 0 || int(offsets.size()) < vibrate) {
    std::fprintf(stderr,
                 "%s: vibrate_steps %d and steps_per_frame %d must be positive, plate_motion (%zu steps) as long\n",
                 argv[1], vibrate, per_frame, offsets.size());
    return 2;
  }
  const double penetration_z = -0.001;
  std::vector<bool> penetrated(rings.size(), false);
  std::vector<double> start_x, end_x;
  std::vector<std::vector<double>> end_pos;
  auto sample = [&](std::vector<double>* xs) {
    if (xs) xs->clear();
    for (size_t i = 0; i < rings.size(); ++i) {
      const dReal* at = dBodyGetPosition(rings[i]);
      if (at[2] < penetration_z) penetrated[i] = true;
      if (xs) xs->push_back(at[0]);
    }
  };
  for (int k = 0; k < settle; ++k) {
    step(dt);
    if ((k + 1) % per_frame == 0) sample(nullptr);
  }
  sample(&start_x);
  double wall = 0, steps_wall = 0;
  sim.plate_moving = true;
  for (int k = 0; k < vibrate;) {
    const auto frame0 = std::chrono::steady_clock::now();
    for (int i = 0; i < per_frame && k < vibrate; ++i, ++k) {
      const auto &off = offsets[k], &v = velocities[k];
      dGeomSetPosition(sim.plate, pc[0] + off[0], pc[1] + off[1], pc[2] + off[2]);
      std::copy(v.begin(), v.end(), sim.plate_v);
      const auto step0 = std::chrono::steady_clock::now();
      step(dt);
      steps_wall += seconds_since(step0);
    }
    sample(&end_x);
    wall += seconds_since(frame0);
  }
  const double half_w = in["on_plate_half_width"].as<double>(), length = in["plate_length"].as<double>();
  int on_plate = 0, n_pen = 0;
  double fwd = 0;
  for (size_t i = 0; i < rings.size(); ++i) {
    const dReal* at = dBodyGetPosition(rings[i]);
    if (at[2] > penetration_z && at[0] >= 0 && at[0] <= length && std::abs(at[1]) <= half_w) ++on_plate;
    n_pen += penetrated[i];
    fwd += end_x[i] - start_x[i];
  }
  const double n = double(rings.size()), vib_s = vibrate * dt;
  std::printf(
      "{\"engine\": \"ode\", \"variant\": \"%s\", \"n\": %d, \"physics_dt\": %g, \"steps\": %d, \"wall_s\": %.6f, "
      "\"ms_per_step\": %.6f, \"real_time_factor\": %.6f, \"forward_speed\": %.6f, \"penetrated_fraction\": %.6f, "
      "\"on_plate_end\": %d, \"_steps_wall_s\": %.6f, \"_steps_ms_per_step\": %.6f, \"_sleep\": %s}\n",
      in["variant"].as<std::string>().c_str(), int(n), dt, vibrate, wall, 1000 * wall / vibrate, vib_s / wall,
      n > 0 ? fwd / n / vib_s : 0.0, n > 0 ? n_pen / n : 0.0, on_plate, steps_wall, 1000 * steps_wall / vibrate,
      sleep ? "true" : "false");
  dJointGroupDestroy(sim.contacts);
  dSpaceDestroy(sim.dynamic);
  dSpaceDestroy(sim.kinematic);
  dSpaceDestroy(sim.statics);
  dWorldDestroy(sim.world);
  dCloseODE();
  return 0;
}
