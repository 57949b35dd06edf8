#include "pty.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace ts::robot_sim {

std::optional<Pty> Pty::open(std::string& error) {
  const int fd = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    error = std::string("posix_openpt: ") + std::strerror(errno);
    return std::nullopt;
  }
  if (::grantpt(fd) != 0 || ::unlockpt(fd) != 0) {
    error = std::string("grantpt/unlockpt: ") + std::strerror(errno);
    ::close(fd);
    return std::nullopt;
  }
  const char* name = ::ptsname(fd);
  if (name == nullptr) {
    error = std::string("ptsname: ") + std::strerror(errno);
    ::close(fd);
    return std::nullopt;
  }
  // Raw mode for the pair (on Linux the master's termios are the slave's line discipline).
  termios tio{};
  if (::tcgetattr(fd, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::cfsetispeed(&tio, B115200);
    ::cfsetospeed(&tio, B115200);
    ::tcsetattr(fd, TCSANOW, &tio);
  }
  return Pty(fd, name);
}

Pty::Pty(Pty&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), slave_path_(std::move(other.slave_path_)) {}

Pty& Pty::operator=(Pty&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    slave_path_ = std::move(other.slave_path_);
  }
  return *this;
}

Pty::~Pty() {
  if (fd_ >= 0) ::close(fd_);
}

bool Pty::connected() const {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return (p.revents & (POLLHUP | POLLERR)) == 0;
}

std::size_t Pty::read(std::span<std::uint8_t> out) {
  const ssize_t n = ::read(fd_, out.data(), out.size());
  // EAGAIN: nothing waiting; EIO: no station has the slave open (poll again later).
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

std::size_t Pty::write(std::span<const std::uint8_t> bytes) {
  if (bytes.empty() || !connected()) return 0;
  const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

}  // namespace ts::robot_sim
