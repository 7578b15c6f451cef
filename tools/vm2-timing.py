#!/usr/bin/env python3
"""Measures K1801VM2 instruction timing on the gate-level model (../shared/vm2-model) and
writes the table the emulator's core uses (crates/pdp11/src/timing_vm2.rs).

    tools/vm2-timing.py measure [GROUP...]   run the model, append to tools/vm2-timing.tsv
    tools/vm2-timing.py table                write crates/pdp11/src/timing_vm2.rs from the tsv
    tools/vm2-timing.py list                 the groups and their forms
    tools/vm2-timing.py uknc                 wait states that turn the model into the UKNC

Method (the model's README): each form F is run between console writes, once and twice:

    setup; CLR @#177566; F; CLR @#177566; F; F; CLR @#177566

The model prints the clk_f1 count of every console write ("tty cyc=N"); with d1 and d2 the
two intervals, F costs d2 - d1 clk_f1 cycles (the markers and the setup cancel). Many forms
are batched into one program (one model run costs seconds of CPU per thousand cycles).

The model runs through tools/vm2_model.py: the Verilator build when Verilator is installed
(seconds for every group), else Icarus (hours); VM2_SIM=icarus|verilator chooses.

Operands are arranged so that every form can run three times in a row without leaving RAM
(the testbench's RAM is 000000-037777; anything else is a bus error): the source uses R1
(direct modes, area A) or R3 (deferred modes, pointer area D -> D'), the destination R2
(direct, area B) or R4 (deferred, pointer area C -> C'). Writes only land in B and C', which
are never used as pointers. EIS forms take their operand through the destination
allocation and use R0/R1 as the register pair.
"""
import os
import re
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MODEL = os.environ.get("VM2_MODEL", os.path.join(ROOT, "..", "shared", "vm2-model"))
if not os.path.isdir(MODEL):
    MODEL = "/work/shared/vm2-model"
TSV = os.path.join(HERE, "vm2-timing.tsv")
OUT_RS = os.path.join(ROOT, "crates", "pdp11", "src", "timing_vm2.rs")

CODE = 0o1000
CODE_END = 0o30000
AREA_A = 0o31000  # source, direct modes
AREA_B = 0o32000  # destination, direct modes (written)
AREA_C = 0o33000  # destination pointers -> C'
AREA_C2 = 0o33400  # destination through pointers (written)
AREA_D = 0o34000  # source pointers -> D'
AREA_D2 = 0o34400
STACK = 0o37000
# Console writes that mark time. CLR is the default; branch forms pick the marker whose
# flags (the testbench reads 177566 as 0) make the branch taken or not.
MARKS = {
    "clr": [0o005037, 0o177566],  # N0 Z1 V0 C0
    "com": [0o005137, 0o177566],  # N1 Z0 V0 C1
    "add": [0o062737, 1, 0o177566],  # N0 Z0 V0 C0
    "sub": [0o162737, 0o100000, 0o177566],  # N1 Z0 V1 C1
    # The 7-segment register: leaves the console transmitter ready (a console write makes
    # it busy for 256 clocks, which would hold back its interrupt).
    "seg": [0o005037, 0o177714],
}
VEC_HANDLER = 0o700  # RTI for traps used by the measurements
# A console write of this value is not a mark (the WAIT forms write the console to make
# its transmitter busy); no marker writes it.
NOT_A_MARK = 0o252

# Operand modes, index 0-7 = register modes, 8-11 = PC modes #n, @#a, X(PC), @X(PC).
MODES = ["R", "(R)", "(R)+", "@(R)+", "-(R)", "@-(R)", "X(R)", "@X(R)", "#n", "@#a", "rel", "@rel"]


class Asm:
    """A tiny code builder: words at an address, with position-dependent operands."""

    def __init__(self, org):
        self.org = org
        self.words = []

    @property
    def pc(self):
        return self.org + 2 * len(self.words)

    def emit(self, *ws):
        for w in ws:
            self.words.append(w & 0xFFFF)


