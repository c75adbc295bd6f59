#include "tcp_server.hpp"

#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <modbus/modbus.h>

#include "emulator/thread_priority.hpp"

namespace modbus_server {
namespace {

constexpr int kAddresses = 65536;

std::uint16_t word(const std::uint8_t* p) { return std::uint16_t(p[0] << 8 | p[1]); }

}  // namespace

TcpServer::TcpServer(std::vector<MappedPoint> map, std::vector<const emu::IoPointSpec*> specs)
    : map_(std::move(map)), specs_(std::move(specs)) {
  for (auto& t : index_) t.assign(kAddresses, -1);
  for (std::size_t i = 0; i < map_.size(); ++i) index_[int(map_[i].table)][map_[i].address] = int(i);
}

TcpServer::~TcpServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) close(listen_fd_);
  if (image_) modbus_mapping_free(image_);
  if (ctx_) modbus_free(ctx_);
}

bool TcpServer::start(const std::string& address, int port, std::string& why) {
  ctx_ = modbus_new_tcp(address.c_str(), port);
  // each table as long as its highest mapped address: what a frame writes stays small
  int size[kTables] = {0, 0, 0, 0};
  for (const auto& m : map_) size[int(m.table)] = std::max(size[int(m.table)], m.address + 1);
  image_ = modbus_mapping_new(size[int(Table::Coil)], size[int(Table::DiscreteInput)],
                              size[int(Table::HoldingRegister)], size[int(Table::InputRegister)]);
  if (!ctx_ || !image_) {
    why = std::string("cannot make a Modbus TCP context: ") + modbus_strerror(errno);
    return false;
  }
  // a client that stops mid-request holds the others up for this long at most
  modbus_set_byte_timeout(ctx_, 0, 100000);
  listen_fd_ = modbus_tcp_listen(ctx_, 16);
  if (listen_fd_ < 0) {
    why = "cannot listen on " + address + ":" + std::to_string(port) + ": " + std::strerror(errno);
    return false;
  }
  thread_ = std::thread([this] {
    emu::run_at_normal_priority();  // started while running: not at the sim thread's (--sim-priority)
    serve();
  });
  return true;
}

void TcpServer::serve() {
  std::vector<int> clients;
  std::uint8_t req[MODBUS_TCP_MAX_ADU_LENGTH];
  while (!stop_) {
    fd_set ready;
    FD_ZERO(&ready);
    FD_SET(listen_fd_, &ready);
    int top = listen_fd_;
    for (int fd : clients) FD_SET(fd, &ready), top = std::max(top, fd);
    timeval tv{0, 50000};  // to see stop_ soon
    if (select(top + 1, &ready, nullptr, nullptr, &tv) <= 0) continue;
    if (FD_ISSET(listen_fd_, &ready)) {
      // not modbus_tcp_accept: on a failed accept it closes the listening socket
      int fd = accept(listen_fd_, nullptr, nullptr);
      if (fd >= 0 && fd < FD_SETSIZE) {
        clients.push_back(fd);
        ++counters_.connections;
        counters_.clients = int(clients.size());
      } else if (fd >= 0) {
        close(fd);  // beyond what select() can watch
      }
    }
    for (auto it = clients.begin(); it != clients.end();) {
      if (!FD_ISSET(*it, &ready)) {
        ++it;
        continue;
      }
      modbus_set_socket(ctx_, *it);
      const int n = modbus_receive(ctx_, req);
      if (n > 0) {
        handle(ctx_, req, n);
        ++it;
      } else if (n == 0) {
        ++it;  // not for us (libmodbus filtered it)
      } else {
        // closed by the client, or a frame libmodbus could not read: the connection goes, and
        // nothing of a half-received request is applied
        if (errno == ETIMEDOUT || errno > MODBUS_ENOBASE) ++counters_.malformed;  // cut short, or not Modbus
        close(*it);
        it = clients.erase(it);
        counters_.clients = int(clients.size());
      }
    }
  }
  for (int fd : clients) close(fd);
}

