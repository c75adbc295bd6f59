#include "core_module.hpp"

#include <pybind11/embed.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>

#include "emulator/python_host.hpp"
#include "emulator/scene.hpp"
#include "emulator/workpieces.hpp"
#include "emulator/world.hpp"

namespace py = pybind11;

namespace emu {
namespace {

using PyPose = std::pair<std::array<double, 3>, std::array<double, 4>>;  // xyz, quat xyzw

PyPose to_py(const Pose& p) { return {{p.p.x(), p.p.y(), p.p.z()}, {p.q.x(), p.q.y(), p.q.z(), p.q.w()}}; }

Vec3 vec3_of(const py::handle& h, const char* what) {
  auto v = h.cast<std::vector<double>>();
  if (v.size() != 3) throw py::value_error(std::string(what) + ": expected 3 numbers");
  Vec3 r(v[0], v[1], v[2]);
  if (!r.allFinite()) throw py::value_error(std::string(what) + ": must be finite");
  return r;
}

Quat quat_of(const py::handle& h) {
  auto v = h.cast<std::vector<double>>();
  if (v.size() != 4) throw py::value_error("quat: expected [x, y, z, w]");
  Quat q(v[3], v[0], v[1], v[2]);
  if (!q.coeffs().allFinite() || q.norm() < 1e-9) throw py::value_error("quat: must be finite and non-zero");
  return q.normalized();
}

// The world by entity names: names are what devices and scenes talk in.
struct PyWorld {
  World* w;
  std::string owner;  // device name, for messages

  EntityId need(const std::string& name) const {
    EntityId id = w->id_of(name);
    if (!id) throw py::key_error("no entity '" + name + "'");
    return id;
  }
};

py::object hit_to_py(const World& w, const std::optional<RayHit>& h) {
  if (!h) return py::none();
  const Entity* e = w.get(h->entity);
  py::dict d;
  d["entity"] = e ? e->name() : "";
  d["distance"] = h->distance;
  d["point"] = py::make_tuple(h->point.x(), h->point.y(), h->point.z());
  d["normal"] = py::make_tuple(h->normal.x(), h->normal.y(), h->normal.z());
  return d;
}

struct PyDevice {
  DeviceContext* ctx;
};

struct PyWorkpieces {
  WorkpieceManager* m;
  World* w;
  std::string owner;
  const WorkpieceManager::Workpiece& need(std::uint32_t id) const {
    const auto* p = m->get(id);
    if (!p) throw py::key_error("no workpiece " + std::to_string(id));
    return *p;
  }
  std::string name_of(EntityId e) const {
    const Entity* ent = e ? w->get(e) : nullptr;
    return ent ? ent->name() : "";
  }
};

}  // namespace

py::object make_device_handle(DeviceContext& ctx) { return py::cast(PyDevice{&ctx}); }

}  // namespace emu

using namespace emu;