def operand(mi, role, value=None):
    """(setup, mode<<3|reg, extra-word function) for operand mode index mi.

    role 's' = source allocation, 'd' = destination allocation. value: when given, the
    operand's value is arranged to be it (EIS counts and factors)."""
    direct_r, deferred_r = (1, 3) if role == "s" else (2, 4)
    area, parea, parea2 = (AREA_A, AREA_D, AREA_D2) if role == "s" else (AREA_B, AREA_C, AREA_C2)
    setup = []
    if mi == 0:
        setup = [(direct_r, value if value is not None else area)]
        return setup, direct_r, None
    if mi in (1, 2, 4, 6):
        setup = [(direct_r, area)]
        extra = (lambda pc: 2) if mi == 6 else None
        return setup, (mi << 3) | direct_r, extra
    if mi in (3, 5, 7):
        setup = [(deferred_r, parea)]
        extra = (lambda pc: 2) if mi == 7 else None
        return setup, (mi << 3) | deferred_r, extra
    if mi == 8:
        return [], 0o27, (lambda pc: value if value is not None else 0o123)
    if mi == 9:
        return [], 0o37, (lambda pc: area)
    if mi == 10:
        # X(PC): the index word is at pc; the operand address is pc + 2 + X.
        return [], 0o67, (lambda pc: area - (pc + 2))
    return [], 0o77, (lambda pc: parea - (pc + 2))


class Form:
    """One measured form: name, and emit(asm) that emits one copy; setup registers."""

    def __init__(self, name, emit, setup=(), mark="clr"):
        self.name = name
        self.emit = emit
        self.setup = list(setup)
        self.mark = mark


def double_form(name, opcode, si, di):
    s_setup, s_field, s_extra = operand(si, "s")
    d_setup, d_field, d_extra = operand(di, "d")

    def emit(a):
        a.emit(opcode | (s_field << 6) | d_field)
        if s_extra:
            a.emit(s_extra(a.pc))
        if d_extra:
            a.emit(d_extra(a.pc))

    return Form(f"{name} {MODES[si]},{MODES[di]}", emit, s_setup + d_setup)


def single_form(name, opcode, di, value=None, regfield=0, prefix=()):
    d_setup, d_field, d_extra = operand(di, "d", value)

    def emit(a):
        a.emit(*prefix)
        a.emit(opcode | (regfield << 6) | d_field)
        if d_extra:
            a.emit(d_extra(a.pc))

    return Form(f"{name} {MODES[di]}", emit, d_setup)


def fixed_form(name, words, setup=(), mark="clr"):
    def emit(a):
        ws = words(a) if callable(words) else words
        a.emit(*ws)

    return Form(name, emit, setup, mark)


DOUBLE = {
    "MOV": 0o010000, "CMP": 0o020000, "BIT": 0o030000, "BIC": 0o040000,
    "BIS": 0o050000, "ADD": 0o060000, "MOVB": 0o110000, "CMPB": 0o120000,
    "BITB": 0o130000, "BICB": 0o140000, "BISB": 0o150000, "SUB": 0o160000,
}
SINGLE = {
    "CLR": 0o005000, "COM": 0o005100, "INC": 0o005200, "DEC": 0o005300,
    "NEG": 0o005400, "ADC": 0o005500, "SBC": 0o005600, "TST": 0o005700,
    "ROR": 0o006000, "ROL": 0o006100, "ASR": 0o006200, "ASL": 0o006300,
    "SWAB": 0o000300, "SXT": 0o006700, "MTPS": 0o106400, "MFPS": 0o106700,
    "CLRB": 0o105000, "COMB": 0o105100, "INCB": 0o105200, "DECB": 0o105300,
    "NEGB": 0o105400, "ADCB": 0o105500, "SBCB": 0o105600, "TSTB": 0o105700,
    "RORB": 0o106000, "ROLB": 0o106100, "ASRB": 0o106200, "ASLB": 0o106300,
}
BRANCHES = {
    # name: (opcode, marker that makes it taken, marker that makes it not taken)
    "BR": (0o000400, "clr", None), "BNE": (0o001000, "com", "clr"),
    "BEQ": (0o001400, "clr", "com"), "BGE": (0o002000, "clr", "com"),
    "BLT": (0o002400, "com", "clr"), "BGT": (0o003000, "sub", "clr"),
    "BLE": (0o003400, "clr", "sub"), "BPL": (0o100000, "clr", "com"),
    "BMI": (0o100400, "com", "clr"), "BHI": (0o101000, "add", "clr"),
    "BLOS": (0o101400, "clr", "add"), "BVC": (0o102000, "clr", "sub"),
    "BVS": (0o102400, "sub", "clr"), "BCC": (0o103000, "clr", "com"),
    "BCS": (0o103400, "com", "clr"),
}
# Before every EIS copy: CLR R0; MOV #12345,R1 (the pair, so that each copy sees the same
# data); measured alone as "EIS prefix" and subtracted by the table step.
EIS_PREFIX = [0o005000, 0o012701, 0o12345]


