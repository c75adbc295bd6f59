// motion_control._kinematics_core: the compiled twin of motion_control.kinematics' numeric
// core, for the control cycle and the planner. Arrays have the robots first, as in Python:
// joint values (R, N), poses (R, 4, 4), Jacobians (R, 6, N). The loops release the GIL, so the
// action servers' planning and the control cycle run on both cores.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "chain.hpp"
#include "pose.hpp"
#include "solvers.hpp"

namespace py = pybind11;
using namespace kinematics_core;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using RowPose = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

void expect(const Array& a, std::vector<py::ssize_t> shape, const char* what) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(i) == shape[i];
  if (ok) return;
  std::string want = "(";
  for (size_t i = 0; i < shape.size(); ++i)
    want += (i ? ", " : "") + (shape[i] < 0 ? std::string("R") : std::to_string(shape[i]));
  std::string got = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
  throw py::value_error(std::string(what) + ": expected an array of shape " + want + "), got " + got + ")");
}

std::vector<Pose> poses(const Array& a, const char* what) {
  expect(a, {-1, 4, 4}, what);
  std::vector<Pose> out(a.shape(0));
  for (size_t r = 0; r < out.size(); ++r) out[r] = Eigen::Map<const RowPose>(a.data(r, 0, 0));
  return out;
}

std::vector<Eigen::VectorXd> rows(const Array& a, py::ssize_t n, const char* what) {
  expect(a, {-1, n}, what);
  std::vector<Eigen::VectorXd> out(a.shape(0));
  for (size_t r = 0; r < out.size(); ++r) out[r] = Eigen::Map<const Eigen::VectorXd>(a.data(r, 0), n);
  return out;
}

Array pose_array(const std::vector<Pose>& p) {
  Array out({static_cast<py::ssize_t>(p.size()), py::ssize_t{4}, py::ssize_t{4}});
  for (size_t r = 0; r < p.size(); ++r) Eigen::Map<RowPose>(out.mutable_data(r, 0, 0)) = p[r];
  return out;
}

Array row_array(const std::vector<Eigen::VectorXd>& v, py::ssize_t n) {
  Array out({static_cast<py::ssize_t>(v.size()), n});
  for (size_t r = 0; r < v.size(); ++r) Eigen::Map<Eigen::VectorXd>(out.mutable_data(r, 0), n) = v[r];
  return out;
}

Array scalars(const std::vector<double>& v) {
  Array out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

Chain make_chain(const Array& origins, const Array& axes, const std::vector<bool>& revolute, const Array& tool) {
  expect(origins, {-1, 4, 4}, "origins");
  const py::ssize_t n = origins.shape(0);
  expect(axes, {n, 3}, "axes");
  expect(tool, {4, 4}, "tool");
  std::vector<Eigen::Vector3d> a(n);
  for (py::ssize_t i = 0; i < n; ++i) a[i] = Eigen::Map<const Eigen::Vector3d>(axes.data(i, 0));
  return Chain(poses(origins, "origins"), a, revolute, Eigen::Map<const RowPose>(tool.data(0, 0)));
}

py::tuple frames(const Chain& chain, const Array& q) {
  const auto qs = rows(q, chain.joints(), "q");
  const py::ssize_t r = qs.size(), n = chain.joints();
  Array joint_frames({r, n, py::ssize_t{4}, py::ssize_t{4}});
  std::vector<Pose> tools(r), f;
  for (py::ssize_t a = 0; a < r; ++a) {
    tools[a] = chain.frames(qs[a].data(), f);
    for (py::ssize_t i = 0; i < n; ++i) Eigen::Map<RowPose>(joint_frames.mutable_data(a, i, 0, 0)) = f[i];
  }
  return py::make_tuple(joint_frames, pose_array(tools));
}

Array jacobians(const Chain& chain, const Array& q) {
  const auto qs = rows(q, chain.joints(), "q");
  const py::ssize_t r = qs.size(), n = chain.joints();
  Array out({r, py::ssize_t{6}, n});
  std::vector<Pose> f;
  for (py::ssize_t a = 0; a < r; ++a) {
    const Pose tool = chain.frames(qs[a].data(), f);
    Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data(a, 0, 0), 6, n) =
        chain.jacobian(f, tool);
  }
  return out;
}

Array pose_errors(const Array& current, const Array& target) {
  const auto c = poses(current, "current"), t = poses(target, "target");
  if (c.size() != t.size()) throw py::value_error("current and target: not the same number of poses");
  std::vector<Eigen::VectorXd> e(c.size());
  for (size_t r = 0; r < c.size(); ++r) e[r] = pose_error(c[r], t[r]);
  return row_array(e, 6);
}

Array dls_step(const DampedLeastSquares& dls, const Array& j, const Array& dx) {
  expect(j, {-1, 6, -1}, "j");
  const py::ssize_t r = j.shape(0), n = j.shape(2);
  const auto twists = rows(dx, 6, "dx");
  if (static_cast<py::ssize_t>(twists.size()) != r) throw py::value_error("j and dx: not the same number of robots");
  std::vector<Eigen::VectorXd> out(r);
  for (py::ssize_t a = 0; a < r; ++a) {
    const Jacobian ja =
        Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(j.data(a, 0, 0), 6, n);
    out[a] = dls.step(ja, twists[a]);
  }
  return row_array(out, n);
}

