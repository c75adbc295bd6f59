#include "emulator/line_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace emu {

bool LineFile::open(const std::string& path) {
  close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  written_ = 0;
  return fd_ >= 0;
}

void LineFile::add(const std::string& line) {
  if (fd_ < 0) return;
  pending_ += line;
  if (pending_.size() >= kWriteAt) flush();
}

void LineFile::flush() {
  if (fd_ < 0 || pending_.empty()) return;
  // Pieces that end on a line break and stay within one page of the file: the kernel copies a
  // write a page at a time and a fatal signal (SIGKILL) stops it only between pages, so a piece
  // within a page is written whole or not at all. A line across a page boundary goes in a piece
  // of its own (the one moment a kill could cut a line: the copy of a line of at most a few
  // hundred bytes). Pieces of up to 64 KB had left a cut line behind once in about twenty kills.
  size_t done = 0;
  while (done < pending_.size()) {
    const size_t room = kPage - size_t(written_ % kPage);  // to the file's next page boundary
    size_t end = pending_.size();
    if (end - done > room) {
      const size_t nl = pending_.rfind('\n', done + room - 1);
      end = (nl != std::string::npos && nl >= done) ? nl + 1 : pending_.find('\n', done + room) + 1;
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
      written_ += n;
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