def groups():
    g = {}
    for name, op in DOUBLE.items():
        g["double-" + name.lower()] = [double_form(name, op, si, di) for si in range(12) for di in range(12)]
    g["single"] = [single_form(n, op, di) for n, op in SINGLE.items() for di in range(12)]
    g["xor"] = [single_form("XOR", 0o074000, di, regfield=0) for di in range(12)]
    eis = [fixed_form("EIS prefix", EIS_PREFIX)]
    # MUL/DIV/ASH/ASHC R0: the operand comes through the destination allocation, value 3
    # in every mode (the data areas hold 3).
    for di in range(12):
        for n, op in [("MUL", 0o070000), ("DIV", 0o071000), ("ASH", 0o072000), ("ASHC", 0o073000)]:
            eis.append(single_form(n, op, di, value=3, prefix=EIS_PREFIX))
    for n, v in [("MUL-177777", 0o177777), ("MUL-0", 0), ("MUL-77777", 0o77777), ("MUL-1", 1)]:
        eis.append(single_form(n, 0o070000, 8, value=v, prefix=EIS_PREFIX))
    for n in (0, 1, 2, 5, 15, 0o37, 0o77, 0o70, 0o41):
        eis.append(single_form(f"ASH-{n:o}", 0o072000, 8, value=n, prefix=EIS_PREFIX))
        eis.append(single_form(f"ASHC-{n:o}", 0o073000, 8, value=n, prefix=EIS_PREFIX))
    for n, v in [("DIV-0", 0), ("DIV-1", 1), ("DIV-177777", 0o177777), ("DIV-77777", 0o77777)]:
        eis.append(single_form(n, 0o071000, 8, value=v, prefix=EIS_PREFIX))
    g["eis"] = eis
    ctl = []
    for name, (op, taken, not_taken) in BRANCHES.items():
        ctl.append(fixed_form(f"{name} taken", [op], mark=taken))
        if not_taken is not None:
            ctl.append(fixed_form(f"{name} not-taken", [op], mark=not_taken))
    ctl.append(fixed_form("SOB loop", [0o077500], setup=[(5, 0o1000)]))  # SOB R5,.+2
    ctl.append(fixed_form("SOB exit", lambda a: [0o005205, 0o077500], setup=[(5, 0)]))
    ctl.append(fixed_form("INC R5", [0o005205], setup=[(5, 0)]))
    ctl.append(fixed_form("NOP", [0o000240]))
    ctl.append(fixed_form("CCC", [0o000257]))
    ctl.append(fixed_form("SCC", [0o000277]))
    # JMP: target = the next instruction.
    ctl.append(fixed_form("JMP @#a", lambda a: [0o000137, a.pc + 4]))
    ctl.append(fixed_form("JMP rel", [0o000167, 0]))
    ctl.append(fixed_form("JMP X(R)", lambda a: [0o000162, a.pc + 4], setup=[(2, 0)]))
    # (R), (R)+, -(R), @(R)+: MOV PC,R2 (R2 = address of the next word) then adjust.
    ctl.append(fixed_form("MOV PC,R2; CMP (R2)+,(R2)+", [0o010702, 0o022222]))
    ctl.append(fixed_form("MOV PC,R2; CMP (R2)+,(R2)+; JMP (R2)", [0o010702, 0o022222, 0o000112]))
    ctl.append(fixed_form("MOV PC,R2; CMP (R2)+,(R2)+; JMP (R2)+", [0o010702, 0o022222, 0o000122]))
    ctl.append(fixed_form("MOV PC,R2; ADD #10,R2", [0o010702, 0o062702, 0o10]))
    ctl.append(fixed_form("MOV PC,R2; ADD #10,R2; JMP -(R2)", [0o010702, 0o062702, 0o10, 0o000142]))
    # JSR PC,dst: pushes; target next instruction. The stack grows by 2 per copy.
    ctl.append(fixed_form("JSR PC,@#a", lambda a: [0o004737, a.pc + 4], setup=[(6, STACK)]))
    ctl.append(fixed_form("JSR PC,rel", [0o004767, 0], setup=[(6, STACK)]))
    ctl.append(fixed_form("JSR PC,X(R)", lambda a: [0o004762, a.pc + 4], setup=[(2, 0), (6, STACK)]))
    ctl.append(fixed_form("JSR R5,@#a", lambda a: [0o004537, a.pc + 4], setup=[(6, STACK)]))
    ctl.append(fixed_form("MOV PC,R2; CMP (R2)+,(R2)+; JSR PC,(R2)", [0o010702, 0o022222, 0o004712],
                          setup=[(6, STACK)]))
    # RTS PC: push the address after the RTS first.
    ctl.append(fixed_form("MOV PC,-(SP); ADD #6,(SP)", [0o010746, 0o062716, 6], setup=[(6, STACK)]))
    ctl.append(fixed_form("MOV PC,-(SP); ADD #6,(SP); RTS PC", [0o010746, 0o062716, 6, 0o000207],
                          setup=[(6, STACK)]))
    # RTI/RTT: push PS 0 and the address after the RTI.
    push = [0o005046, 0o010746, 0o062716, 6]  # CLR -(SP); MOV PC,-(SP); ADD #6,(SP)
    ctl.append(fixed_form("CLR -(SP); MOV PC,-(SP); ADD #6,(SP)", push, setup=[(6, STACK)]))
    ctl.append(fixed_form("CLR -(SP); MOV PC,-(SP); ADD #6,(SP); RTI", push + [0o000002],
                          setup=[(6, STACK)]))
    ctl.append(fixed_form("CLR -(SP); MOV PC,-(SP); ADD #6,(SP); RTT", push + [0o000006],
                          setup=[(6, STACK)]))
    # RTS, RTI, RTT after a register instruction: the forms above follow ADD #6,(SP), a
    # read-modify-write, and the model charges a return 1 clk_f1 more after one (the
    # differential runs: JSR PC; ADD R,R; RTS PC came out 1 over per call).
    ctl.append(fixed_form("MOV PC,-(SP); ADD #10,(SP); ADD R1,R2", [0o010746, 0o062716, 0o10, 0o060102],
                          setup=[(6, STACK)]))
    ctl.append(fixed_form("MOV PC,-(SP); ADD #10,(SP); ADD R1,R2; RTS PC",
                          [0o010746, 0o062716, 0o10, 0o060102, 0o000207], setup=[(6, STACK)]))
    push2 = [0o005046, 0o010746, 0o062716, 0o10, 0o060102]  # CLR -(SP); MOV PC,-(SP); ADD #10,(SP); ADD R1,R2
    ctl.append(fixed_form("CLR -(SP); MOV PC,-(SP); ADD #10,(SP); ADD R1,R2", push2, setup=[(6, STACK)]))
    ctl.append(fixed_form("CLR -(SP); MOV PC,-(SP); ADD #10,(SP); ADD R1,R2; RTI", push2 + [0o000002],
                          setup=[(6, STACK)]))
    ctl.append(fixed_form("CLR -(SP); MOV PC,-(SP); ADD #10,(SP); ADD R1,R2; RTT", push2 + [0o000006],
                          setup=[(6, STACK)]))
    # Traps: the handler (VEC_HANDLER) is RTI; SP restored by it.
    for name, w in [("EMT", 0o104000), ("TRAP", 0o104400), ("IOT", 0o000004), ("BPT", 0o000003),
                    ("reserved 000007", 0o000007), ("JMP R0", 0o000100)]:
        ctl.append(fixed_form(f"{name}; RTI", [w], setup=[(6, STACK)]))
    ctl.append(fixed_form("TST @#100000 (bus error); RTI", [0o005737, 0o100000], setup=[(6, STACK)]))
    ctl.append(fixed_form("TST @#30000", [0o005737, 0o30000], setup=[(6, STACK)]))
    g["control"] = ctl
    # Interrupt entry: the testbench's console transmitter is always ready, so enabling its
    # interrupt (177564 bit 6) at priority 7 and then lowering the priority takes the
    # interrupt (vector 064) at once; the handler (INT_HANDLER) disables it and returns.
    g["interrupt"] = [fixed_form("MTPS #340; MOV #100,@#177564; MTPS #0; interrupt; CLR @#177564; RTI",
                                 [0o106427, 0o340, 0o012737, 0o100, 0o177564, 0o106427, 0],
                                 setup=[(6, STACK)], mark="seg")]
    # RESET, MARK and WAIT (issue: forms not measured before). MARK N as a caller uses it:
    # push R5, N arguments and the MARK N instruction, MOV SP,R5, JSR PC to RTS R5 (at
    # RTS5_HANDLER), which runs the MARK from the stack; it returns with R5 and SP restored.
    # The same program without the JSR (the stack and R5 left as they are) is measured too.
    sysf = [fixed_form("RESET", [0o000005], setup=[(6, STACK)])]
    for n in (0, 2):
        push = [0o010546] + [0o012746, 0o1] * n + [0o012746, 0o006400 | n, 0o010605]
        sysf.append(fixed_form(f"MARK {n} prologue", push, setup=[(6, STACK), (5, 0)]))
        sysf.append(fixed_form(f"MARK {n} prologue; JSR PC,@#a; RTS R5; MARK {n}",
                               push + [0o004737, RTS5_HANDLER], setup=[(6, STACK), (5, 0)]))
    # WAIT woken by the console: wait for the transmitter to be ready (TSTB; BPL .-4), a
    # write makes it busy for 256 clk (128 clk_f1), the interrupt is enabled while it is
    # busy, WAIT; it interrupts when ready (INT_HANDLER: CLR @#177564; RTI). (Polling for
    # the ready flag instead of WAIT is no form: the poll loop's phase against the flag
    # decides the figure, up to one loop iteration.)
    wait_pre = [0o105737, 0o177564, 0o100375, 0o012737, NOT_A_MARK, 0o177566, 0o012737, 0o100, 0o177564]
    # EIS with PC itself as the source register (mode 0, R7): the differential runs found
    # it dearer than R0-R6. MUL only: ASH/ASHC/DIV times depend on the value, which PC
    # makes depend on where the copy sits.
    sysf.append(fixed_form("MUL PC", EIS_PREFIX + [0o070007]))
    # DIV whose quotient overflows (040000:000000 / 2) against one that does not (0:0 / 2).
    sysf.append(fixed_form("MOV #40000,R0; CLR R1; DIV #2,R0 (overflow)", [0o012700, 0o40000, 0o005001, 0o071027, 2]))
    sysf.append(fixed_form("MOV #0,R0; CLR R1; DIV #2,R0", [0o012700, 0, 0o005001, 0o071027, 2]))
    g["system"] = sysf
    # In a group of its own: after the forms above in the same program the model's figure
    # is 92 clk_f1 lower (177, not 269; the core's test runs each form alone).
    sysf = []
    sysf.append(fixed_form("MTPS #0; TSTB/BPL; MOV #252,@#177566; MOV #100,@#177564; WAIT; interrupt; "
                           "CLR @#177564; RTI",
                           [0o106427, 0] + wait_pre + [0o000001], setup=[(6, STACK)], mark="seg"))
    g["wait"] = sysf
    misc = []
    misc.append(fixed_form("MFPS R0", [0o106700]))
    misc.append(fixed_form("MTPS #0", [0o106427, 0]))
    misc.append(fixed_form("MTPS #340", [0o106427, 0o340]))
    g["misc"] = misc
    # A sample of the forms whose class the table fills from a measured sibling (vm2_table's
    # SIBLING): enough to show the sibling's figures hold; the full groups measure the rest.
    sample = []
    pick = (0, 1, 7)  # R, (R), @X(R)
    for name, op in DOUBLE.items():
        if name not in ("MOV", "CMP", "ADD", "MOVB"):
            sample += [double_form(name, op, si, di) for si in pick + (8,) for di in pick]
    for name, op in SINGLE.items():
        modes = range(12) if name in ("CLR", "TST", "INC", "MTPS", "MFPS") else pick
        sample += [single_form(name, op, di) for di in modes]
    g["sample"] = sample
    # Neighbours that cost other than the sum of their forms (timing_vm2.rs's module docs,
    # from the differential runs); not checked against the core (write_forms skips them).
    B, S = AREA_B, STACK
    pairs = [("INC (R2); RESET", [0o005212, 0o000005], [(2, B), (6, S)]),
             ("INCB (R2); RESET", [0o105212, 0o000005], [(2, B), (6, S)]),
             ("MOV R1,(R2); RESET", [0o010112, 0o000005], [(2, B), (6, S)]),
             ("TST (R2); RESET", [0o005712, 0o000005], [(2, B), (6, S)]),
             ("NOP; RESET", [0o000240, 0o000005], [(6, S)]),
             ("INC R1; RESET", [0o005201, 0o000005], [(6, S)]),
             ("BR .+2; RESET", [0o000400, 0o000005], [(6, S)]),
             ("MOV R1,-(SP); MOV (SP)+,R1", [0o010146, 0o012601], [(6, S)]),
             ("MOV (SP)+,R1; MOV R1,-(SP)", [0o012601, 0o010146], [(6, S)]),
             ("MOV R1,(R2); MOV (R2),R1", [0o010112, 0o011201], [(2, B)]),
             ("MOV R1,(R2); INC R1", [0o010112, 0o005201], [(2, B)]),
             ("MOV R1,(R2); TST (R2)", [0o010112, 0o005712], [(2, B)]),
             ("MOV R1,(R2); NOP", [0o010112, 0o000240], [(2, B)]),
             ("MOV R1,(R2); BR .+2", [0o010112, 0o000400], [(2, B)]),
             ("MOV R1,-(SP); ADD R1,R2", [0o010146, 0o060102], [(6, S)]),
             ("CLR (R2); ADD R1,R2", [0o005012, 0o060102], [(2, B)]),
             ("INC (R2); ADD R1,R2", [0o005212, 0o060102], [(2, B)]),
             ("INC (R2); TST (R2)", [0o005212, 0o005712], [(2, B)])]
    g["pairs"] = [fixed_form("pair: " + n, w, setup=st) for n, w, st in pairs]
    g["pairs"].append(fixed_form("pair: JSR PC,@#a; ADD R1,R2; RTS PC; BR .+4",
                                 lambda a: [0o004737, a.pc + 6, 0o000402, 0o060102, 0o000207], setup=[(6, S)]))
    return g