int TcpServer::check(const std::uint8_t* req, int header, int length) const {
  if (length < header + 5) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  const int fn = req[header];
  const int addr = word(req + header + 1);
  int count = word(req + header + 3);
  Table table;
  switch (fn) {
    case MODBUS_FC_READ_COILS:
      table = Table::Coil;
      break;
    case MODBUS_FC_READ_DISCRETE_INPUTS:
      table = Table::DiscreteInput;
      break;
    case MODBUS_FC_READ_HOLDING_REGISTERS:
      table = Table::HoldingRegister;
      break;
    case MODBUS_FC_READ_INPUT_REGISTERS:
      table = Table::InputRegister;
      break;
    case MODBUS_FC_WRITE_SINGLE_COIL:
      table = Table::Coil, count = 1;
      break;
    case MODBUS_FC_WRITE_SINGLE_REGISTER:
      table = Table::HoldingRegister, count = 1;
      break;
    case MODBUS_FC_WRITE_MULTIPLE_COILS:
      table = Table::Coil;
      break;
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS:
      table = Table::HoldingRegister;
      break;
    default:
      return MODBUS_EXCEPTION_ILLEGAL_FUNCTION;  // the eight above are what is served
  }
  if (fn == MODBUS_FC_WRITE_SINGLE_COIL && word(req + header + 3) != 0xFF00 && word(req + header + 3) != 0)
    return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  if (fn == MODBUS_FC_WRITE_MULTIPLE_COILS || fn == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) {
    const int bytes = fn == MODBUS_FC_WRITE_MULTIPLE_COILS ? (count + 7) / 8 : 2 * count;
    if (length < header + 6 || req[header + 5] != bytes || length < header + 6 + bytes)
      return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  }
  const int limit = is_bit(table) ? (fn == MODBUS_FC_WRITE_MULTIPLE_COILS ? 1968 : 2000)
                                  : (fn == MODBUS_FC_WRITE_MULTIPLE_REGISTERS ? 123 : 125);
  if (count < 1 || count > limit) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  if (addr + count > kAddresses) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  for (int a = addr; a < addr + count; ++a)
    if (index_[int(table)][a] < 0) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;  // only mapped points
  if (fn == MODBUS_FC_WRITE_SINGLE_REGISTER || fn == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) {
    // a value its declaration refuses is refused here, as a real device's range check would
    const int first = fn == MODBUS_FC_WRITE_SINGLE_REGISTER ? header + 3 : header + 6;
    if (length < first + 2 * count) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    for (int k = 0; k < count; ++k) {
      const int i = index_[int(table)][addr + k];
      if (!specs_[i]->check_write(decode(map_[i], word(req + first + 2 * k))).empty())
        return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    }
  }
  return 0;
}

void TcpServer::handle(modbus_t* ctx, const std::uint8_t* req, int length) {
  ++counters_.requests;
  const int header = modbus_get_header_length(ctx);
  if (const int exception = check(req, header, length)) {
    ++counters_.exceptions;
    modbus_reply_exception(ctx, req, unsigned(exception));
    return;
  }
  std::lock_guard<std::mutex> lock(m_);
  if (modbus_reply(ctx, req, length, image_) < 0) return;  // the client went: nothing to apply
  queue_writes(req, header);
}

void TcpServer::queue_writes(const std::uint8_t* req, int header) {
  const int fn = req[header];
  const int addr = word(req + header + 1);
  int count = word(req + header + 3);
  if (fn == MODBUS_FC_WRITE_SINGLE_COIL || fn == MODBUS_FC_WRITE_SINGLE_REGISTER) count = 1;
  if (fn == MODBUS_FC_WRITE_SINGLE_COIL || fn == MODBUS_FC_WRITE_MULTIPLE_COILS) {
    for (int a = addr; a < addr + count; ++a)
      writes_.push_back({std::size_t(index_[int(Table::Coil)][a]), image_->tab_bits[a] ? 1.0 : 0.0});
  } else if (fn == MODBUS_FC_WRITE_SINGLE_REGISTER || fn == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) {
    for (int a = addr; a < addr + count; ++a) {
      const std::size_t i = std::size_t(index_[int(Table::HoldingRegister)][a]);
      writes_.push_back({i, decode(map_[i], image_->tab_registers[a])});
    }
  }
}

std::size_t TcpServer::publish(const std::vector<double>& values, const std::vector<std::size_t>& changed) {
  std::size_t saturated = 0;
  std::lock_guard<std::mutex> lock(m_);
  for (std::size_t i : changed) {
    bool sat = false;
    const std::uint16_t w = encode(map_[i], specs_[i]->type, values[i], &sat);
    saturated += sat;
    const int a = map_[i].address;
    switch (map_[i].table) {
      case Table::Coil:
        image_->tab_bits[a] = std::uint8_t(w);
        break;
      case Table::DiscreteInput:
        image_->tab_input_bits[a] = std::uint8_t(w);
        break;
      case Table::HoldingRegister:
        image_->tab_registers[a] = w;
        break;
      case Table::InputRegister:
        image_->tab_input_registers[a] = w;
        break;
    }
  }
  return saturated;
}

std::vector<Write> TcpServer::take_writes() {
  std::vector<Write> out;
  std::lock_guard<std::mutex> lock(m_);
  out.swap(writes_);
  return out;
}

void TcpServer::clear_writes() {
  std::lock_guard<std::mutex> lock(m_);
  writes_.clear();
}

}  // namespace modbus_server
