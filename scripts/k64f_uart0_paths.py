#!/usr/bin/env python3
"""Prices the FRDM-K64F UART0 driver's interrupt paths (scripts/k64f_driver_costs.json, "uart0" -> "paths")
from an image, the same way scripts/k64f_nrf24_paths.py prices the radio's: each path walked through the
image's disassembly from its entry (UART0_RX_TX_IRQHandler, DMA8_IRQHandler, Uart0Serial::start_tx), every conditional branch decided by the path's T (taken) /
N (not taken) string, then priced by scripts/cycle_budget.py's analyse() (P = 2, and the bound P = 3). The
strings belong to the code as compiled (Uart0Serial::on_interrupt, uart_fifo_receive, start_tx and
on_tx_dma_complete, with TX on the DMA, Uart0Tx::kDma): when it changes, a walk that runs out of decisions or has some left fails loudly and they are re-derived.

The json's costs are these prices: RX per interrupt and per byte as the line through two path lengths (6
and 1 bytes), the TX DMA per run (the start in write(), the completion interrupt); --check also checks them.

Usage: k64f_uart0_paths.py --elf build/firmware-cross/images/bridge-k64f.elf [--check scripts/k64f_driver_costs.json]
--check exits 1 when a path's price or a derived cost differs from the json's.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from k64f_nrf24_paths import run  # noqa: E402  (the walker, the pricing and the checks)


def rx(n):
    """RDRF or IDLE with n bytes in the RX FIFO and room in the ring (TX on the DMA)."""
    return ("UART0_RX_TX_IRQHandler",
            "N"            # the handler: the driver is registered
            "N" "N"        # TX by DMA (the status interrupt is RX only); an RX flag
            "T" "T"        # no OR, no FE
            "T" "N"        # RCFIFO not 0; room in the ring
            + "T" * (n - 1) + "N"  # push_from's loop: n bytes read from D
            + "T"          # every byte kept
            + "T")         # no rare event to count


PATHS = {
    "rx_6": rx(6),
    "rx_1": rx(1),
    # IDLE with the RX FIFO empty: the clearing read underflows (RXUF set): RXUF cleared, RXFLUSH, counted.
    "rx_idle_empty": ("UART0_RX_TX_IRQHandler", "N" "N" "N" "T" "T" "N" "N" "N"),
    # write() after the ring push: the UART running, interrupts masked, the DMA idle, a run started (TCD SADDR, CITER,
    # BITER, CDNE, SERQ).
    "tx_start_idle": ("Uart0Serial::start_tx", "T" "T" "N" "N"),
    # the same with a run in flight: nothing to do (its completion starts the next).
    "tx_start_busy": ("Uart0Serial::start_tx", "T" "T" "T"),
    # the DMA channel's completion interrupt: the run leaves the ring; the ring empty, or the next run started.
    "tx_dma_done_idle": ("DMA8_IRQHandler", "N" "T"),
    "tx_dma_done_next": ("DMA8_IRQHandler", "N" "N"),
}


def derived(prices):
    """The json's cost model from the path prices: per interrupt + per byte, and the TX DMA's per run."""
    rx_byte = (prices["rx_6"]["cycles"] - prices["rx_1"]["cycles"]) / 5
    return {
        "rx_byte_cycles": rx_byte,
        "rx_interrupt_cycles": prices["rx_1"]["cycles"] - rx_byte,
        "rx_idle_empty_cycles": prices["rx_idle_empty"]["cycles"],
        "tx_start_cycles": prices["tx_start_idle"]["cycles"],
        "tx_dma_done_cycles": prices["tx_dma_done_idle"]["cycles"],
    }


def main():
    return run(__doc__, "uart0", PATHS, derived, "k64f_uart0_paths")


if __name__ == "__main__":
    sys.exit(main())