# The data every program starts with, (from, to, word) spans: areas A/B plain data; C/D
# pointers into C'/D'; C'/D' data; trap vectors 4, 10, 14, 20, 30, 34 -> an RTI at
# VEC_HANDLER with PS 340.
FILLS = [(AREA_A - 0o100, AREA_A + 0o100, 0o3), (AREA_B - 0o100, AREA_B + 0o100, 0o3),
         (AREA_C - 0o100, AREA_C + 0o100, AREA_C2), (AREA_D - 0o100, AREA_D + 0o100, AREA_D2),
         (AREA_C2 - 0o100, AREA_C2 + 0o100, 0o3), (AREA_D2 - 0o100, AREA_D2 + 0o100, 0o3)]
FILLS += [(v, v + 2, VEC_HANDLER) for v in (0o4, 0o10, 0o14, 0o20, 0o30, 0o34)]
FILLS += [(v + 2, v + 4, 0o340) for v in (0o4, 0o10, 0o14, 0o20, 0o30, 0o34)]
FILLS += [(VEC_HANDLER, VEC_HANDLER + 2, 0o000002)]
# The console transmitter's vector 064 -> INT_HANDLER: CLR @#177564; RTI.
INT_HANDLER = VEC_HANDLER + 2
FILLS += [(0o64, 0o66, INT_HANDLER), (0o66, 0o70, 0o340)]
FILLS += [(INT_HANDLER + 2 * i, INT_HANDLER + 2 * i + 2, w) for i, w in enumerate((0o005037, 0o177564, 0o000002))]
# RTS R5 for the MARK forms.
RTS5_HANDLER = INT_HANDLER + 6
FILLS += [(RTS5_HANDLER, RTS5_HANDLER + 2, 0o000205)]
FORMS_TXT = os.path.join(ROOT, "crates", "pdp11", "tests", "data", "vm2-forms.txt")


