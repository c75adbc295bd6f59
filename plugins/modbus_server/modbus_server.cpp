// modbus_server: the scene's IO points served to a PLC over Modbus TCP (see README.md).
//
// The server thread answers from an image of the points; this device, on the sim thread, is
// the only one that touches the devices: at the start of every frame (priority -1000, before
// any other device) it applies what clients wrote since, through the points' ports (checked as
// any command, refused ones an event bad_command of their device), then refreshes the image.
#include <chrono>
#include <memory>

#include "emulator/device.hpp"
#include "point_map.hpp"
#include "tcp_server.hpp"

namespace modbus_server {
namespace {

using emu::DeviceContext;
using emu::StepInfo;

class ModbusServer final : public emu::Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const emu::Params& p = ctx.params();
    std::vector<MappedPoint> map = parse_points(p.get_yaml("points"), p.where("points"), ctx.name());
    std::vector<const emu::IoPointSpec*> specs;
    for (std::size_t i = 0; i < map.size(); ++i) {
      MappedPoint& m = map[i];
      const std::string what = m.where.str() + ": device '" + ctx.name() + "': points[" + std::to_string(i) + "]: ";
      std::string why;
      emu::IoPort* port = ctx.io_port(m.device, m.point, why);
      if (!port) throw emu::ConfigError(what + why);
      if (const std::string misfit = fits(port->spec(), m.table); !misfit.empty())
        throw emu::ConfigError(what + m.device + "/" + m.point + ": " + misfit);
      if (m.scale == 0) m.scale = port->spec().type == emu::IoType::Float ? 1000 : 1;
      ports_.push_back(port);
      slots_.push_back(port->value_slot());
      specs.push_back(&port->spec());
    }
    values_.assign(map.size(), 0.0);
    server_ = std::make_unique<TcpServer>(std::move(map), std::move(specs));
    std::string why;
    if (!server_->start(p.get_string("address"), int(p.get_int("port")), why)) throw p.invalid("port", why);
    ctx.event("listening", emu::JsonFields()
                               .add("address", p.get_string("address"))
                               .add("port", long(p.get_int("port")))
                               .add("points", long(ports_.size())));
  }

  void pre_step(const StepInfo&) override {
    const auto t0 = std::chrono::steady_clock::now();
    for (const Write& w : server_->take_writes())
      if (!ports_[w.point]->write(w.value, "modbus").empty()) ++refused_;
    // Most points keep their value from frame to frame (a sensor is dark for seconds): only the
    // changed ones are encoded into the image. NaN (a faulted device) never equals itself, so
    // it is written every frame it lasts.
    changed_.clear();
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      const double v = *slots_[i];
      if (v != values_[i] || !published_) values_[i] = v, changed_.push_back(i);
    }
    published_ = true;
    if (!changed_.empty()) saturated_ += server_->publish(values_, changed_);
    // what serving costs the frame (the sim thread's part; the server's thread is its own)
    exchange_us_ += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    ++exchanges_;
  }

  // Writes that arrived before the reset belong to the run before it.
  void reset() override {
    if (server_) server_->clear_writes();
  }

  void shutdown() override {
    if (!server_) return;  // configure failed before it listened
    const Counters& c = server_->counters();
    ctx_->event("served", emu::JsonFields()
                              .add("requests", long(c.requests.load()))
                              .add("exceptions", long(c.exceptions.load()))
                              .add("malformed", long(c.malformed.load()))
                              .add("connections", long(c.connections.load()))
                              .add("writes_refused", long(refused_))
                              .add("exchange_us_mean", exchanges_ ? exchange_us_ / double(exchanges_) : 0.0));
    server_.reset();
  }

  void diagnostics(emu::DiagnosticValues& out) const override {
    if (!server_) return;
    const Counters& c = server_->counters();
    out.emplace_back("clients", std::to_string(c.clients.load()));
    out.emplace_back("connections", std::to_string(c.connections.load()));
    out.emplace_back("requests", std::to_string(c.requests.load()));
    out.emplace_back("exceptions", std::to_string(c.exceptions.load()));
    out.emplace_back("malformed", std::to_string(c.malformed.load()));
    out.emplace_back("writes_refused", std::to_string(refused_));
    out.emplace_back("reads_saturated", std::to_string(saturated_));
    out.emplace_back("exchange_us_mean", std::to_string(exchanges_ ? exchange_us_ / double(exchanges_) : 0.0));
  }

 private:
  DeviceContext* ctx_ = nullptr;
  std::vector<emu::IoPort*> ports_;
  std::vector<const double*> slots_;  // each port's value, read without a call
  std::vector<double> values_;        // as last published
  std::vector<std::size_t> changed_;  // this frame's changed points
  bool published_ = false;
  std::unique_ptr<TcpServer> server_;
  std::uint64_t refused_ = 0, saturated_ = 0, exchanges_ = 0;
  double exchange_us_ = 0;
};

}  // namespace
}  // namespace modbus_server

using emu::ParamType;

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<modbus_server::ModbusServer>("modbus_server");
  t.doc = "Modbus TCP server of the scene's IO points (coils, discrete inputs, holding and input registers) for a PLC";
  t.priority = -1000;  // its writes land before any device runs in the frame
  t.params = {
      {"address", ParamType::String, "127.0.0.1", "address to listen on (0.0.0.0: every interface)"},
      emu::ParamSpec{"port", ParamType::Int, "5020", "TCP port (a real PLC's is 502, which needs root)"}.in(1, 65535),
      {"points", ParamType::Yaml, "",
       "list of {device, point, table, address, scale}: table coil | discrete_input | holding_register | "
       "input_register; address 0..65535; scale for registers (a float is round(value * scale); default 1000, "
       "ints 1)"},
  };
  registry.add(std::move(t));
}
