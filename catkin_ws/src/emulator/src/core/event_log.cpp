#include "emulator/event_log.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace emu {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  // %.17g round-trips; try shorter first so logs stay readable and identical across runs.
  for (int prec = 6; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

JsonFields& JsonFields::add(const std::string& k, const std::string& v) { return add_raw(k, json_string(v)); }
JsonFields& JsonFields::add(const std::string& k, double v) { return add_raw(k, json_number(v)); }
JsonFields& JsonFields::add(const std::string& k, long v) { return add_raw(k, std::to_string(v)); }
JsonFields& JsonFields::add(const std::string& k, bool v) { return add_raw(k, v ? "true" : "false"); }

EventLog::~EventLog() { close(); }

bool EventLog::open(const std::string& path) { return file_.open(path); }

void EventLog::write(const std::string& device, const std::string& what, const JsonFields& fields) {
  std::string body = "{";
  for (size_t i = 0; i < fields.items.size(); ++i) {
    if (i) body += ",";
    body += json_string(fields.items[i].first) + ":" + fields.items[i].second;
  }
  body += "}";
  write_json(device, what, body);
}

void EventLog::write_json(const std::string& device, const std::string& what, const std::string& fields_json) {
  ++count_;
  if (file_.is_open()) {
    // {"t":..,"frame":..,"device":..,"event":.., <fields>} with the fields spliced in flat.
    std::string line = "{\"t\":" + json_number(t_) + ",\"frame\":" + std::to_string(frame_) +
                       ",\"device\":" + json_string(device) + ",\"event\":" + json_string(what);
    std::string inner = fields_json.size() >= 2 ? fields_json.substr(1, fields_json.size() - 2) : "";
    if (!inner.empty() && inner.find_first_not_of(" ") != std::string::npos) line += "," + inner;
    line += "}\n";
    file_.add(line);
  }
  for (auto& s : sinks_) s(t_, frame_, device, what, fields_json);
}

void EventLog::flush() { file_.flush(); }

void EventLog::close() { file_.close(); }

}  // namespace emu