def write_forms(tsv):
    """Writes FORMS_TXT for the core's test (crates/pdp11/tests/vm2_timing.rs): the
    memory layout, then per measured form its clk_f1 figure and the program that measured
    it, alone at CODE (the model's figure does not depend on where the form sits)."""
    byname = {f.name: f for g in groups().values() for f in g}
    out = ["# GENERATED by tools/vm2-timing.py table from tools/vm2-timing.tsv: the K1801VM2",
           "# gate-level model's clk_f1 cycles per form (console-write interval difference),",
           "# and the program, at %o: setup; MARK; F; MARK; F; F; MARK; HALT. Octal." % CODE,
           "# fill FROM TO WORD: memory words FROM..TO hold WORD before the run.",
           "# form NAME<tab>F1<tab>WORDS"]
    for frm, to, v in FILLS:
        out.append(f"fill {frm:o} {to:o} {v:o}")
    n = 0
    for line in open(tsv):
        if not line.strip() or line.startswith("#"):
            continue
        name, f1 = line.split("\t")[:2]
        if name not in byname or name.startswith("pair: "):
            continue
        _, end, words = build_program([byname[name]], words=True)
        out.append(f"form {name}\t{f1}\t" + " ".join(f"{w:o}" for w in words))
        n += 1
    os.makedirs(os.path.dirname(FORMS_TXT), exist_ok=True)
    open(FORMS_TXT, "w").write("\n".join(out) + "\n")
    print(f"wrote {FORMS_TXT}: {n} forms")


