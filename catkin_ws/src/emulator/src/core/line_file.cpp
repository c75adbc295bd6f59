#include "emulator/line_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace emu {

bool LineFile::open(const std::string& path) {
  close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  return fd_ >= 0;
}

void LineFile::add(const std::string& line) {
  if (fd_ < 0) return;
  pending_ += line;
  if (pending_.size() >= kWriteAt) flush();
}

void LineFile::flush() {
  if (fd_ < 0 || pending_.empty()) return;
  // pieces of at most kWriteAt that end on a line break: a signal between two write calls
  // leaves whole lines behind (a line longer than a piece goes in one call of its own)
  size_t done = 0;
  while (done < pending_.size()) {
    size_t end = pending_.size();
    if (end - done > kWriteAt) {
      const size_t nl = pending_.rfind('\n', done + kWriteAt - 1);
      end = (nl != std::string::npos && nl >= done) ? nl + 1 : pending_.find('\n', done + kWriteAt) + 1;
      if (end == 0) end = pending_.size();
    }
    while (done < end) {
      const ssize_t n = ::write(fd_, pending_.data() + done, end - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        pending_.clear();  // a full disk: what cannot be written is dropped, the run goes on
        return;
      }
      done += size_t(n);
    }
  }
  pending_.clear();
}

void LineFile::close() {
  if (fd_ < 0) return;
  flush();
  ::close(fd_);
  fd_ = -1;
}

}  // namespace emu
