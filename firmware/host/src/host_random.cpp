#include "trackstation/firmware/host_random.hpp"

#include <sys/random.h>

#include <cerrno>
#include <cstddef>

namespace ts::firmware::host {

bool HostRandom::fill(std::span<std::uint8_t> out) {
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = getrandom(out.data() + done, out.size() - done, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace ts::firmware::host