PYBIND11_EMBEDDED_MODULE(_emulator_core, m) {
  m.doc() = "The emulator's world and device contexts, for Python devices (see the emulator package).";
  m.def("note_queued", &PythonHost::note_queued, "A ROS callback was queued for the sim thread (emulator.ros).");

  py::class_<StepInfo>(m, "StepInfo")
      .def_readonly("sim_time", &StepInfo::sim_time)
      .def_readonly("dt", &StepInfo::dt)
      .def_readonly("frame", &StepInfo::frame)
      .def_readonly("run_time", &StepInfo::run_time)
      .def("__repr__", [](const StepInfo& i) {
        return "StepInfo(sim_time=" + std::to_string(i.sim_time) + ", dt=" + std::to_string(i.dt) +
               ", frame=" + std::to_string(i.frame) + ", run_time=" + std::to_string(i.run_time) + ")";
      });

  py::class_<ContactEvent>(m, "ContactEvent")
      .def_property_readonly("begin", [](const ContactEvent& e) { return e.kind == ContactEvent::Kind::Begin; })
      .def_readonly("entity", &ContactEvent::entity_name)
      .def_readonly("other", &ContactEvent::other_name);

  py::class_<PyWorld>(m, "World")
      .def(
          "entities",
          [](const PyWorld& pw) {
            std::vector<std::string> names;
            pw.w->for_each([&](const Entity& e) { names.push_back(e.name()); });
            return names;
          },
          "Names of every entity, in creation order.")
      .def("exists", [](const PyWorld& pw, const std::string& n) { return pw.w->id_of(n) != kNoEntity; })
      .def(
          "pose", [](const PyWorld& pw, const std::string& n) { return to_py(pw.w->world_pose(pw.need(n))); },
          "World pose ((x, y, z), (qx, qy, qz, qw)).")
      .def("local_pose", [](const PyWorld& pw, const std::string& n) { return to_py(pw.w->get(pw.need(n))->local); })
      .def(
          "set_pose",
          [](PyWorld& pw, const std::string& n, py::handle xyz, py::object quat, bool world) {
            EntityId id = pw.need(n);
            Pose p(vec3_of(xyz, "xyz"), quat.is_none() ? Quat::Identity() : quat_of(quat));
            try {
              if (world)
                pw.w->set_world_pose(id, p);
              else
                pw.w->set_local_pose(id, p);
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("name"), py::arg("xyz"), py::arg("quat") = py::none(), py::arg("world") = true)
      .def("set_velocity",
           [](PyWorld& pw, const std::string& n, py::handle lin, py::handle ang) {
             try {
               pw.w->set_velocity(pw.need(n), vec3_of(lin, "linear"), vec3_of(ang, "angular"));
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           })
      .def("velocity",
           [](const PyWorld& pw, const std::string& n) {
             EntityId id = pw.need(n);
             Vec3 l = pw.w->linear_velocity(id), a = pw.w->angular_velocity(id);
             return py::make_tuple(py::make_tuple(l.x(), l.y(), l.z()), py::make_tuple(a.x(), a.y(), a.z()));
           })
      .def("info",
           [](const PyWorld& pw, const std::string& n) {
             const Entity* e = pw.w->get(pw.need(n));
             py::dict d;
             d["name"] = e->name();
             d["body"] = body_type_name(e->spec.body);
             d["parent"] = e->parent ? pw.w->get(e->parent)->name() : "";
             d["sensor"] = e->spec.sensor;
             d["tags"] = e->spec.tags;
             d["shapes"] = e->spec.shapes.size();
             d["awake"] = pw.w->is_awake(e->id);
             return d;
           })
      .def(
          "spawn",
          [](PyWorld& pw, const std::string& yaml_text) {
            // One spec language for scenes and spawns: the entity entry of a scene file.
            SourceLoc where{"<spawn by device '" + pw.owner + "'>", 0};
            try {
              EntitySpec spec = parse_entity(YAML::Load(yaml_text), where, ".");
              pw.w->add(spec);
              return spec.name;
            } catch (const std::exception& e) {
              throw py::value_error(e.what());
            }
          },
          "Create an entity from a scene-style entry (YAML text); returns its name.")
      .def("remove", [](PyWorld& pw, const std::string& n) { pw.w->remove(pw.need(n)); })
      .def(
          "deepest_overlap",
          [](const PyWorld& pw, const std::string& n) -> py::object {
            const World::Overlap o = pw.w->deepest_overlap(pw.need(n));
            if (o.other == kNoEntity) return py::none();
            return py::make_tuple(o.depth, pw.w->get(o.other)->name());
          },
          "(depth in m, other entity) of the deepest overlap of its shapes now, or None.")
      .def(
          "overlaps",
          [](const PyWorld& pw, const std::string& n) {
            std::vector<std::string> names;
            for (EntityId id : pw.w->overlaps(pw.need(n)))
              if (const Entity* e = pw.w->get(id)) names.push_back(e->name());
            return names;
          },
          "Entities touching or inside this one (a sensor, or an entity with contact events).")
      .def(
          "raycast",
          [](const PyWorld& pw, py::handle o, py::handle d, double max_distance, py::object ignore) {
            EntityId ig = ignore.is_none() ? kNoEntity : pw.need(ignore.cast<std::string>());
            return hit_to_py(*pw.w, pw.w->raycast(vec3_of(o, "origin"), vec3_of(d, "direction"), max_distance, ig));
          },
          py::arg("origin"), py::arg("direction"), py::arg("max_distance") = 1000.0, py::arg("ignore") = py::none(),
          "First hit as {entity, distance, point, normal}, or None.")
      .def(
          "raycast_batch",
          [](const PyWorld& pw, py::array_t<double> origins, py::array_t<double> dirs, double max_distance) {
            auto o = origins.unchecked<2>();
            auto d = dirs.unchecked<2>();
            if (o.shape(1) != 3 || d.shape(1) != 3 || o.shape(0) != d.shape(0))
              throw py::value_error("raycast_batch: origins and directions must both be N x 3");
            std::vector<Vec3> vo(o.shape(0)), vd(o.shape(0));
            for (py::ssize_t i = 0; i < o.shape(0); ++i) {
              vo[i] = Vec3(o(i, 0), o(i, 1), o(i, 2));
              vd[i] = Vec3(d(i, 0), d(i, 1), d(i, 2));
            }
            auto hits = pw.w->raycast_batch(vo, vd, max_distance);
            py::array_t<double> dist(hits.size());
            auto dm = dist.mutable_unchecked<1>();
            py::list names;
            for (size_t i = 0; i < hits.size(); ++i) {
              dm(i) = hits[i] ? hits[i]->distance : INFINITY;
              const Entity* e = hits[i] ? pw.w->get(hits[i]->entity) : nullptr;
              if (e)
                names.append(e->name());
              else
                names.append(py::none());
            }
            return py::make_tuple(names, dist);
          },
          py::arg("origins"), py::arg("directions"), py::arg("max_distance") = 1000.0,
          "Many rays at once: (names or None per ray, distances with inf for a miss).")
      .def("region",
           [](const PyWorld& pw, const std::string& n) -> py::object {
             const Region* r = pw.w->region(n);
             if (!r) return py::none();
             py::dict d;
             d["name"] = r->name;
             d["pose"] = to_py(r->pose);
             d["size"] = py::make_tuple(r->size.x(), r->size.y(), r->size.z());
             d["tags"] = r->tags;
             return d;
           })
      .def("regions", [](const PyWorld& pw) {
        std::vector<std::string> v;
        for (const auto& r : pw.w->regions()) v.push_back(r.name);
        return v;
      });

  py::class_<PyWorkpieces>(m, "Workpieces")
      .def("types", [](const PyWorkpieces& p) { return p.m->type_names(); })
      .def(
          "type_radius",
          [](const PyWorkpieces& p, const std::string& type) {
            const WorkpieceType* t = p.m->type(type);
            if (!t) throw py::value_error("no workpiece type '" + type + "'");
            return t->body_radius();
          },
          "Radius of a sphere about the workpiece's origin that holds its body.")
      .def(
          "create",
          [](PyWorkpieces& p, const std::string& type, py::handle xyz, py::object quat) {
            Pose pose(vec3_of(xyz, "xyz"), quat.is_none() ? Quat::Identity() : quat_of(quat));
            try {
              return p.m->create(type, pose, p.owner);
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("type"), py::arg("xyz"), py::arg("quat") = py::none(),
          "A new workpiece of `type` at the pose (world): the paper's steps 2 to 11. Returns its id.")
      .def(
          "destroy",
          [](PyWorkpieces& p, std::uint32_t id, const std::string& reason) {
            p.need(id);
            p.m->destroy(id, reason);
          },
          py::arg("id"), py::arg("reason") = "")
      .def("info",
           [](const PyWorkpieces& p, std::uint32_t id) {
             const auto& w = p.need(id);
             py::dict d;
             d["id"] = w.id;
             d["type"] = w.type;
             d["state"] = workpiece_state_name(w.state);
             d["entity"] = p.name_of(w.skin);
             d["body"] = p.name_of(w.body);
             d["support"] =
                 w.state == WorkpieceManager::State::Frozen ? (w.support ? p.name_of(w.support) : "world") : "";
             return d;
           })
      .def(
          "ids",
          [](const PyWorkpieces& p, const std::string& type) {
            std::vector<std::uint32_t> v;
            for (auto id : p.m->ids())
              if (type.empty() || p.m->get(id)->type == type) v.push_back(id);
            return v;
          },
          py::arg("type") = "")
      .def(
          "of_entity", [](const PyWorkpieces& p, const std::string& name) { return p.m->of_entity(p.w->id_of(name)); },
          "The workpiece whose skin or body this entity is, or 0.")
      .def("freeze",
           [](PyWorkpieces& p, std::uint32_t id, const std::string& onto) {
             p.need(id);
             EntityId e = onto.empty() || onto == "world" ? kNoEntity : p.w->id_of(onto);
             if (!onto.empty() && onto != "world" && !e) throw py::key_error("no entity '" + onto + "'");
             p.m->freeze(id, e);
           })
      .def("sample_points",
           [](const PyWorkpieces& p, std::uint32_t id) {
             // Points on the workpiece, in the world: each body shape's centre and points towards its
             // extremes (80 % out), for visibility tests.
             const auto& w = p.need(id);
             const Pose wp = p.w->world_pose(w.skin);
             std::vector<std::array<double, 3>> pts;
             auto add = [&](const Vec3& v) { pts.push_back({v.x(), v.y(), v.z()}); };
             for (const Shape& s : p.m->type(w.type)->body) {
               const Pose sp = wp * s.offset;
               add(sp.p);
               if (s.kind == Shape::Kind::Box) {
                 for (int k = 0; k < 8; ++k)
                   add(sp * Vec3((k & 1 ? 0.4 : -0.4) * s.size.x(), (k & 2 ? 0.4 : -0.4) * s.size.y(),
                                 (k & 4 ? 0.4 : -0.4) * s.size.z()));
               } else if (s.kind == Shape::Kind::Capsule || s.kind == Shape::Kind::Cylinder) {
                 add(sp * Vec3(0, 0, 0.4 * s.length));
                 add(sp * Vec3(0, 0, -0.4 * s.length));
               }
             }
             return pts;
           })
      .def("unfreeze", [](PyWorkpieces& p, std::uint32_t id) {
        p.need(id);
        p.m->unfreeze(id);
      });

  py::class_<PyDevice>(m, "DeviceHandle")
      .def_property_readonly("name", [](const PyDevice& d) { return d.ctx->name(); })
      .def_property_readonly("pose", [](const PyDevice& d) { return to_py(d.ctx->pose()); })
      .def_property_readonly("parent", [](const PyDevice& d) { return d.ctx->parent(); })
      .def_property_readonly("where", [](const PyDevice& d) { return d.ctx->where().str(); })
      .def_property_readonly("seed", [](const PyDevice& d) { return d.ctx->rng()(); })
      .def_property_readonly("world",
                             [](const PyDevice& d) {
                               return PyWorld{&d.ctx->world(), d.ctx->name()};
                             })
      .def_property_readonly("workpieces",
                             [](const PyDevice& d) {
                               return PyWorkpieces{&d.ctx->workpieces(), &d.ctx->world(), d.ctx->name()};
                             })
      .def("event",
           [](const PyDevice& d, const std::string& what, const std::string& fields_json) {
             // Routed through the core's log so Python and C++ events interleave in frame order.
             d.ctx->event_json(what, fields_json);
           })
      .def(
          "check_param",
          [](const PyDevice& d, const std::string& key, py::handle value) {
            // the declared range of the scene's parameter, applied to a request's value
            if (py::isinstance<py::str>(value)) return d.ctx->params().check(key, value.cast<std::string>());
            if (py::isinstance<py::bool_>(value)) return std::string();
            return d.ctx->params().check(key, value.cast<double>());
          },
          "'' when value is within the declared range of parameter key, else why not.")
      .def("listen_contacts", [](const PyDevice& d, const std::string& entity) {
        EntityId id = d.ctx->world().id_of(entity);
        if (!id) throw py::key_error("no entity '" + entity + "'");
        d.ctx->listen_contacts(id);
      });
}
