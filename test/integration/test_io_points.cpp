// IO points through the core: ports to any device's declared points, writes checked against the
// declaration and the device's own checks (refused: an event bad_command of that device), and a
// stop driven the way a PLC drives it, by levels written every scan.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include "plant.hpp"

namespace {

using emu::testing::Plant;

// Two trolleys `gap` m apart (rear to front) ahead of a stop with its sensor, on a 20 m loop
// without pusher dogs.
std::string line_scene(double speed, double gap) {
  char s[1200];
  std::snprintf(s, sizeof s, R"(
scene: {name: io, frame_rate: 100, substeps: 1}
devices:
  - type: pnf_chain
    name: chain
    params:
      speed: %g
      dog_pitch: 0
      track: {segments: [{name: loop, points: [[0, 0, 1], [8, 0, 1], [8, 2, 1], [0, 2, 1]], closed: true}]}
      trolleys: [{name: t1, at: 3.0}, {name: t2, at: %g}]
  - type: pnf_presence_sensor
    name: eye
    params: {chain: chain, at: 4.0, length: 0.6}
  - type: pnf_stop
    name: stop
    params: {chain: chain, at: 4.0, sensor: eye}
)",
                speed, 2.5 - gap);
  return s;
}

emu::IoPort* port(emu::Emulator& emu, const std::string& device, const std::string& point) {
  std::string why;
  emu::IoPort* p = emu.io_port(device, point, why);
  EXPECT_TRUE(p) << why;
  return p;
}

