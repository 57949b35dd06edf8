#pragma once
// A single-producer, single-consumer byte ring between the main loop and one interrupt handler or DMA
// (N a power of two; holds N bytes; the indices run freely modulo 2^32). The serial drivers' rings on
// every board (K64F UART0, the mps2's CMSDK UART) and the cycle budget's serial stand-in: one ring, so
// the traced stand-in is the board's code.
//
// Context: exactly one producer context and one consumer context; each index is written by one side
// only and published with release/acquire, which on the Cortex-M4 is a plain load/store plus DMB.

#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace ts::firmware::hal {

template <std::size_t N>
class ByteRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "ByteRing: N must be a power of two");

 public:
  static constexpr std::size_t capacity() { return N; }
  std::size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  std::size_t free() const { return N - size(); }

  /// Producer side. False when full.
  bool push(std::uint8_t byte) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) return false;
    data_[head & (N - 1)] = byte;
    head_.store(head + 1u, std::memory_order_release);
    return true;
  }
  /// Consumer side. False when empty.
  bool pop(std::uint8_t& byte) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == tail) return false;
    byte = data_[tail & (N - 1)];
    tail_.store(tail + 1u, std::memory_order_release);
    return true;
  }
  /// Producer side, many bytes: as many of `bytes` as fit (at most two memcpy, one index store).
  std::size_t push(std::span<const std::uint8_t> bytes) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::size_t n =
        std::min<std::size_t>(bytes.size(), N - (head - tail_.load(std::memory_order_acquire)));
    if (n == 0) return 0;
    const std::size_t at = head & (N - 1);
    const std::size_t first = std::min(n, N - at);
    std::memcpy(data_.data() + at, bytes.data(), first);
    if (n > first) std::memcpy(data_.data(), bytes.data() + first, n - first);  // wrapped
    head_.store(head + static_cast<std::uint32_t>(n), std::memory_order_release);
    return n;
  }
  /// Producer side, for an interrupt handler emptying a FIFO: up to n bytes from get(), as many as fit,
  /// with one index load and one store for all of them (no copy through a buffer). Returns how many were
  /// taken; get() is called exactly that many times.
  template <typename Get>
  std::size_t push_from(std::size_t n, Get get) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::size_t room = N - (head - tail_.load(std::memory_order_acquire));
    const std::size_t k = n < room ? n : room;
    for (std::size_t i = 0; i < k; ++i) data_[(head + i) & (N - 1)] = get();
    head_.store(head + static_cast<std::uint32_t>(k), std::memory_order_release);
    return k;
  }
  /// Consumer side, for an interrupt handler filling a FIFO: up to max bytes, oldest first, to put(byte),
  /// with one index load and one store for all of them. Returns how many were handed over.
  template <typename Put>
  std::size_t pop_to(std::size_t max, Put put) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t waiting = head_.load(std::memory_order_acquire) - tail;
    const std::size_t k = max < waiting ? max : waiting;
    for (std::size_t i = 0; i < k; ++i) put(data_[(tail + i) & (N - 1)]);
    tail_.store(tail + static_cast<std::uint32_t>(k), std::memory_order_release);
    return k;
  }
  /// Consumer side, for a DMA reading the ring in place: the oldest waiting bytes that lie contiguous in
  /// memory (up to the wrap; empty when none wait). They stay in the ring until consume() removes them, so
  /// the producer cannot overwrite them meanwhile.
  std::span<const std::uint8_t> front_run() const {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t waiting = head_.load(std::memory_order_acquire) - tail;
    const std::size_t at = tail & (N - 1);
    return {data_.data() + at, waiting < N - at ? waiting : N - at};
  }
  /// Consumer side: removes the n oldest bytes (at most what front_run() showed).
  void consume(std::size_t n) {
    tail_.store(tail_.load(std::memory_order_relaxed) + static_cast<std::uint32_t>(n),
                std::memory_order_release);
  }
  /// Consumer side, many bytes: up to out.size() (at most two memcpy, one index store). An empty ring,
  /// the main loop's common case, returns before any copy is set up (the copy is out of line).
  std::size_t pop(std::span<std::uint8_t> out) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t waiting = head_.load(std::memory_order_acquire) - tail;
    if (waiting == 0 || out.empty()) return 0;
    return pop_waiting(out, tail, waiting);
  }

 private:
  [[gnu::noinline]] std::size_t pop_waiting(std::span<std::uint8_t> out, std::uint32_t tail,
                                            std::uint32_t waiting) {
    const std::size_t n = std::min<std::size_t>(out.size(), waiting);
    const std::size_t at = tail & (N - 1);
    const std::size_t first = std::min(n, N - at);
    std::memcpy(out.data(), data_.data() + at, first);
    if (n > first) std::memcpy(out.data() + first, data_.data(), n - first);  // wrapped
    tail_.store(tail + static_cast<std::uint32_t>(n), std::memory_order_release);
    return n;
  }

  std::array<std::uint8_t, N> data_{};
  std::atomic<std::uint32_t> head_{0};  // written by the producer
  std::atomic<std::uint32_t> tail_{0};  // written by the consumer
};

}  // namespace ts::firmware::hal
