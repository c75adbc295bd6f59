// The event log: one JSON object per line, stamped with sim time (events.jsonl).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "emulator/line_file.hpp"

namespace emu {

// A flat list of JSON fields; values are pre-encoded JSON text (use the helpers).
struct JsonFields {
  std::vector<std::pair<std::string, std::string>> items;
  JsonFields() = default;
  JsonFields(std::initializer_list<std::pair<std::string, std::string>> init) : items(init) {}
  JsonFields& add_raw(const std::string& k, std::string json) {
    items.emplace_back(k, std::move(json));
    return *this;
  }
  JsonFields& add(const std::string& k, const std::string& v);
  JsonFields& add(const std::string& k, const char* v) { return add(k, std::string(v)); }
  JsonFields& add(const std::string& k, double v);
  JsonFields& add(const std::string& k, long v);
  JsonFields& add(const std::string& k, int v) { return add(k, static_cast<long>(v)); }
  JsonFields& add(const std::string& k, bool v);
};
std::string json_string(const std::string& s);  // quoted and escaped
std::string json_number(double v);              // shortest round-trip text; NaN/inf as null

class EventLog {
 public:
  ~EventLog();
  bool open(const std::string& path);  // false with errno set on failure
  void set_time(double sim_time, std::uint64_t frame) {
    t_ = sim_time;
    frame_ = frame;
  }
  // Also forwarded to the sinks (the ROS bridge republishes events on /emulator/events).
  void write(const std::string& device, const std::string& what, const JsonFields& fields);
  // Same, with the fields already one JSON object text (from Python devices).
  void write_json(const std::string& device, const std::string& what, const std::string& fields_json);
  void flush();
  void close();
  using Sink = std::function<void(double t, std::uint64_t frame, const std::string& device, const std::string& what,
                                  const std::string& fields_json)>;
  void add_sink(Sink s) { sinks_.push_back(std::move(s)); }
  std::uint64_t count() const { return count_; }

 private:
  LineFile file_;
  double t_ = 0;
  std::uint64_t frame_ = 0;
  std::uint64_t count_ = 0;
  std::vector<Sink> sinks_;
};

}  // namespace emu
