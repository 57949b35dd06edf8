#!/usr/bin/env python3
"""Cortex-M4 instruction timings for scripts/cycle_budget.py: the image's disassembly and symbols,
and the cycles each instruction costs.

Timing model (ARM Cortex-M4 TRM r0p1, "Processor instruction timings"; FPv4-SP FPU instruction timings;
zero-wait-state memory, no bus contention, interrupts off):
  data processing 1 (+P when it writes the PC); MUL 1, MLA/MLS 2, [SU]MULL/[SU]MLAL 1, [SU]DIV 12
  (the TRM's 2-12, taken at its worst); LDR/STR single 2, 1 when it follows another load/store
  single (pipelined address and data phases); LDRD/STRD 3; LDM/STM/PUSH/POP 1 + N registers (+P when
  POP/LDM loads the PC); LDR to PC 2 + P; B/BL/BX/BLX/CBZ/CBNZ taken 1 + P, not taken 1; TBB/TBH 2 + P;
  IT 1 (not folded); DMB/DSB/ISB 4; FPU: VADD/VSUB/VMUL/VNMUL/VABS/VNEG/VCMP/VCVT/VMOV/VMRS/VMSR 1
  (VMOV of two core registers 2), VMLA/VMLS/VNMLA/VNMLS/VFMA/VFMS/VFNMA/VFNMS 3, VDIV/VSQRT 14,
  VLDR/VSTR 2 (double 3), VLDM/VSTM/VPUSH/VPOP 1 + N words. Instructions skipped by an IT block are
  priced as executed (an over-estimate of at most one cycle each). P, the pipeline refill after a
  taken branch, is 1-3 cycles in the TRM: the estimate uses P = 2, the bound P = 3.
"""

import re
import subprocess

CONDITIONS = {"eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al"}

ALU = set("""add adc sub sbc rsb rsc mov mvn cmp cmn tst teq and orr orn eor bic lsl lsr asr ror rrx neg
movw movt addw subw ubfx sbfx bfi bfc uxtb uxth sxtb sxth uxtab uxtah sxtab sxtah rev rev16 revsh rbit
clz adr usat ssat sel nop cpsid cpsie mrs msr wfi wfe sev bkpt svc udf yield""".split())
LOAD_STORE = set("ldr ldrb ldrh ldrsb ldrsh ldrex ldrexb ldrexh ldrt str strb strh strex strexb strexh".split())
DOUBLE_LOAD_STORE = {"ldrd", "strd"}
MULTIPLE = set("ldm ldmia ldmdb ldmfd ldmea stm stmia stmdb stmea stmfd push pop".split())
BRANCH = {"b", "bl", "bx", "blx", "cbz", "cbnz"}
TABLE_BRANCH = {"tbb", "tbh"}
MUL = {"mul": 1, "mla": 2, "mls": 2, "umull": 1, "smull": 1, "umlal": 1, "smlal": 1, "sdiv": 12, "udiv": 12}
BARRIER = {"dmb", "dsb", "isb"}
FPU_1 = set("vadd vsub vmul vnmul vabs vneg vcmp vcmpe vcvt vcvtr vmov vmrs vmsr".split())
FPU_3 = set("vmla vmls vnmla vnmls vfma vfms vfnma vfnms".split())
FPU_14 = {"vdiv", "vsqrt"}
FPU_LS = {"vldr", "vstr"}
FPU_MULTIPLE = set("vldm vldmia vldmdb vstm vstmia vstmdb vpush vpop".split())
KNOWN = ALU | LOAD_STORE | DOUBLE_LOAD_STORE | MULTIPLE | BRANCH | TABLE_BRANCH | set(MUL) | BARRIER | FPU_1 \
    | FPU_3 | FPU_14 | FPU_LS | FPU_MULTIPLE


