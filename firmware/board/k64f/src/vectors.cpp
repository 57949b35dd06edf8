// FRDM-K64F vector table and flash configuration field (reference manual K64P144M120SF5RM: chapter
// "Chip Configuration", interrupt channel assignments; chapter "Flash Memory Module (FTFE)", flash
// configuration field). Handlers the image does not define are weak aliases of the default handler,
// which stops in a breakpoint/spin (an unexpected interrupt is a bug).
//
// Context: read by the core at reset and on every exception.

#include <cstdint>

#include "startup.hpp"
#include "trackstation/firmware/k64f/registers.hpp"

extern "C" {
extern std::uint32_t _estack[];

void ts_k64f_default_handler() noexcept {
  for (;;) {
    asm volatile("bkpt #0");
  }
}

#define TS_K64F_WEAK_HANDLER(name) \
  void name() noexcept __attribute__((weak, alias("ts_k64f_default_handler")))
TS_K64F_WEAK_HANDLER(NMI_Handler);
TS_K64F_WEAK_HANDLER(HardFault_Handler);
TS_K64F_WEAK_HANDLER(MemManage_Handler);
TS_K64F_WEAK_HANDLER(BusFault_Handler);
TS_K64F_WEAK_HANDLER(UsageFault_Handler);
TS_K64F_WEAK_HANDLER(SVC_Handler);
TS_K64F_WEAK_HANDLER(DebugMon_Handler);
TS_K64F_WEAK_HANDLER(PendSV_Handler);
TS_K64F_WEAK_HANDLER(SysTick_Handler);
TS_K64F_WEAK_HANDLER(DMA0_IRQHandler);
TS_K64F_WEAK_HANDLER(DMA8_IRQHandler);
TS_K64F_WEAK_HANDLER(UART0_RX_TX_IRQHandler);
TS_K64F_WEAK_HANDLER(UART0_ERR_IRQHandler);
TS_K64F_WEAK_HANDLER(PIT0_IRQHandler);
TS_K64F_WEAK_HANDLER(PORTC_IRQHandler);
#undef TS_K64F_WEAK_HANDLER
}

namespace {

using Vector = void (*)();
namespace irq = ts::firmware::k64f::reg::irq;
namespace dma = ts::firmware::k64f::reg::dma;

constexpr unsigned kCoreVectors = 16;
constexpr unsigned kVectors = kCoreVectors + irq::kCount;

struct VectorTable {
  std::uint32_t* initial_sp;
  Vector vectors[kVectors - 1];
};

constexpr VectorTable make_table() {
  VectorTable t{_estack, {}};
  for (auto& v : t.vectors) v = ts_k64f_default_handler;
  // vectors[i] is exception number i + 1.
  t.vectors[0] = ts_fw_reset_handler;
  t.vectors[1] = NMI_Handler;
  t.vectors[2] = HardFault_Handler;
  t.vectors[3] = MemManage_Handler;
  t.vectors[4] = BusFault_Handler;
  t.vectors[5] = UsageFault_Handler;
  for (unsigned i = 6; i <= 9; ++i) t.vectors[i] = nullptr;  // reserved
  t.vectors[10] = SVC_Handler;
  t.vectors[11] = DebugMon_Handler;
  t.vectors[12] = nullptr;  // reserved
  t.vectors[13] = PendSV_Handler;
  t.vectors[14] = SysTick_Handler;
  t.vectors[kCoreVectors - 1 + dma::irq_channel(0)] = DMA0_IRQHandler;
  t.vectors[kCoreVectors - 1 + dma::irq_channel(8)] = DMA8_IRQHandler;  // UART0's TX DMA (Uart0Serial)
  t.vectors[kCoreVectors - 1 + irq::kUart0RxTx] = UART0_RX_TX_IRQHandler;
  t.vectors[kCoreVectors - 1 + irq::kUart0Err] = UART0_ERR_IRQHandler;
  t.vectors[kCoreVectors - 1 + irq::kPit0] = PIT0_IRQHandler;
  t.vectors[kCoreVectors - 1 + irq::kPortC] = PORTC_IRQHandler;
  return t;
}

}  // namespace

__attribute__((section(".isr_vector"), used)) const VectorTable ts_k64f_vector_table = make_table();

// Flash configuration field at 0x400: backdoor comparison key (unused: all ones), FPROT0..3 = 0xFF
// (no region protected), then FSEC = 0xFE (SEC = 10: unsecured; backdoor, mass erase, factory access
// left at their erased defaults), FOPT = 0xFF (NMI pin enabled, EzPort enabled, normal boot), FEPROT =
// 0xFF, FDPROT = 0xFF. Little-endian: the fourth word 0xFFFFFFFE puts FSEC at 0x40C.
__attribute__((section(".flash_config"), used))
const std::uint32_t ts_k64f_flash_config[4] = {0xFFFFFFFFu, 0xFFFFFFFFu, 0xFFFFFFFFu, 0xFFFFFFFEu};
