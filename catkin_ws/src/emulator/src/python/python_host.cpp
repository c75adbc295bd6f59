#include "emulator/python_host.hpp"

#include <pybind11/embed.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <sstream>

#include "core_module.hpp"
#include "emulator/plugin_loader.hpp"

namespace py = pybind11;

namespace emu {
namespace {

ParamType param_type_from(const std::string& s) {
  for (ParamType t : {ParamType::Bool, ParamType::Int, ParamType::Double, ParamType::String, ParamType::Vec3,
                      ParamType::DoubleList, ParamType::StringList, ParamType::Yaml})
    if (s == param_type_name(t)) return t;
  throw ConfigError("unknown parameter type '" + s + "'");
}

// Parameter records of emulator._host.discover as the core's declarations.
std::vector<ParamSpec> param_specs(const py::list& records) {
  std::vector<ParamSpec> out;
  for (auto p : records) {
    auto pt = p.cast<py::tuple>();
    ParamSpec spec{pt[0].cast<std::string>(), param_type_from(pt[1].cast<std::string>()), pt[2].cast<std::string>(),
                   pt[3].cast<std::string>()};
    spec.min = pt[4].cast<double>();
    spec.max = pt[5].cast<double>();
    spec.positive = pt[6].cast<bool>();
    spec.choices = pt[7].cast<std::vector<std::string>>();
    out.push_back(std::move(spec));
  }
  return out;
}

// An IO point record of emulator._host.discover: (name, type, direction, doc, min, max).
IoPointSpec io_point_spec(const py::tuple& r) {
  IoPointSpec s{r[0].cast<std::string>(), IoType::Bool, IoDirection::In, r[3].cast<std::string>()};
  const std::string type = r[1].cast<std::string>(), direction = r[2].cast<std::string>();
  for (IoType t : {IoType::Bool, IoType::Int, IoType::Float})
    if (type == io_type_name(t)) s.type = t;
  for (IoDirection d : {IoDirection::In, IoDirection::Out, IoDirection::InOut})
    if (direction == io_direction_name(d)) s.direction = d;
  s.min = r[4].cast<double>();
  s.max = r[5].cast<double>();
  return s;
}

py::object to_python(const ParamValue& v) {
  struct Visit {
    py::object operator()(bool b) const { return py::bool_(b); }
    py::object operator()(long i) const { return py::int_(i); }
    py::object operator()(double d) const { return py::float_(d); }
    py::object operator()(const std::string& s) const { return py::str(s); }
    py::object operator()(const Vec3& x) const { return py::make_tuple(x.x(), x.y(), x.z()); }
    py::object operator()(const std::vector<double>& l) const { return py::cast(l); }
    py::object operator()(const std::vector<std::string>& l) const { return py::cast(l); }
    py::object operator()(const YAML::Node& n) const {
      YAML::Emitter out;
      out << n;
      return py::module_::import("yaml").attr("safe_load")(std::string(out.c_str()));
    }
  };
  return std::visit(Visit{}, v);
}

std::string python_error(py::error_already_set& e) {
  // The last line of the traceback says what; the whole of it goes to stderr.
  std::string full = e.what();
  std::fprintf(stderr, "%s\n", full.c_str());
  return full;
}

// A Python device as seen by the core: forwards the hooks the Python class defines.
class PythonDevice final : public Device {
 public:
  PythonDevice(PythonHost& host, std::string type) : host_(host), type_(std::move(type)) {}
  ~PythonDevice() override {
    py::gil_scoped_acquire gil;
    slot_ = py::object();
  }

