// The link's SHA-256 and HMAC-SHA-256 (link/protocol, no Qt) against Qt's QCryptographicHash and
// QMessageAuthenticationCode, an independent implementation the station already links: random keys of
// every length around the 64-byte block (shorter, equal, longer: hashed first), random messages of every
// length up to three blocks, fed in random pieces.
#include <gtest/gtest.h>

#include <QByteArray>
#include <QCryptographicHash>
#include <QMessageAuthenticationCode>
#include <random>

#include "trackstation/link/sha256.hpp"

namespace ts::link {
namespace {

QByteArray random_bytes(std::mt19937& rng, std::size_t n) {
  QByteArray out(static_cast<qsizetype>(n), '\0');
  std::uniform_int_distribution<int> byte(0, 255);
  for (auto& c : out) c = static_cast<char>(byte(rng));
  return out;
}

std::span<const std::uint8_t> span_of(const QByteArray& a) {
  return {reinterpret_cast<const std::uint8_t*>(a.constData()), static_cast<std::size_t>(a.size())};
}

QByteArray bytes_of(const Sha256Digest& d) {
  return QByteArray(reinterpret_cast<const char*>(d.data()), static_cast<qsizetype>(d.size()));
}

TEST(Sha256AgainstQt, RandomMessagesInRandomPieces) {
  std::mt19937 rng(20261222);
  for (std::size_t n = 0; n <= 192; ++n) {
    const QByteArray message = random_bytes(rng, n);
    Sha256 h;
    std::size_t at = 0;
    while (at < n) {
      const std::size_t piece = std::uniform_int_distribution<std::size_t>(1, n - at)(rng);
      h.update(span_of(message).subspan(at, piece));
      at += piece;
    }
    ASSERT_EQ(bytes_of(h.finish()), QCryptographicHash::hash(message, QCryptographicHash::Sha256))
        << "length " << n;
  }
}

TEST(HmacSha256AgainstQt, RandomKeysAndMessages) {
  std::mt19937 rng(4231);
  for (const std::size_t key_size : {1u, 16u, 32u, 63u, 64u, 65u, 100u, 200u}) {
    for (std::size_t n = 0; n <= 192; n += 7) {
      const QByteArray key = random_bytes(rng, key_size);
      const QByteArray message = random_bytes(rng, n);
      const HmacSha256Key prepared(span_of(key));
      ASSERT_EQ(bytes_of(HmacSha256::mac(prepared, span_of(message))),
                QMessageAuthenticationCode::hash(message, key, QCryptographicHash::Sha256))
          << "key " << key_size << " bytes, message " << n << " bytes";
    }
  }
}

}  // namespace
}  // namespace ts::link
