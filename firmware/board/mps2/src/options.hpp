#pragma once
// The emulated board's options, read from the image's semihosting command line:
//
//   --speed N         N board milliseconds per millisecond of the emulator's clock (1..50, default
//                     1: real time), stepped in a burst after each 1 ms timer interrupt
//   --failsafe-ms N   the robot's heartbeat timeout [ms] (default 500; see docs/firmware.md on
//                     heartbeats when the emulation runs faster than real time)
//   --initial X,Y,THETA   where the emulated robot stands at power-on [m, m, rad] (default 0,0,0)
//   --seed N          plant noise seed (default 1)
//   --latency-ms N    one-way radio latency [ms] (default 10)
//   --robot-id N      robot N at address 0x10 + N (default 0)
//   --boot-seed HEX   seed of the robot's random source (its boot id), 1..16 hex digits (default 0);
//                     the launcher draws it from getrandom(2): QEMU's mps2 has no RNG. A test seed,
//                     not entropy.
//   --key-file FILE   the robot's link key: a key file (link/auth.hpp) on the host, read through
//                     semihosting at start-up (key_storage.hpp); no spaces in FILE (the command line
//                     is split at spaces). Without it the robot holds no key.
//
// Context: main() before anything starts. No heap (no strtod: newlib's allocates); the numbers are
// parsed here. Errors name the option and the text.

#include <cstddef>
#include <span>
#include <string_view>

#include "mps2_system.hpp"

namespace ts::firmware::mps2 {

struct OptionsResult {
  bool ok = true;
  char message[160] = {};  ///< the error, one line, when !ok
};

/// Applies the options in `line` (NUL-terminated, tokens separated by spaces; a first token that does
/// not start with "--" is the program name) to `config`.
OptionsResult parse_options(const char* line, Mps2Config& config);

/// Appends `text` to the NUL-terminated `out` of `size` bytes, cut where it would not fit: the text of
/// the board's start-up error messages (these options' and the key file's).
void append_text(char* out, std::size_t size, std::string_view text);

}  // namespace ts::firmware::mps2
