#include "udp_protocol.hpp"

#include <cstring>

namespace emu::robot::udp {
namespace {

// Little-endian on the wire whatever the host: bytes are placed one by one.
template <typename T>
void put(std::uint8_t* at, T v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof(T));
  for (size_t i = 0; i < sizeof(T); ++i) at[i] = std::uint8_t(bits >> (8 * i));
}

template <typename T>
T get(const std::uint8_t* at) {
  std::uint64_t bits = 0;
  for (size_t i = 0; i < sizeof(T); ++i) bits |= std::uint64_t(at[i]) << (8 * i);
  T v;
  std::memcpy(&v, &bits, sizeof(T));
  return v;
}

bool header_ok(const std::uint8_t* d, size_t size, size_t want, std::uint32_t magic, std::string& why) {
  if (size != want) {
    why = (size < want ? "short packet: " : "oversized packet: ") + std::to_string(size) + " bytes, want " +
          std::to_string(want);
    return false;
  }
  if (get<std::uint32_t>(d) != magic) {
    why = "bad magic";
    return false;
  }
  if (get<std::uint16_t>(d + 4) != kVersion) {
    why = "unsupported version " + std::to_string(get<std::uint16_t>(d + 4));
    return false;
  }
  const std::uint16_t joints = get<std::uint16_t>(d + 6);
  if (joints > kMaxJoints) {
    why = "joint count " + std::to_string(joints) + " over " + std::to_string(kMaxJoints);
    return false;
  }
  return true;
}

}  // namespace

bool decode(const std::uint8_t* d, size_t size, Command& c, std::string& why) {
  if (!header_ok(d, size, kCommandSize, kCommandMagic, why)) return false;
  c.joints = get<std::uint16_t>(d + 6);
  c.seq = get<std::uint32_t>(d + 8);
  c.flags = get<std::uint32_t>(d + 12);
  for (int i = 0; i < kMaxJoints; ++i) c.target[i] = get<double>(d + 16 + 8 * i);
  return true;
}

void encode(const Command& c, std::array<std::uint8_t, kCommandSize>& out) {
  std::uint8_t* d = out.data();
  put<std::uint32_t>(d, kCommandMagic);
  put<std::uint16_t>(d + 4, kVersion);
  put<std::uint16_t>(d + 6, c.joints);
  put<std::uint32_t>(d + 8, c.seq);
  put<std::uint32_t>(d + 12, c.flags);
  for (int i = 0; i < kMaxJoints; ++i) put<double>(d + 16 + 8 * i, c.target[i]);
}

void encode(const State& s, std::array<std::uint8_t, kStateSize>& out) {
  std::uint8_t* d = out.data();
  put<std::uint32_t>(d, kStateMagic);
  put<std::uint16_t>(d + 4, kVersion);
  put<std::uint16_t>(d + 6, s.joints);
  put<std::uint32_t>(d + 8, s.seq);
  put<std::uint32_t>(d + 12, s.applied_seq);
  put<std::uint32_t>(d + 16, std::uint32_t(s.mode));
  put<std::uint32_t>(d + 20, s.flags);
  put<double>(d + 24, s.sim_time);
  for (int i = 0; i < kMaxJoints; ++i) {
    put<double>(d + 32 + 8 * i, s.position[i]);
    put<double>(d + 96 + 8 * i, s.velocity[i]);
  }
  put<std::uint32_t>(d + 160, s.dropped);
  put<std::uint32_t>(d + 164, s.clamped_frames);
}

bool decode(const std::uint8_t* d, size_t size, State& s, std::string& why) {
  if (!header_ok(d, size, kStateSize, kStateMagic, why)) return false;
  s.joints = get<std::uint16_t>(d + 6);
  s.seq = get<std::uint32_t>(d + 8);
  s.applied_seq = get<std::uint32_t>(d + 12);
  s.mode = Mode(get<std::uint32_t>(d + 16));
  s.flags = get<std::uint32_t>(d + 20);
  s.sim_time = get<double>(d + 24);
  for (int i = 0; i < kMaxJoints; ++i) {
    s.position[i] = get<double>(d + 32 + 8 * i);
    s.velocity[i] = get<double>(d + 96 + 8 * i);
  }
  s.dropped = get<std::uint32_t>(d + 160);
  s.clamped_frames = get<std::uint32_t>(d + 164);
  return true;
}

}  // namespace emu::robot::udp