def build_program(forms, words=False):
    """The image and, per form, nothing else: results come back in order."""
    img = bytearray(0o40000)

    def put(addr, w):
        struct.pack_into("<H", img, addr, w & 0xFFFF)

    for frm, to, v in FILLS:
        for a in range(frm, to, 2):
            put(a, v)
    a = Asm(CODE)
    for f in forms:
        for reg, val in f.setup:
            a.emit(0o012700 | reg, val)  # MOV #val,Rn
        mark = MARKS[f.mark]
        a.emit(*mark)
        f.emit(a)
        a.emit(*mark)
        f.emit(a)
        f.emit(a)
        a.emit(*mark)
        if a.pc > CODE_END:
            raise ValueError("program too long")
    a.emit(0)  # HALT
    for i, w in enumerate(a.words):
        put(CODE + 2 * i, w)
    if words:
        return img, a.pc, a.words
    return img, a.pc


def chunks(forms):
    """Splits forms into programs that fit the code area."""
    out, cur = [], []
    for f in forms:
        try:
            build_program(cur + [f])
            cur.append(f)
        except ValueError:
            out.append(cur)
            cur = [f]
    if cur:
        out.append(cur)
    return out


def run_model(img, tag):
    sys.path.insert(0, HERE)
    import vm2_model

    work = os.environ.get("VM2_MODEL_WORK", "/tmp/vm2-model")
    os.makedirs(work, exist_ok=True)
    path = os.path.join(work, f"timing-{tag}.bin")
    with open(path, "wb") as fh:
        fh.write(img)
    # VM2_SIM=icarus|verilator (tools/vm2_model.py); Verilator when installed.
    out = vm2_model.run(path, "auto", timeout=3600)
    ticks = [int(m.group(1) or m.group(3)) for m in re.finditer(r"tty cyc=(\d+): (\d+)|MARK \d+ cyc=(\d+)", out)
             if m.group(2) != f"{NOT_A_MARK:06o}"]
    if "Access to halt vector" not in out:
        raise RuntimeError(f"{path}: the model did not reach HALT:\n{out[-2000:]}")
    return ticks


