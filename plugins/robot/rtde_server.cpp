#include "rtde_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "emulator/thread_priority.hpp"

namespace emu::robot::rtde {

// A client that does not read its data packages is dropped when this much waits for it.
constexpr std::size_t kMaxPending = 1 << 20;

struct Server::Session {
  int fd = -1;
  std::string address;
  FrameReader reader;
  std::vector<std::uint8_t> pending;    // bytes the socket has not taken yet
  std::uint16_t version = 1;            // until the client negotiates
  std::vector<Recipe> outputs, inputs;  // recipe id k is element k - 1
  std::vector<double> due;              // sim time each output recipe sends next
  std::vector<int> claimed;             // input variables this client holds
  bool started = false, closing = false;
  std::uint64_t sent_frame = 0;
};

Server::~Server() {
  stop_ = true;
  if (wake_fd_ >= 0) {
    const std::uint64_t one = 1;
    (void)!write(wake_fd_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) close(listen_fd_);
  if (wake_fd_ >= 0) close(wake_fd_);
}

bool Server::start(const std::string& address, int port, std::string& why) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(port));
  if (inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    why = "'" + address + "' is not an IPv4 address";
    return false;
  }
  listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int yes = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(listen_fd_, 16) != 0) {
    why = "cannot listen on " + address + ":" + std::to_string(port) + ": " + std::strerror(errno);
    return false;
  }
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  thread_ = std::thread([this] {
    emu::run_at_normal_priority();  // started while running: not at the sim thread's (--sim-priority)
    serve();
  });
  return true;
}

void Server::publish(const ArmSnapshot& s, const ControllerOutputs& o) {
  {
    std::lock_guard<std::mutex> lk(m_);
    snapshot_ = s;
    outputs_ = o;
    ++frame_;
  }
  const std::uint64_t one = 1;
  (void)!write(wake_fd_, &one, sizeof one);
}

std::vector<InputPackage> Server::take_inputs() {
  std::lock_guard<std::mutex> lk(m_);
  return std::exchange(inputs_, {});
}

std::vector<Note> Server::take_notes() {
  std::lock_guard<std::mutex> lk(m_);
  return std::exchange(notes_, {});
}

void Server::note(const std::string& event, const Session& s, const std::string& why) {
  std::lock_guard<std::mutex> lk(m_);
  if (notes_.size() < 1000) notes_.push_back({event, s.address, why});  // a flood is not kept whole
}

void Server::reply(Session& s, std::uint8_t type, const Writer& w) {
  const auto bytes = frame(type, w.bytes);
  s.pending.insert(s.pending.end(), bytes.begin(), bytes.end());
}

// A text message, as the controller sends one about a client's mistake (level 1: error).
void Server::text(Session& s, const std::string& message) {
  Writer w;
  const std::string m = message.substr(0, 255), src = "emulator";
  if (s.version >= 2) {
    w.u8(std::uint8_t(m.size()));
    w.text(m);
    w.u8(std::uint8_t(src.size()));
    w.text(src);
    w.u8(1);
  } else {
    w.u8('E');
    w.text(m);
  }
  reply(s, kTextMessage, w);
}

void Server::handle(Session& s, const Package& p, std::vector<Session>& all) {
  Reader in{p.payload.data(), p.payload.size()};
  Writer w;
  switch (p.type) {
    case kRequestProtocolVersion: {
      const std::uint16_t v = in.u16();
      const bool ok = !in.short_read && (v == 1 || v == 2);
      if (ok) s.version = v;
      w.u8(ok);
      reply(s, p.type, w);
      return;
    }
    case kGetControllerVersion:
      w.u32(kControllerMajor), w.u32(kControllerMinor), w.u32(0), w.u32(0);
      reply(s, p.type, w);
      return;
    case kSetupOutputs: {
      const double f = s.version >= 2 ? in.f64() : 125.0;
      Recipe r = output_recipe(in.rest());
      r.frequency = f;
      std::string why;
      if (s.started)
        why = "outputs are set up while paused: send pause first";
      else if (!(f > 0 && f <= kMaxFrequency))
        why = "frequency " + std::to_string(f) + " Hz is outside (0, 500]";
      else if (!r.valid())
        why = "an output variable is not known: " + output_types(r);
      if (why.empty() && s.outputs.size() >= 255) why = "255 output recipes already";
      std::uint8_t id = 0;
      if (why.empty()) {
        s.outputs.push_back(r);
        s.due.push_back(0);
        id = std::uint8_t(s.outputs.size());
      }
      if (s.version >= 2) w.u8(id);
      w.text(output_types(r));
      reply(s, p.type, w);
      if (!why.empty()) {  // the reply first, then why, as a message for the client's log
        text(s, why);
        note("bad_command", s, "setup outputs: " + why);
      }
      return;
    }
    case kSetupInputs: {
      const Recipe r = input_recipe(in.rest());
      std::vector<bool> in_use(r.vars.size(), false);
      bool any_in_use = false;
      for (std::size_t i = 0; i < r.vars.size(); ++i)
        for (const Session& o : all)
          for (int c : o.claimed)
            if (&o != &s && r.vars[i] >= 0 && c == r.vars[i]) in_use[i] = any_in_use = true;
      std::uint8_t id = 0;
      if (r.valid() && !any_in_use && s.inputs.size() < 255) {
        s.inputs.push_back(r);
        s.claimed.insert(s.claimed.end(), r.vars.begin(), r.vars.end());
        id = std::uint8_t(s.inputs.size());
      } else {
        note("bad_command", s, "setup inputs: " + input_types(r, in_use));
      }
      w.u8(id);
      w.text(input_types(r, in_use));
      reply(s, p.type, w);
      return;
    }
    case kStart:
      s.started = true;
      for (double& d : s.due) d = 0;  // each recipe sends at once, then at its rate
      w.u8(1);
      reply(s, p.type, w);
      return;
    case kPause:
      s.started = false;
      w.u8(1);
      reply(s, p.type, w);
      return;
    case kDataPackage: {
      const std::uint8_t id = in.u8();
      std::string why;
      if (in.short_read || id == 0 || id > s.inputs.size()) {
        why = "data package for input recipe " + std::to_string(id) + ", which this client has not set up";
      } else {
        const Recipe& r = s.inputs[id - 1];
        std::vector<double> values = decode_inputs(r, in, why);
        if (why.empty()) {
          std::lock_guard<std::mutex> lk(m_);
          inputs_.push_back({r, std::move(values)});
          return;
        }
      }
      ++refused_;
      text(s, why);
      note("bad_command", s, why);
      return;
    }
    case kTextMessage:
      return;  // a client's message to the log: nothing to do
    default:
      ++refused_;
      text(s, "unknown package type " + std::to_string(p.type));
      note("bad_command", s, "unknown package type " + std::to_string(p.type));
  }
}