int regex_matches(const std::string& text, const std::string& pattern) {
  const std::regex re(pattern);
  return int(std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

}  // namespace

TEST(IoPoints, PortsAreFoundByDeviceAndPointOrRefusedWithTheNames) {
  Plant plant(line_scene(0.5, 1.0));
  std::string why;
  EXPECT_EQ(plant.emu->io_port("nobody", "block", why), nullptr);
  EXPECT_NE(why.find("no device 'nobody'"), std::string::npos) << why;
  EXPECT_EQ(plant.emu->io_port("stop", "open", why), nullptr);
  EXPECT_NE(why.find("has no IO point 'open' (it has: block, release_one, beam_in, holding)"), std::string::npos)
      << why;
  emu::IoPort* block = port(*plant.emu, "stop", "block");
  EXPECT_EQ(block, port(*plant.emu, "stop", "block"));  // one port per point
  EXPECT_EQ(block->spec().type, emu::IoType::Bool);
  EXPECT_EQ(block->device(), "stop");
}

TEST(IoPoints, WritesAreCheckedAgainstTheDeclarationAndTheDevice) {
  Plant plant(line_scene(0.5, 1.0));
  auto& emu = *plant.emu;
  emu::IoPort* block = port(emu, "stop", "block");
  emu::IoPort* beam = port(emu, "stop", "beam_in");
  emu::IoPort* speed = port(emu, "chain", "speed");
  EXPECT_NE(block->write(2, "test").find("must be 0 or 1, not 2"), std::string::npos);
  EXPECT_NE(block->write(std::nan(""), "test").find("must be finite"), std::string::npos);
  EXPECT_NE(beam->write(1, "test").find("an output"), std::string::npos);
  EXPECT_NE(speed->write(11, "test").find("must be in [0, 10], not 11"), std::string::npos);
  EXPECT_NE(speed->write(-1, "test").find("must be in [0, 10]"), std::string::npos);
  EXPECT_NE(port(emu, "stop", "release_one")->write(1, "test").find("beam is out"), std::string::npos);
  EXPECT_EQ(regex_matches(plant.events_text(), R"re("device":"(stop|chain)","event":"bad_command","via":"test")re"), 6);
  EXPECT_EQ(beam->read(), 0);  // nothing refused changed anything
  EXPECT_EQ(speed->read(), 0.5);
  EXPECT_EQ(speed->write(0.25, "test"), "");
  EXPECT_EQ(speed->read(), 0.25);
  EXPECT_EQ(port(emu, "chain", "speed_actual")->read(), 0.25);
  EXPECT_EQ(block->write(1, "test"), "");
  EXPECT_EQ(beam->read(), 1);
  EXPECT_EQ(block->read(), 1);
}

TEST(IoPoints, AStopDrivenByRandomScansReleasesExactlyOneTrolleyPerRisingEdge) {
  // Property: whatever the PLC's scan rate, the chain's speed and the trolleys' gap, and however
  // long it holds its release output, each rising edge of release_one while a trolley is held
  // lets exactly that one trolley through, and a level held high releases nothing more.
  for (unsigned seed = 0; seed < 12; ++seed) {
    std::mt19937 rng(seed);
    const double speed = std::uniform_real_distribution<double>(0.2, 1.0)(rng);
    const double gap = std::uniform_real_distribution<double>(0.7, 1.5)(rng);
    const int scan = std::uniform_int_distribution<int>(1, 5)(rng);  // frames per PLC scan
    Plant plant(line_scene(speed, gap));
    auto& emu = *plant.emu;
    emu::IoPort* block = port(emu, "stop", "block");
    emu::IoPort* release = port(emu, "stop", "release_one");
    emu::IoPort* holding = port(emu, "stop", "holding");
    bool release_out = false;
    int edges = 0, pulse = 0;
    for (int frame = 0; frame < 4000; ++frame) {
      if (frame % scan == 0) {
        const bool held = holding->read() != 0;
        // the PLC: block always; a pulse of random length once something is held (and then
        // sometimes a second pulse at once, before the next trolley can be there)
        if (pulse == 0 && held && std::bernoulli_distribution(0.05)(rng))
          pulse = std::uniform_int_distribution<int>(1, 30)(rng);
        const bool out = pulse > 0;
        if (pulse > 0) --pulse;
        if (out && !release_out && held) ++edges;
        release_out = out;
        ASSERT_EQ(block->write(1, "plc"), "");
        release->write(out, "plc");  // a rising edge with nothing held is refused, and counted
      }
      emu.step();
    }
    const std::string log = plant.events_text();
    const int released = regex_matches(log, R"("event":"release_one")");
    const int through = regex_matches(log, R"("event":"resubscribed","trolley":"t[12]","was_blocked_by":"stop stop")");
    EXPECT_EQ(released, edges) << "seed " << seed;
    EXPECT_EQ(through, released) << "seed " << seed;
    EXPECT_GT(released, 0) << "seed " << seed;
  }
}

TEST(IoPoints, PythonDevicesDeclareReadAndWriteThemThroughTheSameContract) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("emu_io_py_" + std::to_string(::getpid()));
  fs::create_directories(dir / "valve");
  std::ofstream(dir / "valve" / "__init__.py") << R"(
from emulator import Device, IoPoint


class Valve(Device):
    """a valve with a setpoint"""
    IO_POINTS = [IoPoint("open", "bool", "in", "1: open"),
                 IoPoint("flow", "float", "in/out", "l/min", min=0, max=50),
                 IoPoint("opened", "int", "out", "times opened")]

    def configure(self, ctx):
        self.is_open, self.flow, self.opened = False, 0.0, 0

    def read_io(self, point):
        return {"open": self.is_open, "flow": self.flow, "opened": self.opened}[point]

    def write_io(self, point, value):
        if point == "open":
            assert isinstance(value, bool)
            self.opened += value and not self.is_open
            self.is_open = value
        elif value > 40:
            return "flow: the pump gives 40 at most, not %g" % value
        elif value == 13:
            raise RuntimeError("unlucky")
        else:
            self.flow = value
)";
  {
    Plant plant("scene: {name: py_io}\ndevices:\n  - {type: valve, name: v}\n", {dir.string()});
    auto& emu = *plant.emu;
    emu::IoPort* open = port(emu, "v", "open");
    emu::IoPort* flow = port(emu, "v", "flow");
    emu::IoPort* opened = port(emu, "v", "opened");
    ASSERT_TRUE(open && flow && opened);
    EXPECT_EQ(flow->spec().type, emu::IoType::Float);
    EXPECT_EQ(flow->spec().direction, emu::IoDirection::InOut);
    EXPECT_EQ(flow->spec().max, 50);
    EXPECT_EQ(open->write(1, "test"), "");
    EXPECT_EQ(open->read(), 1);
    EXPECT_EQ(opened->read(), 1);
    EXPECT_NE(flow->write(60, "test").find("must be in [0, 50]"), std::string::npos);         // the declaration
    EXPECT_NE(flow->write(45, "test").find("the pump gives 40 at most"), std::string::npos);  // the device
    EXPECT_EQ(flow->write(12.5, "test"), "");
    EXPECT_EQ(flow->read(), 12.5);
    EXPECT_NE(opened->write(3, "test").find("an output"), std::string::npos);
    // a device that throws taking a write is faulted, as in any hook: its points read NaN
    EXPECT_NE(flow->write(13, "test").find("failed taking it"), std::string::npos);
    EXPECT_TRUE(std::isnan(flow->read()));
    EXPECT_NE(open->write(0, "test").find("the device is down"), std::string::npos);
    plant.run(0.05);  // the plant runs on
  }
  fs::remove_all(dir);
}