def measure(names):
    g = groups()
    done = {}
    if os.path.exists(TSV):
        for line in open(TSV):
            if line.strip() and not line.startswith("#"):
                done[line.split("\t")[0]] = line
    for gname in names:
        if gname not in g:
            sys.exit(f"vm2-timing: no group {gname!r} (see `list`)")
        forms = [f for f in g[gname] if f.name not in done]
        for n, part in enumerate(chunks(forms)):
            img, end = build_program(part)
            ticks = run_model(img, f"{gname}-{n}")
            if len(ticks) != 3 * len(part):
                raise RuntimeError(f"group {gname} part {n}: {len(ticks)} console writes, "
                                   f"expected {3 * len(part)}")
            with open(TSV, "a") as fh:
                for i, f in enumerate(part):
                    t0, t1, t2 = ticks[3 * i:3 * i + 3]
                    d1, d2 = t1 - t0, t2 - t1
                    fh.write(f"{f.name}\t{d2 - d1}\t{d1}\t{d2}\n")
            print(f"{gname} part {n}: {len(part)} forms", flush=True)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    cmd = sys.argv[1]
    if cmd == "measure":
        measure(sys.argv[2:] or list(groups()))
    elif cmd == "list":
        for k, v in groups().items():
            print(k, len(v))
    elif cmd in ("table", "uknc"):
        sys.path.insert(0, HERE)
        import vm2_table

        if cmd == "table":
            vm2_table.write(TSV, OUT_RS)
            write_forms(TSV)
        else:
            vm2_table.uknc(TSV)
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
