#!/usr/bin/env python3
"""Prices the FRDM-K64F nRF24 driver's paths (scripts/k64f_driver_costs.json, "nrf24" -> "paths") from an image.

The driver's interrupt handlers and main-loop calls do not run on the emulator, so they cannot be traced. Each
path is walked through the image's disassembly instead (arm-none-eabi-objdump -d): from its entry function,
instruction by instruction, every conditional branch decided by the path's T (taken) / N (not taken) string
below, calls followed and returned from; the walked instructions are then priced by scripts/cycle_budget.py's
own analyse() (its Cortex-M4 timing table, P = 2, and the bound P = 3) as a synthetic trace. The decision strings
belong to the code as compiled: when the code changes, a walk that runs out of decisions or has some left
fails loudly, and the strings are to be re-derived from the new disassembly.

The json's per-payload, per-call and per-tick costs are derived from these prices (derived()); --check checks
them too.

Usage: k64f_nrf24_paths.py --elf build/firmware-cross/images/bridge-k64f.elf [--check scripts/k64f_driver_costs.json]
--check exits 1 when a path's price or a derived cost differs from the json's.
"""

import argparse
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycle_budget as cb  # noqa: E402

COND = re.compile(r"^b(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)(\.[nw])?$")

# Entry function and branch decisions of each path (A, C..G: docs/cycle-budget.md, "The K64F drivers";
# there is no B: the batch A starts is detached, the DMA raises CE and arms the pin at its end).
PATHS = {
    "A_pin_rx_send_start_tx": ("PORTC_IRQHandler", "N" "NN" "TTT" "T" "T" "N" "NTTNN" "TT" "N"),
    "C_pin_tx_finish_to_rx": ("PORTC_IRQHandler", "N" "NN" "TTNTTT" "T" "TT" "N"),
    "C2_pin_tx_finish_next": ("PORTC_IRQHandler", "N" "NN" "TTNTTT" "NN" "NTNNT" "N"),
    "D2_dma_finish_next_done": ("DMA0_IRQHandler", "N" "T" "NNT" "T" "TNNTTNN" "NTNT"),
    "E_pin_rx_probe": ("PORTC_IRQHandler", "N" "T" "TTNNN" "NTNNT" "N"),
    "F_dma_probe_done_read": ("DMA0_IRQHandler", "N" "T" "NT" "N" "NNN" "T" "NTNNT" "N"),
    "G_dma_read_done_idle": ("DMA0_IRQHandler", "N" "T" "T" "N" "T" "NTTNT" "NTNT"),
    "send_w29": ("Nrf24Radio::send", "NNT" "NTN" "T" + "T" * 6 + "N" "N"),
    "send_w13": ("Nrf24Radio::send", "NNT" "NTN" "T" + "TT" + "N" "N"),
    "receive_w28": ("Nrf24Radio::receive", "TN" "T" + "T" * 6 + "N"),
    "receive_w12": ("Nrf24Radio::receive", "TN" "T" + "TT" + "N"),
    "receive_empty": ("Nrf24Radio::receive", "N"),
}


class Image:
    def __init__(self, elf, objdump, nm):
        self.insns = cb.read_disassembly(objdump, elf)
        self.names = cb.read_symbols(nm, elf)
        out = subprocess.run([objdump, "-d", elf], check=True, capture_output=True, text=True).stdout
        line_re = re.compile(r"^\s*([0-9a-f]+):\t([0-9a-f ]+?)\s*\t(\S+)\s*(.*)$")
        self.text = {}
        for line in out.splitlines():
            m = line_re.match(line)
            if m and not m.group(3).startswith("."):
                self.text[int(m.group(1), 16)] = (m.group(3), m.group(4).split(";")[0].split("@")[0].strip())

    def address(self, name):
        for a, n in self.names.items():
            if n.split("(")[0].endswith(name):
                return a
        raise SystemExit("k64f_nrf24_paths: no function %s in the image" % name)

    def walk(self, start, decisions):
        pcs, stack, pc, left = [], [], self.address(start), list(decisions)
        while True:
            pcs.append(pc)
            if len(pcs) > 5000 or pc not in self.text:
                raise ValueError("ran off the code at 0x%x" % pc)
            mnemonic, operands = self.text[pc]
            base = mnemonic.split(".")[0]
            target = re.search(r"\b([0-9a-f]+) <", operands)
            target = int(target.group(1), 16) if target else None
            following = pc + self.insns[pc].size
            if base == "b":
                pc = target
            elif COND.match(mnemonic) or base in ("cbz", "cbnz"):
                if not left:
                    raise ValueError("more conditional branches than decisions (at 0x%x)" % pc)
                pc = target if left.pop(0) == "T" else following
            elif base == "bl":
                stack.append(following)
                pc = target
            elif base == "blx":
                raise ValueError("an indirect call at 0x%x: not on a priced path" % pc)
            elif (base == "bx" and operands == "lr") or (base in ("pop", "ldmia") and "pc" in operands) or \
                    (base == "ldr" and operands.startswith("pc")):
                if not stack:
                    if left:
                        raise ValueError("%d decisions left at the return" % len(left))
                    return pcs
                pc = stack.pop()
            else:
                pc = following

    def price(self, pcs):
        trace = ["Trace 0: 0x0 [00000000/%08x/00000000/00000000]" % p for p in pcs + [0xFFFFFFF0]]
        totals = cb.analyse(trace, self.insns, self.names)[0]
        return {"instructions": totals[0], "cycles": totals[1], "bound": totals[2]}


