// A log file that holds whole lines: lines are kept in memory and written with write(2) in pieces
// that end on a line break and stay within a page of the file, so a process killed at any moment
// (SIGKILL included) leaves complete lines, but for the rare kill during the copy of a line that
// crosses a page boundary (line_file.cpp). Shared by events.jsonl and perf.csv.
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
  static constexpr size_t kWriteAt = 1 << 16;  // waiting this much, it is written out
  static constexpr size_t kPage = 4096;        // the kernel's unit of copying a write
  int fd_ = -1;
  long long written_ = 0;  // the file's length: where its page boundaries fall
  std::string pending_;
};

}  // namespace emu