  void configure(DeviceContext& ctx) override {
    py::gil_scoped_acquire gil;
    ctx_ = &ctx;
    py::dict params;
    for (const auto& [k, v] : ctx.params().all()) params[py::str(k)] = to_python(v);
    auto hostmod = py::module_::import("emulator._host");
    try {
      py::tuple r = hostmod.attr("create")(type_, make_device_handle(ctx), params, host_.ros_enabled());
      slot_ = r[0];
      for (auto h : r[1].cast<std::vector<std::string>>()) hooks_.push_back(h);
      host_.track(ctx.name(), &ctx);
      hostmod.attr("configure")(slot_);
    } catch (py::error_already_set& e) {
      throw std::runtime_error(python_error(e));
    }
  }
  void pre_step(const StepInfo& i) override { call("pre_step", i); }
  void post_step(const StepInfo& i) override { call("post_step", i); }
  void on_contact(const ContactEvent& e) override { call("on_contact", e); }
  void reset() override { host_call("reset"); }
  void set_fault(const std::string& fault, bool active, const Params& params) override {
    py::gil_scoped_acquire gil;
    py::dict d;
    for (const auto& [k, v] : params.all()) d[py::str(k)] = to_python(v);
    host_call("set_fault", fault, active, d);
  }
  void shutdown() override {
    if (has("shutdown")) call("shutdown");
  }
  double read_io(const std::string& point) const override {
    py::gil_scoped_acquire gil;
    return const_cast<PythonDevice*>(this)->host_result<double>("read_io", point);
  }
  std::string write_io(const std::string& point, double value) override {
    py::gil_scoped_acquire gil;
    return host_result<std::string>("write_io", point, value);
  }
  void diagnostics(DiagnosticValues& out) const override {
    if (!has("diagnostics")) return;
    py::gil_scoped_acquire gil;
    try {
      py::dict d = slot_.attr("obj").attr("diagnostics")();
      for (auto kv : d) out.emplace_back(py::str(kv.first), py::str(kv.second));
    } catch (py::error_already_set& e) {
      out.emplace_back("diagnostics_error", e.what());
    }
  }

 private:
  bool has(const char* hook) const {
    for (const auto& h : hooks_)
      if (h == hook) return true;
    return false;
  }
  // A function of emulator._host given the device's slot first (hooks with host bookkeeping).
  template <typename... A>
  void host_call(const char* fn, const A&... args) {
    py::gil_scoped_acquire gil;
    try {
      py::module_::import("emulator._host").attr(fn)(slot_, args...);
    } catch (py::error_already_set& e) {
      std::string msg = python_error(e);
      py::module_::import("emulator._host").attr("mark_faulted")(slot_, msg);
      throw std::runtime_error(msg.substr(0, msg.find('\n')));
    }
  }
  template <typename R, typename... A>
  R host_result(const char* fn, const A&... args) {
    try {
      return py::module_::import("emulator._host").attr(fn)(slot_, args...).template cast<R>();
    } catch (py::error_already_set& e) {
      std::string msg = python_error(e);
      py::module_::import("emulator._host").attr("mark_faulted")(slot_, msg);
      throw std::runtime_error(msg.substr(0, msg.find('\n')));
    }
  }
  template <typename... A>
  void call(const char* hook, const A&... args) {
    if (!has(hook)) return;
    py::gil_scoped_acquire gil;
    try {
      slot_.attr("obj").attr(hook)(args...);
    } catch (py::error_already_set& e) {
      std::string msg = python_error(e);
      py::module_::import("emulator._host").attr("mark_faulted")(slot_, msg);
      // The core records the fault: first line of the Python message is enough for the log.
      std::string first = msg.substr(0, msg.find('\n'));
      throw std::runtime_error(first);
    }
  }

