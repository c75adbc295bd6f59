// A log file that only ever holds whole lines: lines are kept in memory and written with write(2)
// in pieces that end on a line break, so a process killed at any moment (SIGKILL included)
// leaves a file whose every line is complete. Shared by events.jsonl and perf.csv.
#pragma once
#include <string>

namespace emu {

class LineFile {
 public:
  LineFile() = default;
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;
  ~LineFile() { close(); }
  bool open(const std::string& path);  // false with errno set on failure
  bool is_open() const { return fd_ >= 0; }
  // `line` must end with '\n'. Written out by flush(), or once this much is waiting.
  void add(const std::string& line);
  void flush();
  void close();

 private:
  static constexpr size_t kWriteAt = 1 << 16;
  int fd_ = -1;
  std::string pending_;
};

}  // namespace emu
