#pragma once
// The simulator's end of a pseudo-terminal (POSIX): the master stays open for the simulator's
// life; the station opens the slave path like a USB serial device. While no station has the
// slave open, reads of the master fail with EIO and poll reports POLLHUP: that is "not connected",
// not an error.
//
// Thread: the simulator's main loop only.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace ts::robot_sim {

class Pty {
 public:
  /// Opens a new master in raw mode (cfmakeraw), non-blocking. nullopt with a reason on failure.
  static std::optional<Pty> open(std::string& error);
  Pty(Pty&& other) noexcept;
  Pty& operator=(Pty&& other) noexcept;
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  ~Pty();

  const std::string& slave_path() const { return slave_path_; }
  int fd() const { return fd_; }
  /// Whether a station has the slave open (no hang-up on the master).
  bool connected() const;
  /// Non-blocking read of what the station wrote; 0 when nothing (or nobody connected).
  std::size_t read(std::span<std::uint8_t> out);
  /// Non-blocking write towards the station; bytes that do not fit are dropped (returns the count
  /// written). Nothing is written while no station is connected (no stale bytes on reconnect).
  std::size_t write(std::span<const std::uint8_t> bytes);

 private:
  Pty(int fd, std::string slave) : fd_(fd), slave_path_(std::move(slave)) {}
  int fd_ = -1;
  std::string slave_path_;
};

}  // namespace ts::robot_sim
