// The low-level controller's UDP packets (README.md, "UDP"): fixed size, little-endian.
// Encoding and decoding only; no sockets, so the format is unit-tested byte by byte.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace emu::robot::udp {

constexpr std::uint32_t kCommandMagic = 0x434d5245;  // "ERMC"
constexpr std::uint32_t kStateMagic = 0x53525245;    // "ERRS"
constexpr std::uint16_t kVersion = 1;
constexpr int kMaxJoints = 8;
constexpr size_t kCommandSize = 80;
constexpr size_t kStateSize = 168;

enum class Mode : std::uint32_t { Idle = 0, Running = 1, ProtectiveStop = 2 };

struct Command {
  std::uint16_t joints = 0;
  std::uint32_t seq = 0;
  std::uint32_t flags = 0;
  std::array<double, kMaxJoints> target{};
};

struct State {
  std::uint16_t joints = 0;
  std::uint32_t seq = 0;
  std::uint32_t applied_seq = 0;
  Mode mode = Mode::Idle;
  std::uint32_t flags = 0;  // bit 0: a target was clamped this frame
  double sim_time = 0;
  std::array<double, kMaxJoints> position{}, velocity{};
  std::uint32_t dropped = 0, clamped_frames = 0;
};

// Decodes a received datagram; on failure returns false and says why (size, magic, version).
bool decode(const std::uint8_t* data, size_t size, Command& out, std::string& why);
void encode(const Command& c, std::array<std::uint8_t, kCommandSize>& out);
void encode(const State& s, std::array<std::uint8_t, kStateSize>& out);
bool decode(const std::uint8_t* data, size_t size, State& out, std::string& why);

}  // namespace emu::robot::udp
