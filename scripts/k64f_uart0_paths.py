#!/usr/bin/env python3
"""Prices the FRDM-K64F UART0 driver's interrupt paths (scripts/k64f_driver_costs.json, "uart0" -> "paths")
from an image, the same way scripts/k64f_nrf24_paths.py prices the radio's: each path walked through the
image's disassembly from UART0_RX_TX_IRQHandler, every conditional branch decided by the path's T (taken) /
N (not taken) string, then priced by scripts/cycle_budget.py's analyse() (P = 2, and the bound P = 3). The
strings belong to the code as compiled (Uart0Serial::on_interrupt with uart_fifo_service inlined): when it
changes, a walk that runs out of decisions or has some left fails loudly and they are re-derived.

The json's per-interrupt and per-byte costs ("tx_interrupt_cycles", "tx_byte_cycles", ...) are the line
through two path lengths of each kind (7 and 1 TX bytes, 6 and 1 RX bytes); --check also checks that.

Usage: k64f_uart0_paths.py --elf build/firmware-cross/images/bridge-k64f.elf [--check scripts/k64f_driver_costs.json]
--check exits 1 when a path's price or a derived cost differs from the json's.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from k64f_nrf24_paths import Image  # noqa: E402  (the walker and the pricing)


def tx(n, last):
    """A TX refill of n bytes (TDRE with TIE on, no RX flag); last: it empties the ring (TIE off)."""
    return ("UART0_RX_TX_IRQHandler",
            "N"            # the handler: the driver is registered
            "T"            # no RX flag: straight to TX
            "T" "N"        # TIE on; TDRE set
            "T" "N"        # room (TCFIFO below the depth); bytes waiting in the ring
            + "T" * (n - 1) + "N"  # pop_to's loop: n bytes written to D
            + ("N" if last else "T")  # the ring empty now: TIE off, or not
            + "T")         # no rare event to count


def rx(n):
    """RDRF or IDLE with n bytes in the RX FIFO and room in the ring, TIE off."""
    return ("UART0_RX_TX_IRQHandler",
            "N" "N"        # registered; an RX flag
            "T"            # RCFIFO not 0
            "N"            # room in the ring
            + "T" * (n - 1) + "N"  # push_from's loop: n bytes read from D
            + "T"          # every byte kept
            + "N"          # TIE off
            + "T")         # no rare event to count


PATHS = {
    "tx_refill_7": tx(7, False),
    "tx_refill_1": tx(1, False),
    "tx_last_refill_7": tx(7, True),
    "rx_6": rx(6),
    "rx_1": rx(1),
    # IDLE with the RX FIFO empty: the clearing read underflows (RXUF set): RXUF cleared, RXFLUSH, counted.
    "rx_idle_empty": ("UART0_RX_TX_IRQHandler", "N" "N" "N" "N" "N" "N"),
}


def derived(prices):
    """The json's cost model from the path prices: per interrupt + per byte."""
    tx_byte = (prices["tx_refill_7"]["cycles"] - prices["tx_refill_1"]["cycles"]) / 6
    rx_byte = (prices["rx_6"]["cycles"] - prices["rx_1"]["cycles"]) / 5
    return {
        "tx_byte_cycles": tx_byte,
        "tx_interrupt_cycles": prices["tx_refill_1"]["cycles"] - tx_byte,
        "tx_last_refill_extra_cycles": prices["tx_last_refill_7"]["cycles"] - prices["tx_refill_7"]["cycles"],
        "rx_byte_cycles": rx_byte,
        "rx_interrupt_cycles": prices["rx_1"]["cycles"] - rx_byte,
        "rx_idle_empty_cycles": prices["rx_idle_empty"]["cycles"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--check", help="scripts/k64f_driver_costs.json: exit 1 when a price differs from it")
    args = ap.parse_args()
    image = Image(args.elf, args.objdump, args.nm)
    uart = {}
    if args.check:
        with open(args.check) as f:
            uart = json.load(f)["uart0"]
    expected = uart.get("paths", {})
    status = 0
    prices = {}
    for name, (start, decisions) in PATHS.items():
        try:
            p = image.price(image.walk(start, decisions))
        except ValueError as e:
            print("k64f_uart0_paths: %s: %s (the decisions no longer fit the code)" % (name, e), file=sys.stderr)
            status = 1
            continue
        prices[name] = p
        line = "%-18s %4d instructions %4d cycles (P = 3: %d)" % (name, p["instructions"], p["cycles"], p["bound"])
        want = expected.get(name)
        if want is not None and (want["cycles"], want["bound"]) != (p["cycles"], p["bound"]):
            line += "   json: %d (%d)" % (want["cycles"], want["bound"])
            status = 1
        print(line)
    if len(prices) == len(PATHS):
        for key, value in derived(prices).items():
            line = "%-28s %g" % (key, value)
            if args.check and uart.get(key) != value:
                line += "   json: %s" % uart.get(key)
                status = 1
            print(line)
    return status


if __name__ == "__main__":
    sys.exit(main())
