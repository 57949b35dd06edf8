#pragma once
// A scripted Transport for Session tests: the test sets the clock, feeds crafted frames (built
// with link/protocol) and reads back what the session wrote, decoded.

#include <cstdint>
#include <vector>

#include <QByteArray>

#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/station/transport.hpp"
#include "trackstation/link/upload.hpp"

namespace ts::link::station::test {

class FakeTransport final : public Transport {
 public:
  bool open() override {
    if (fail_open) return false;
    open_ = true;
    return true;
  }
  void close() override {
    open_ = false;
    emit closed();
  }
  bool is_open() const override { return open_; }
  bool write(const QByteArray& bytes) override {
    if (!open_) return false;
    written += bytes;
    return true;
  }
  TransportDescription description() const override {
    TransportDescription d;
    d.kind = "fake";
    d.port = "fake";
    return d;
  }
  QString error_string() const override { return "fake error"; }
  std::uint64_t now_ms() const override { return now; }

  void feed(const QByteArray& bytes) { emit bytes_received(bytes); }
  void fail(const QString& why) {
    open_ = false;
    emit error_occurred(why);
  }
  void come_back() {
    open_ = true;
    emit reopened();
  }

  /// Frames the session wrote since the last call (decoded; payload copied).
  struct Sent {
    Header header;
    std::vector<std::uint8_t> payload;
    template <typename Msg>
    std::optional<Msg> as() const {
      if (header.type != Msg::kType) return std::nullopt;
      return Msg::decode(payload);
    }
  };
  std::vector<Sent> take_sent() {
    std::vector<Sent> out;
    deframer_.feed(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(written.constData()),
                                                 static_cast<std::size_t>(written.size())),
                   [&](const FrameView& f) {
                     out.push_back({f.header, std::vector<std::uint8_t>(f.payload.begin(), f.payload.end())});
                   });
    written.clear();
    return out;
  }

  std::uint64_t now = 1000;
  bool fail_open = false;
  QByteArray written;

 private:
  bool open_ = false;
  Deframer deframer_;
};

/// A complete serial frame (COBS + delimiter) of `msg`.
template <typename Msg>
QByteArray frame_of(const Msg& msg, std::uint8_t source, std::uint8_t sequence,
                    std::uint8_t destination = address::kStation) {
  std::array<std::uint8_t, kMaxWireFrameSize> out{};
  const auto n = encode_message(msg, source, destination, sequence, out);
  return QByteArray(reinterpret_cast<const char*>(out.data()), static_cast<qsizetype>(n.value_or(0)));
}

template <typename Msg>
std::size_t count_of(const std::vector<FakeTransport::Sent>& sent) {
  std::size_t n = 0;
  for (const auto& s : sent) n += s.header.type == Msg::kType ? 1 : 0;
  return n;
}

}  // namespace ts::link::station::test