def base_mnemonic(m):
    """ldr.w -> ldr, vmul.f32 -> vmul, addeq -> add, orrsne -> orr, bls -> b, itte -> it."""
    m = m.split(".")[0]
    if re.fullmatch(r"it[te]{0,3}", m):
        return "it"
    candidates = [m]
    if m[-2:] in CONDITIONS:
        candidates.append(m[:-2])
    if m.endswith("s"):
        candidates.append(m[:-1])
    if m[-2:] in CONDITIONS and m[:-2].endswith("s"):
        candidates.append(m[:-3])
    for c in candidates:
        if c in KNOWN:
            return c
    return None


def register_count(operands):
    inside = re.search(r"\{([^}]*)\}", operands)
    if not inside:
        return 1, False
    n, has_pc, doubles = 0, False, False
    for part in inside.group(1).split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            doubles = a.strip().startswith("d")
            n += int(b.strip()[1:]) - int(a.strip()[1:]) + 1
        elif part:
            doubles = part.startswith("d")
            n += 1
            has_pc = has_pc or part == "pc"
    return (2 * n if doubles else n), has_pc


class Insn:
    __slots__ = ("size", "kind", "base", "cost", "pc_dest", "is_call", "is_ls")

    def __init__(self, size, mnemonic, operands):
        self.size = size
        self.base = base_mnemonic(mnemonic)
        b = self.base
        self.is_call = b in ("bl", "blx")
        self.is_ls = b in LOAD_STORE
        self.pc_dest = False
        self.kind = "alu"
        first = operands.split(",")[0].strip()
        if b is None:
            self.kind, self.cost = "unknown", 1
        elif b in BRANCH:
            self.kind, self.cost = "branch", 1
        elif b in TABLE_BRANCH:
            self.kind, self.cost, self.pc_dest = "table", 2, True
        elif b == "it":
            self.cost = 1
        elif b in MUL:
            self.cost = MUL[b]
        elif b in BARRIER:
            self.cost = 4
        elif b in LOAD_STORE:
            self.kind, self.cost = "ls", 2
            self.pc_dest = first == "pc"
        elif b in DOUBLE_LOAD_STORE:
            self.cost = 3
        elif b in MULTIPLE:
            n, has_pc = register_count(operands)
            self.cost, self.pc_dest = 1 + n, has_pc and b in ("pop", "ldm", "ldmia", "ldmdb", "ldmfd", "ldmea")
        elif b in FPU_1:
            self.cost = 2 if (b == "vmov" and operands.count(",") == 2 and "d" in operands.split(",")[2]) else 1
        elif b in FPU_3:
            self.cost = 3
        elif b in FPU_14:
            self.cost = 14
        elif b in FPU_LS:
            self.cost = 3 if first.startswith("d") else 2
        elif b in FPU_MULTIPLE:
            n, _ = register_count(operands)
            self.cost = 1 + n
        else:
            self.cost = 1
            self.pc_dest = first == "pc"


def read_disassembly(objdump, elf):
    out = subprocess.run([objdump, "-d", elf], check=True, capture_output=True, text=True).stdout
    insns = {}
    line_re = re.compile(r"^\s*([0-9a-f]+):\t([0-9a-f ]+?)\s*\t(\S+)\s*(.*)$")
    for line in out.splitlines():
        m = line_re.match(line)
        if not m or m.group(3).startswith("."):
            continue
        size = sum(len(h) // 2 for h in m.group(2).split())
        operands = m.group(4).split(";")[0].split("@")[0].strip()
        insns[int(m.group(1), 16)] = Insn(size, m.group(3), operands)
    return insns


def read_symbols(nm, elf):
    out = subprocess.run([nm, "-C", "--defined-only", elf], check=True, capture_output=True, text=True).stdout
    names = {}
    for line in out.splitlines():
        parts = line.split(" ", 2)
        if len(parts) == 3 and parts[1] in "tTwW" and not parts[2].startswith("$"):
            names[int(parts[0], 16) & ~1] = parts[2]
    return names