void Server::send_due(Session& s) {
  if (!s.started || s.outputs.empty()) return;
  ArmSnapshot snap;
  ControllerOutputs outs;
  std::uint64_t frame;
  {
    std::lock_guard<std::mutex> lk(m_);
    if (frame_ == s.sent_frame) return;  // nothing new
    snap = snapshot_, outs = outputs_, frame = frame_;
  }
  s.sent_frame = frame;
  const double t = snap.timestamp;
  for (std::size_t k = 0; k < s.outputs.size(); ++k) {
    // at the recipe's frequency in sim time; above the frame rate, once a frame
    if (t + 1e-9 < s.due[k]) continue;
    const double period = 1.0 / s.outputs[k].frequency;
    s.due[k] = s.due[k] + period > t ? s.due[k] + period : t + period;
    Writer w;
    w.u8(std::uint8_t(k + 1));
    encode_outputs(s.outputs[k], snap, outs, w);
    reply(s, kDataPackage, w);
  }
}

void Server::serve() {
  std::vector<Session> sessions;
  std::uint8_t buf[4096];
  while (!stop_) {
    std::vector<pollfd> fds = {{listen_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    for (const Session& s : sessions) fds.push_back({s.fd, short(POLLIN | (s.pending.empty() ? 0 : POLLOUT)), 0});
    if (poll(fds.data(), fds.size(), 100) < 0) continue;
    if (fds[1].revents & POLLIN) {
      std::uint64_t n;
      (void)!read(wake_fd_, &n, sizeof n);
    }
    if (fds[0].revents & POLLIN) {
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const int fd = accept4(listen_fd_, reinterpret_cast<sockaddr*>(&from), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd >= 0) {
        const int yes = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);  // a data package is due now
        Session s;
        s.fd = fd;
        char ip[INET_ADDRSTRLEN] = "?";
        inet_ntop(AF_INET, &from.sin_addr, ip, sizeof ip);
        s.address = std::string(ip) + ":" + std::to_string(ntohs(from.sin_port));
        note("rtde_client", s);
        sessions.push_back(std::move(s));
        clients_ = int(sessions.size());
      }
    }
    for (std::size_t i = 0; i < sessions.size(); ++i) {
      Session& s = sessions[i];
      const short ev = i + 2 < fds.size() ? fds[i + 2].revents : 0;
      if (ev & (POLLIN | POLLHUP | POLLERR)) {
        const ssize_t n = recv(s.fd, buf, sizeof buf, 0);
        if (n <= 0 && !(n < 0 && (errno == EAGAIN || errno == EINTR))) {
          s.closing = true;  // the client went, perhaps mid-package: nothing of it is applied
        } else if (n > 0) {
          s.reader.feed(buf, std::size_t(n));
          Package p;
          bool broken = false;
          while (s.reader.next(p, broken)) handle(s, p, sessions);
          if (broken) {
            ++refused_;
            note("bad_command", s, "a package declares a size below its header: not RTDE, disconnected");
            s.closing = true;
          }
        }
      }
      send_due(s);
      while (!s.pending.empty() && !s.closing) {
        const ssize_t n = send(s.fd, s.pending.data(), s.pending.size(), MSG_NOSIGNAL);
        if (n > 0) {
          s.pending.erase(s.pending.begin(), s.pending.begin() + n);
        } else {
          if (n < 0 && errno != EAGAIN && errno != EINTR) s.closing = true;
          break;
        }
      }
      if (s.pending.size() > kMaxPending) {
        note("bad_command", s, "the client does not read its data packages: disconnected");
        s.closing = true;
      }
    }
    int streaming = 0;
    for (const Session& s : sessions) streaming += s.started && !s.outputs.empty() && !s.closing;
    streaming_ = streaming;
    for (auto it = sessions.begin(); it != sessions.end();) {
      if (!it->closing) {
        ++it;
        continue;
      }
      note("rtde_client_gone", *it);
      close(it->fd);
      it = sessions.erase(it);
      clients_ = int(sessions.size());
    }
  }
  for (const Session& s : sessions) close(s.fd);
}

}  // namespace emu::robot::rtde