py::tuple tracked(const Chain& chain, const Array& q0, const Array& target, const DampedLeastSquares& dls,
                  int iterations, double converge_tol, const Array& max_dq) {
  const py::ssize_t n = chain.joints();
  const auto q = rows(q0, n, "q0");
  const auto t = poses(target, "target");
  if (q.size() != t.size()) throw py::value_error("q0 and target: not the same number of robots");
  expect(max_dq, {n}, "max_dq");
  const Eigen::VectorXd limit = Eigen::Map<const Eigen::VectorXd>(max_dq.data(0), n);
  std::vector<Tracked> result;
  {
    py::gil_scoped_release free;
    result = track(chain, q, t, dls, iterations, converge_tol, limit);
  }
  std::vector<Eigen::VectorXd> qs;
  std::vector<Pose> tools;
  std::vector<double> ep, er;
  for (const auto& a : result) {
    qs.push_back(a.q);
    tools.push_back(a.tool);
    ep.push_back(a.position_error);
    er.push_back(a.angle_error);
  }
  return py::make_tuple(row_array(qs, n), pose_array(tools), scalars(ep), scalars(er));
}

py::tuple solved(const Chain& chain, const Array& target, const Array& q0, const DampedLeastSquares& dls,
                 double tol_pos, double tol_rot, int iterations, double max_step) {
  const py::ssize_t n = chain.joints();
  const auto t = poses(target, "target");
  auto q = rows(q0, n, "q0");
  if (q.size() != t.size()) throw py::value_error("target and q0: not the same number of robots");
  std::vector<Solution> s(q.size());
  {
    py::gil_scoped_release free;
    for (size_t a = 0; a < q.size(); ++a)
      s[a] = solve_ik(chain, t[a], q[a], dls, tol_pos, tol_rot, iterations, max_step);
  }
  std::vector<double> ep, er;
  py::array_t<bool> converged(static_cast<py::ssize_t>(s.size()));
  for (size_t a = 0; a < s.size(); ++a) {
    q[a] = s[a].q;
    converged.mutable_data()[a] = s[a].converged;
    ep.push_back(s[a].position_error);
    er.push_back(s[a].angle_error);
  }
  return py::make_tuple(row_array(q, n), converged, scalars(ep), scalars(er));
}

Array line_poses(const Array& p0, const Array& p1, const Array& q0, const Array& q1, const Array& u) {
  const auto a = rows(p0, 3, "p0"), b = rows(p1, 3, "p1"), qa = rows(q0, 4, "q0"), qb = rows(q1, 4, "q1");
  expect(u, {static_cast<py::ssize_t>(a.size())}, "u");
  if (b.size() != a.size() || qa.size() != a.size() || qb.size() != a.size())
    throw py::value_error("p0, p1, q0, q1 and u: not the same number of moves");
  std::vector<Pose> out(a.size());
  for (size_t r = 0; r < a.size(); ++r) out[r] = line_pose(a[r], b[r], qa[r], qb[r], u.data()[r]);
  return pose_array(out);
}

}  // namespace

PYBIND11_MODULE(_kinematics_core, m) {
  m.doc() = "The compiled twin of motion_control.kinematics' numeric core (same arithmetic, same results).";
  py::class_<Chain>(m, "Chain")
      .def(py::init(&make_chain), py::arg("origins"), py::arg("axes"), py::arg("revolute"), py::arg("tool"))
      .def_property_readonly("n", &Chain::joints)
      .def("frames", &frames, py::arg("q"))
      .def("jacobian", &jacobians, py::arg("q"))
      .def("track", &tracked, py::arg("q0"), py::arg("target"), py::arg("dls"), py::arg("iterations"),
           py::arg("converge_tol"), py::arg("max_dq"))
      .def("solve_ik", &solved, py::arg("target"), py::arg("q0"), py::arg("dls"), py::arg("tol_pos"),
           py::arg("tol_rot"), py::arg("iterations"), py::arg("max_step"));
  py::class_<DampedLeastSquares>(m, "DampedLeastSquares")
      .def(py::init([](double w0, double lambda_max, py::object error_ref) {
             return DampedLeastSquares{w0, lambda_max, error_ref.is_none() ? 0.0 : error_ref.cast<double>()};
           }),
           py::arg("w0"), py::arg("lambda_max"), py::arg("error_ref"))
      .def("step", &dls_step, py::arg("j"), py::arg("dx"));
  m.def("pose_error", &pose_errors, py::arg("current"), py::arg("target"));
  m.def("line_poses", &line_poses, py::arg("p0"), py::arg("p1"), py::arg("q0"), py::arg("q1"), py::arg("u"));
  py::register_exception<std::domain_error>(m, "NotPositiveDefinite", PyExc_ArithmeticError);
}
