// motion_control._link_core: the compiled twin of motion_control.robot_links.UdpLinks (the
// Python reference, one socket per robot), with the same methods, so the controller runs on
// either and the tests hold the two to the same states, lags and counters.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "robot_links.hpp"

namespace py = pybind11;
using link_core::RobotLinks;

namespace {

using Targets = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<link_core::RobotAddress> addresses(const std::vector<std::tuple<std::string, int, int>>& given,
                                               const std::vector<std::string>& names) {
  if (!names.empty() && names.size() != given.size()) throw py::value_error("names: one per robot, or none");
  std::vector<link_core::RobotAddress> out;
  for (const auto& [host, port, joints] : given)
    out.push_back({names.empty() ? std::string() : names[out.size()], host, port, joints});
  return out;
}

py::list send_commands(RobotLinks& links, const std::vector<int>& robots, const std::vector<Targets>& targets) {
  if (robots.size() != targets.size())
    throw py::value_error("send: " + std::to_string(robots.size()) + " robots but " + std::to_string(targets.size()) +
                          " target rows");
  std::vector<const double*> rows;
  for (size_t k = 0; k < robots.size(); ++k) {
    if (robots[k] < 0 || robots[k] >= links.size())
      throw py::index_error("send: no robot " + std::to_string(robots[k]) + " of " + std::to_string(links.size()));
    if (targets[k].ndim() != 1 || targets[k].shape(0) != links.joints(robots[k]))
      throw py::value_error("send: " + std::to_string(targets[k].size()) + " targets for robot " +
                            std::to_string(robots[k]) + ", which has " + std::to_string(links.joints(robots[k])) +
                            " joints");
    rows.push_back(targets[k].data());
  }
  std::vector<std::uint32_t> seqs;
  {
    py::gil_scoped_release free;
    seqs = links.send(robots, rows);
  }
  py::list out;
  for (auto s : seqs) out.append(s);
  return out;
}

int checked(const RobotLinks& links, int robot) {
  if (robot < 0 || robot >= links.size())
    throw py::index_error("no robot " + std::to_string(robot) + " of " + std::to_string(links.size()));
  return robot;
}

py::object state(const RobotLinks& links, int robot) {
  const auto* s = links.state(checked(links, robot));
  if (!s) return py::none();
  // never destroyed: a static py::object would be released after the interpreter has gone
  static const auto* make = new py::object(py::module_::import("motion_control.udp_robot").attr("RobotState"));
  py::list q, dq;
  for (int j = 0; j < s->joints; ++j) q.append(s->position[j]), dq.append(s->velocity[j]);
  return (*make)(s->seq, s->applied_seq, std::uint32_t(s->mode), s->flags, s->sim_time, q, dq, s->dropped,
                 s->clamped_frames);
}

}  // namespace

PYBIND11_MODULE(_link_core, m) {
  m.doc() = "The motion controller's UDP links to all its robots through one socket (see robot_links.hpp).";
  py::class_<RobotLinks>(m, "RobotLinks")
      .def(py::init(
               [](const std::vector<std::tuple<std::string, int, int>>& robots, bool timed,
                  const std::vector<std::string>& names) { return new RobotLinks(addresses(robots, names), timed); }),
           py::arg("robots"), py::arg("timed") = false, py::arg("names") = std::vector<std::string>(),
           "robots: [(host, port, joints)], one per arm; timed: keep every answered command's timing; "
           "names: the arms' names, for errors")
      .def("__len__", &RobotLinks::size)
      .def("fds", [](const RobotLinks& l) { return l.fd() >= 0 ? std::vector<int>{l.fd()} : std::vector<int>{}; })
      .def("send", &send_commands, py::arg("robots"), py::arg("targets"))
      .def(
          "receive",
          [](RobotLinks& l, py::object) {
            py::gil_scoped_release free;
            return l.receive();
          },
          py::arg("fd") = py::none())
      .def("take",
           [](RobotLinks& l) {
             std::vector<link_core::Answer> got;
             {
               py::gil_scoped_release free;
               got = l.take();
             }
             py::list out;
             for (const auto& a : got)
               out.append(py::make_tuple(a.robot, std::uint32_t(a.mode), a.clamped,
                                         a.lag ? py::object(py::float_(*a.lag)) : py::object(py::none()), a.lag_joint));
             return out;
           })
      .def("state", &state, py::arg("robot"))
      .def(
          "seq", [](const RobotLinks& l, int robot) { return l.seq(checked(l, robot)); }, py::arg("robot"))
      .def("answered",
           [](const RobotLinks& l) -> py::object {
             const auto a = l.answered();
             return a ? py::object(py::bool_(*a)) : py::object(py::none());
           })
      .def(
          "counters",
          [](const RobotLinks& l, int robot) {
            const auto& c = l.counters(checked(l, robot));
            py::dict d;
            d["sent"] = c.sent, d["received"] = c.received, d["bad"] = c.bad, d["stale"] = c.stale;
            d["send_errors"] = c.send_errors;
            return d;
          },
          py::arg("robot"))
      .def_property_readonly("strangers", &RobotLinks::strangers)
      .def_property_readonly("kernel_drops", &RobotLinks::kernel_drops)
      .def("take_timings",
           [](RobotLinks& l) {
             py::list out;
             for (const auto& t : l.take_timings()) out.append(py::make_tuple(t.robot, t.seconds, t.sim_advance));
             return out;
           })
      .def("close", &RobotLinks::close);
}