  PythonHost& host_;
  std::string type_;
  DeviceContext* ctx_ = nullptr;
  py::object slot_;
  std::vector<std::string> hooks_;
};

}  // namespace

PythonHost& PythonHost::instance() {
  static PythonHost host;
  return host;
}

std::vector<std::string> PythonHost::device_dirs(const std::vector<std::string>& extra) {
  std::vector<std::string> dirs = extra;
  for (const auto& d : path_list("EMULATOR_PYTHON_PATH")) dirs.push_back(d);
  for (const auto& d : workspace_dirs("share/emulator_python_devices")) dirs.push_back(d);
  dirs.push_back(EMULATOR_PYTHON_DIRS);
  return dirs;
}

void PythonHost::start() {
  if (started_) return;
  PyConfig config;
  PyConfig_InitPythonConfig(&config);
  config.install_signal_handlers = 0;  // SIGINT and SIGTERM belong to the emulator
  config.parse_argv = 0;
  PyConfig_SetBytesString(&config, &config.program_name, PYTHON_PROGRAM);
  py::initialize_interpreter(&config, 0, nullptr, false);
  {
    auto sys = py::module_::import("sys");
    py::list path = sys.attr("path");
    // the `emulator` package of the sourced workspace (PYTHONPATH: devel or install) comes
    // first; the source tree's is the fallback (tests run without a sourced workspace)
    path.append(EMULATOR_PYTHON_PACKAGE_DIR);
    path.append(EMULATOR_DEVEL_PYTHON_DIR);  // generated messages (emulator_msgs)
    py::module_::import("_emulator_core");   // registers the World and DeviceHandle types
    py::module_::import("emulator._host");
  }
  saved_thread_ = PyEval_SaveThread();
  started_ = true;
}

void PythonHost::register_types(DeviceRegistry& registry, const std::vector<std::string>& dirs) {
  start();
  py::gil_scoped_acquire gil;
  py::tuple r = py::module_::import("emulator._host").attr("discover")(dirs);
  for (auto f : r[1].cast<py::list>()) {
    auto t = f.cast<py::tuple>();
    registry.add_failure(t[0].cast<std::string>(), t[1].cast<std::string>());
  }
  for (auto item : r[0].cast<py::list>()) {
    auto t = item.cast<py::tuple>();
    DeviceType type;
    type.name = t[0].cast<std::string>();
    type.doc = t[1].cast<std::string>();
    try {
      type.params = param_specs(t[2].cast<py::list>());
      for (auto f : t[5].cast<py::list>()) {
        auto ft = f.cast<py::tuple>();
        type.faults.push_back(
            {ft[0].cast<std::string>(), ft[1].cast<std::string>(), param_specs(ft[2].cast<py::list>())});
      }
      for (auto p : t[6].cast<py::list>()) type.io_points.push_back(io_point_spec(p.cast<py::tuple>()));
    } catch (const ConfigError& e) {
      registry.add_failure(t[4].cast<std::string>(), e.what());
    }
    type.priority = t[3].cast<int>();
    type.origin = t[4].cast<std::string>();
    const std::string tn = type.name;
    type.create = [this, tn] { return std::make_unique<PythonDevice>(*this, tn); };
    try {
      registry.add(std::move(type));
    } catch (const ConfigError& e) {
      registry.add_failure(t[4].cast<std::string>(), e.what());
    }
  }
}

void PythonHost::enable_ros(const std::string& node_name) {
  start();
  py::gil_scoped_acquire gil;
  py::module_::import("emulator._host").attr("init_ros")(node_name);
  ros_enabled_ = true;
}

std::atomic<bool> PythonHost::queued_{true};  // the first look delivers whatever came before

void PythonHost::deliver() {
  if (!ros_enabled_ || contexts_.empty()) return;
  // cleared before the queue is drained: a call queued meanwhile is either drained now or noted
  if (!queued_.exchange(false, std::memory_order_acq_rel)) return;
  py::gil_scoped_acquire gil;
  auto host = py::module_::import("emulator._host");
  host.attr("deliver")();
  for (auto f : host.attr("take_faults")().cast<py::list>()) {
    auto t = f.cast<py::tuple>();
    const std::string name = t[0].cast<std::string>();
    for (auto& [n, ctx] : contexts_)
      if (n == name) ctx->fault("ros_callback", t[1].cast<std::string>());
  }
}

void PythonHost::shutdown() {
  if (!started_) return;
  py::gil_scoped_acquire gil;
  try {
    py::module_::import("emulator._host").attr("shutdown")();
  } catch (py::error_already_set& e) {
    std::fprintf(stderr, "[emulator] python shutdown: %s\n", e.what());
  }
  contexts_.clear();
  // The interpreter is not finalized: rospy's threads may still hold it, and the process ends.
}

}  // namespace emu