def arguments(doc):
    """The command line both path pricers take: --elf, --objdump, --nm, --check JSON."""
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--check", help="scripts/k64f_driver_costs.json: exit 1 when a price differs from it")
    return ap.parse_args()


def price_paths(image, paths, expected, tool):
    """Walks and prices every path, prints one line each (with the json's figure when it differs from
    `expected`, the json section's "paths"). Returns ({name: price} of the paths that walked, status): status 1
    when a walk failed or a price differs."""
    width = max(len(name) for name in paths) + 1
    status = 0
    prices = {}
    for name, (start, decisions) in paths.items():
        try:
            p = image.price(image.walk(start, decisions))
        except ValueError as e:
            print("%s: %s: %s (the decisions no longer fit the code)" % (tool, name, e), file=sys.stderr)
            status = 1
            continue
        prices[name] = p
        line = "%-*s %4d instructions %4d cycles (P = 3: %d)" % (width, name, p["instructions"], p["cycles"],
                                                               p["bound"])
        want = expected.get(name)
        if want is not None and (want["cycles"], want["bound"]) != (p["cycles"], p["bound"]):
            line += "   json: %d (%d)" % (want["cycles"], want["bound"])
            status = 1
        print(line)
    return prices, status


# poll()'s test of the on-air flag, inlined in each application's main loop (ldr, ldrb, cbz): not a function of
# its own to walk.
POLL_INLINE_CYCLES = 4


def derived(prices):
    """The json's cost model from the path prices: per payload sent (A + C) and received (E + F + G), send() and
    receive() per call and byte as the line through two lengths, and the per-tick calls."""
    cyc = {name: p["cycles"] for name, p in prices.items()}
    send_byte = (cyc["send_w29"] - cyc["send_w13"]) / 16
    receive_byte = (cyc["receive_w28"] - cyc["receive_w12"]) / 16
    return {
        "tx_handler_cycles": cyc["A_pin_rx_send_start_tx"] + cyc["C_pin_tx_finish_to_rx"],
        "rx_handler_cycles": cyc["E_pin_rx_probe"] + cyc["F_dma_probe_done_read"] + cyc["G_dma_read_done_idle"],
        "send_cycles_fixed": cyc["send_w13"] - 13 * send_byte,
        "send_cycles_per_byte": send_byte,
        "receive_cycles_fixed": cyc["receive_w12"] - 12 * receive_byte,
        "receive_cycles_per_byte": receive_byte,
        "tick_cycles": cyc["receive_empty"] + POLL_INLINE_CYCLES,
    }


def check_derived(prices, paths, derive, section, checking):
    """Prints the cost model derived from the prices (when every path walked) and, when `checking`, compares it
    with the json section's values. Returns 1 when one differs or a path is missing, else 0."""
    if len(prices) != len(paths):
        return 1
    status = 0
    for key, value in derive(prices).items():
        line = "%-28s %g" % (key, value)
        if checking and section.get(key) != value:
            line += "   json: %s" % section.get(key)
            status = 1
        print(line)
    return status


def run(doc, section, paths, derive, tool):
    """A path pricer's command: prices `paths` in --elf and, with --check JSON, compares them and the costs
    `derive` makes of them with the json's `section`. Returns the exit status."""
    args = arguments(doc)
    image = Image(args.elf, args.objdump, args.nm)
    costs = {}
    if args.check:
        with open(args.check) as f:
            costs = json.load(f)[section]
    prices, status = price_paths(image, paths, costs.get("paths", {}), tool)
    return status | check_derived(prices, paths, derive, costs, bool(args.check))


def main():
    return run(__doc__, "nrf24", PATHS, derived, "k64f_nrf24_paths")


if __name__ == "__main__":
    sys.exit(main())
