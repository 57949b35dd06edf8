#include "key_storage.hpp"

#include <array>
#include <cstdint>
#include <string_view>

#include "options.hpp"
#include "semihosting.hpp"

namespace ts::firmware::mps2 {
namespace {

void append_number(char* out, std::size_t size, std::size_t v) {
  char digits[24];
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 && n < sizeof digits);
  char text[24];
  for (std::size_t i = 0; i < n; ++i) text[i] = digits[n - 1 - i];
  append_text(out, size, std::string_view(text, n));
}

}  // namespace

KeyFileLoad load_key_file(const char* path) {
  KeyFileLoad r;
  // A key file is link::kKeyFileSize bytes; a longer one is refused at its first extra byte, read here.
  std::array<char, 2 * link::kKeyFileSize> text{};
  const long n = semihosting::read_file(path, text);
  if (n < 0) {
    r.ok = false;
    append_text(r.message, sizeof r.message, "trackstation-mps2: --key-file ");
    append_text(r.message, sizeof r.message, path);
    append_text(r.message, sizeof r.message,
                ": cannot read it (a host path, relative to QEMU's working directory)\n");
    return r;
  }
  link::KeyFileResult parsed =
      link::parse_key_file(std::span<const char>(text.data(), static_cast<std::size_t>(n)));
  text.fill('\0');
  if (parsed.error != link::KeyFileError::kNone) {
    r.ok = false;
    append_text(r.message, sizeof r.message, "trackstation-mps2: --key-file ");
    append_text(r.message, sizeof r.message, path);
    append_text(r.message, sizeof r.message, ": line ");
    append_number(r.message, sizeof r.message, parsed.line);
    append_text(r.message, sizeof r.message, ", column ");
    append_number(r.message, sizeof r.message, parsed.column);
    append_text(r.message, sizeof r.message, ": not a key file: ");
    append_text(r.message, sizeof r.message, link::describe(parsed.error));
    append_text(r.message, sizeof r.message, "\n");
    return r;
  }
  r.key = parsed.key;
  parsed.key.fill(0);
  return r;
}

}  // namespace ts::firmware::mps2
