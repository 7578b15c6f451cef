#!/usr/bin/env python3
"""Differential test of the core against the K1801VM2 gate-level model (../shared/vm2-model).

    tools/vm2-diff.py run [--seed S] [--batches N]   random batches on both, compare
    tools/vm2-diff.py record [--seed S] [--batches N] re-record the cargo test's fixed set
                                                     (crates/pdp11/tests/data/vm2-diff.txt)
    tools/vm2-diff.py check [--seed S] [--batches N]  the batches on Icarus and on Verilator:
                                                     the two simulators must agree
    tools/vm2-diff.py analyse [--seed S] [--batches N] [--quiet]  the intervals that differ by
                                                     2 clk_f1 or more, by the instruction forms
                                                     (and pairs) the core ran in them

`--sim icarus|verilator|auto` picks the simulator of the model (tools/vm2_model.py: the
Verilator build of the same RTL runs a 79-sequence batch in about a second, Icarus in
several minutes); `auto` (the default) is Verilator when it is installed.

Each batch is one 16 KB image holding many random instruction sequences. Before each
sequence the program reloads a 16-word data area from a template, the registers and the
flags; after it, it writes R0-R5, SP, the PS (MFPS) and a checksum of the data area to
the model's 7-segment register 177714 (one "MARK value cyc=N" line each on the model). Trap
handlers write their vector and the PC they saved. The model and the core
(`cargo run -p pdp11 --example vm2_run`) run the same image; the tool compares the MARK
values (registers, flags, memory, trap order) and, per sequence, the clk_f1 cycles between
the marks that open and close it (zero wait states on both).

Sequences are built so that they cannot overwrite their own code: R0-R2 are data
registers (register mode only; PC and SP may be their source), R3 and R5 point into the
data area (modes (R), (R)+, -(R), X(R), and byte forms that make them odd), R4 points into
a pointer table that points into the data area (the deferred modes), PC modes address the
data area and the table, SP is an operand in modes (SP), (SP)+, -(SP) and X(SP) (byte
forms step it by 2) and is used by JSR/RTS, push/pop pairs, traps and RTT. Odd cases: odd
addresses (byte autoincrement, odd index words and pointers: word accesses there trap to
4), a bus error (TST @#160000), MUL/DIV/ASH/ASHC edge operands, DIV on an odd register,
MTPS/MFPS, RTT with T set, EMT/TRAP/IOT/BPT and a reserved instruction, traps taken with T
set (a trap inside a trap), JSR R1 and JSR PC in several modes with RTS, JMP, MARK (run
from the stack as the PDP-11 calling convention does), RESET, and WAIT woken by the
console transmitter's interrupt (vector 064: the testbench's transmitter is busy for 256
clocks after a write to 177566 and interrupts when it becomes ready with 177564 bit 6 set;
the handler clears the enable).

Run the model at `nice -n 10`, one instance at a time.

Measured on this 2-core machine shared with other jobs: Icarus ran a 79-sequence batch in
10 minutes (4 minutes of CPU), 8 sequences per minute; the Verilator build runs 50 batches
(3843 sequences) in 144 s with the core's runs, about 1600 sequences per minute (one
build of the model first: about a minute). Seeds 1000-1049 (3843 sequences): every value
agrees; of the 39286 intervals inside sequences 37404 agreed exactly, 1669 differed by
one clk_f1 cycle, 213 by 2-5; with RTS PC at 14 (measured after a register instruction)
37910, 1249 and 127. `analyse` places those on the forms the core ran in them; what is
left over is in crates/pdp11/src/timing_vm2.rs's module docs (pairs the model overlaps or
stretches, e.g. a read-modify-write before RESET, 4 clk_f1 less than the sum of the two
forms), and the 16-word reload loop between sequences.
"""
import argparse
import collections
import os
import random
import re
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import vm2_model  # noqa: E402
RECORD = os.path.join(ROOT, "crates", "pdp11", "tests", "data", "vm2-diff.txt")

MARK = 0o177714
TTY = 0o177566
CODE = 0o1000
CODE_END = 0o26000
SUB = 0o26000  # JSR target: ADD R0,R1; RTS PC
SUB_R1 = 0o26010  # JSR R1 target: INC R2; RTS R1
SUB_R5 = 0o26020  # the MARK call's target: RTS R5
HANDLERS = 0o26100
DATA = 0o30000  # 16 words, reloaded per sequence from TEMPLATE
TEMPLATE = 0o30400
PTRS = 0o31000  # 64 words of pointers into DATA (R4, @ modes), never written
STACK = 0o37000
VECTORS = (0o4, 0o10, 0o14, 0o20, 0o30, 0o34)
TTY_VECTOR = 0o64
COVER = collections.Counter()  # forms emitted: (group, source mode, destination mode)
MODE_NAMES = ["R", "(R)", "(R)+", "@(R)+", "-(R)", "@-(R)", "X(R)", "@X(R)"]


def mode_name(field):
    """The operand mode of a 6-bit field, with PC and SP forms told apart."""
    m, r = field >> 3, field & 7
    if r == 7:
        return {2: "#n", 3: "@#a", 6: "rel", 7: "@rel", 0: "PC"}.get(m, MODE_NAMES[m] + "PC")
    return MODE_NAMES[m].replace("R", "SP") if r == 6 else MODE_NAMES[m]
EDGE = [0, 1, 0o177777, 0o100000, 0o77777, 0o100001, 0o177776, 2, 0o40000]


class Seq:
    def __init__(self, org):
        self.org = org
        self.w = []

    @property
    def pc(self):
        return self.org + 2 * len(self.w)

    def emit(self, *ws):
        self.w.extend(x & 0xFFFF for x in ws)


def operand(rng, a, byte, dest):
    """A random operand: (6-bit field, function emitting its extra word at a.pc or None)."""
    kind = rng.choice(["reg"] * 4 + ["ptr"] * 4 + ["def"] * 2 + ["pc"] * 2 + ["sp"])
    if kind == "reg":
        if not dest and rng.random() < 0.1:
            return rng.choice([6, 7]), None  # SP or PC as a source register
        return rng.randrange(3), None
    if kind == "sp":
        m = rng.choice([1, 2, 4, 6] if dest else [1, 2, 4, 6])
        if m == 6:
            x = rng.randrange(0, 4) * 2
            return 0o66, (lambda pc: x)
        return (m << 3) | 6, None
    if kind == "ptr":
        r = rng.choice([3, 5])
        m = rng.choice([1, 2, 4, 6])
        if m == 6:
            x = rng.randrange(-8, 8) * 2 + (rng.random() < 0.1)
            return 0o60 | r, (lambda pc: x)
        return (m << 3) | r, None
    if kind == "def":
        m = rng.choice([3, 5, 7])
        if m == 7:
            x = rng.randrange(-16, 16) * 2
            return 0o74, (lambda pc: x)
        return (m << 3) | 4, None
    m = rng.choice(["imm", "abs", "rel", "@rel"] if not dest else ["abs", "rel", "@rel"])
    if m == "imm":
        v = rng.choice(EDGE + [rng.randrange(0o200000)])
        return 0o27, (lambda pc: v)
    target = DATA + rng.randrange(16) * 2 + (byte and rng.random() < 0.3)
    if m == "abs":
        return 0o37, (lambda pc: target)
    if m == "rel":
        return 0o67, (lambda pc: target - (pc + 2))
    ptr = PTRS + 64 + rng.randrange(-16, 16) * 2
    return 0o77, (lambda pc: ptr - (pc + 2))


DOUBLE = [0o010000, 0o020000, 0o030000, 0o040000, 0o050000, 0o060000, 0o110000, 0o120000,
          0o130000, 0o140000, 0o150000, 0o160000]
SINGLE = [0o005000 + 0o100 * i for i in range(8)] + [0o006000 + 0o100 * i for i in range(4)] \
    + [0o000300, 0o006700, 0o106400, 0o106700] + [0o105000 + 0o100 * i for i in range(8)] \
    + [0o106000 + 0o100 * i for i in range(4)]
BRANCHES = [0o000400, 0o001000, 0o001400, 0o002000, 0o002400, 0o003000, 0o003400, 0o100000,
            0o100400, 0o101000, 0o101400, 0o102000, 0o102400, 0o103000, 0o103400]


def instruction(rng, a):
    """Emits one random instruction (or a small fixed group) at a.pc."""
    k = rng.random()

    def with_ops(word, ops):
        if word & 0o070000 and word & 0o070000 != 0o070000:
            COVER[(f"{word >> 12:o}", mode_name((word >> 6) & 0o77), mode_name(word & 0o77))] += 1
        else:
            COVER[(f"{word >> 6:o}", "", mode_name(word & 0o77))] += 1
        a.emit(word)
        for f in ops:
            if f:
                a.emit(f(a.pc))

    if k < 0.35:
        op = rng.choice(DOUBLE)
        byte = op & 0o100000 != 0 and op != 0o160000
        s, sf = operand(rng, a, byte, False)
        d, df = operand(rng, a, byte, True)
        with_ops(op | (s << 6) | d, [sf, df])
    elif k < 0.6:
        op = rng.choice(SINGLE)
        byte = op & 0o100000 != 0
        d, df = operand(rng, a, byte, True)
        if op == 0o106400 and rng.random() < 0.7:  # MTPS #n
            with_ops(op | 0o27, [lambda pc, v=rng.randrange(0o400): v])
        else:
            with_ops(op | d, [df])
    elif k < 0.72:
        op = rng.choice([0o070000, 0o071000, 0o072000, 0o073000])
        reg = rng.choice([0, 0, 1])  # the pair R0:R1, or odd R1 alone
        if rng.random() < 0.5:
            v = rng.choice(EDGE + [0o37, 0o40, 0o41, 0o77, 0o20, 0o17, rng.randrange(0o200000)])
            with_ops(op | (reg << 6) | 0o27, [lambda pc: v])
        else:
            d, df = operand(rng, a, False, False)
            with_ops(op | (reg << 6) | d, [df])
    elif k < 0.76:
        d, df = operand(rng, a, False, True)
        with_ops(0o074000 | (rng.randrange(3) << 6) | d, [df])
    elif k < 0.84:
        # Bxx over one one-word instruction.
        b = rng.choice(BRANCHES)
        a.emit(b | 1, 0o005200 | rng.randrange(3))
        COVER[(f"branch {b:06o}", "", "")] += 1
    elif k < 0.86:
        # A short SOB loop on R2.
        a.emit(0o012702, rng.randrange(1, 4), 0o060001, 0o077202)
        COVER[("SOB", "", "")] += 1
    elif k < 0.88:
        a.emit(0o004737, SUB)  # JSR PC,@#SUB
        COVER[("JSR", "PC", "abs")] += 1
    elif k < 0.9:
        a.emit(0o010046 | (rng.randrange(3) << 6), 0o012600 | rng.randrange(3))  # push, pop
        COVER[("push/pop", "", "")] += 1
    elif k < 0.92:
        t = rng.choice([0o104000 | rng.randrange(0o400), 0o104400 | rng.randrange(0o400),
                        0o000004, 0o000003, 0o000007, 0o000100 | rng.randrange(3)])
        a.emit(t)
        COVER[({0o104: "EMT/TRAP", 0o0: "IOT/BPT/reserved", 0o1: "JMP R"}.get(t >> 9 if t >> 9 == 0o104 else t >> 6, "IOT/BPT/reserved"), "", "")] += 1
    elif k < 0.93:
        a.emit(0o005737, 0o160000)  # TST @#160000: bus error
        COVER[("bus error", "", "")] += 1
    elif k < 0.95:
        # RTT (or RTI) to the next instruction with T set: one trace trap after it.
        ps = 0o20 | rng.randrange(0o20)
        op = rng.choice([0o000006, 0o000002])
        a.emit(0o012746, ps, 0o012746, a.pc + 10, op)
        a.emit(0o005200 | rng.randrange(3))
        COVER[("RTT with T" if op == 6 else "RTI with T", "", "")] += 1
    elif k < 0.955:
        # RTI to an EMT with T set: the EMT's trap and the trace trap (a trap inside a trap).
        a.emit(0o012746, 0o20, 0o012746, a.pc + 10, 0o000002, 0o104000 | rng.randrange(0o400))
        COVER[("EMT under T", "", "")] += 1
    elif k < 0.965:
        # JSR R1 or JSR PC through @#a, rel or (R) with R2 holding the address, then RTS.
        reg, target = rng.choice([(1, SUB_R1), (7, SUB)])
        m = rng.choice(["abs", "rel", "reg"])
        if m == "abs":
            a.emit(0o004037 | (reg << 6), target)
        elif m == "rel":
            a.emit(0o004067 | (reg << 6))
            a.emit(target - (a.pc + 2))
        else:
            a.emit(0o012702, target, 0o004012 | (reg << 6))
        COVER[("JSR", "R" if reg == 1 else "PC", m)] += 1
    elif k < 0.97:
        # JMP to the next instruction, absolute or relative.
        if rng.random() < 0.5:
            a.emit(0o000137, a.pc + 4)
        else:
            a.emit(0o000167, 0)
        COVER[("JMP", "", "")] += 1
    elif k < 0.975:
        # MARK N the way a caller uses it: push R5, N arguments, MARK N; MOV SP,R5;
        # JSR PC to RTS R5, which runs the MARK on the stack; it returns with R5 restored.
        n = rng.randrange(4)
        a.emit(0o010546)
        for _ in range(n):
            a.emit(0o012746, rng.randrange(0o200000))
        a.emit(0o012746, 0o006400 | n, 0o010605, 0o004737, SUB_R5)
        COVER[("MARK", str(n), "")] += 1
    elif k < 0.98:
        a.emit(0o000005)  # RESET
        COVER[("RESET", "", "")] += 1
    elif k < 0.985:
        # WAIT woken by the console: a delay (SOB R2,. 14 times: 168 clk_f1) lets the
        # transmitter become ready (at most 128 clk_f1 after the opener's write or a WAIT
        # form's before), a write makes it busy, the enable is set while it is busy, WAIT;
        # it interrupts when it becomes ready (the flags are set with bit 7 clear first:
        # MTPS before may have masked interrupts). Polling the ready flag instead would
        # make the figure depend on the poll loop's phase against it (up to an iteration).
        a.emit(0o106427, rng.randrange(0o20), 0o012702, 14, 0o077201,
               0o012737, rng.randrange(2, 0o200), TTY, 0o012737, 0o100, 0o177564, 0o000001)
        COVER[("WAIT", "", "")] += 1
    else:
        a.emit(0o000240 | rng.randrange(0o40))  # NOP, CCC, SCC and the rest
        COVER[("NOP/CCC/SCC", "", "")] += 1


def sequence(rng, a):
    """One sequence: reload, random body, dump. Returns (start, end) marks' positions."""
    # Reload DATA from TEMPLATE (16 words) with R0/R1/R2, then the registers and flags.
    a.emit(0o012700, TEMPLATE, 0o012701, DATA, 0o012702, 16, 0o012021, 0o077202)
    a.emit(0o012706, STACK)
    for r, v in ((0, rng.choice(EDGE + [rng.randrange(0o200000)])),
                 (1, rng.choice(EDGE + [rng.randrange(0o200000)])),
                 (2, rng.choice(EDGE + [rng.randrange(0o200000)])),
                 (3, DATA + 8 + 2 * rng.randrange(8)), (4, PTRS + 64), (5, DATA + 2 * rng.randrange(8))):
        a.emit(0o012700 | r, v)
    a.emit(0o106427, rng.randrange(0o20))  # MTPS #flags
    a.emit(0o012737, 0o1, TTY)  # MOV #1,@#177566: the sequence starts (a "tty" line)
    for _ in range(rng.randrange(4, 14)):
        instruction(rng, a)
    # Dump: MFPS first (before anything changes the flags), then the registers.
    a.emit(0o106746)  # MFPS -(SP)
    for r in range(7):
        a.emit(0o010037 | (r << 6), MARK)  # MOV Rn,@#MARK
    a.emit(0o012637, MARK)  # MOV (SP)+,@#MARK: the PS byte
    # Checksum of DATA: R0 = sum with end-around carry.
    a.emit(0o012701, DATA, 0o012702, 16, 0o005000, 0o062100, 0o005500, 0o077203)
    a.emit(0o010037, MARK)


BOUNDS = []  # (first, end) address of each sequence of the last image built


def image(seed, count=None):
    BOUNDS.clear()
    rng = random.Random(seed)
    img = bytearray(0o40000)

    def put(addr, w):
        struct.pack_into("<H", img, addr, w & 0xFFFF)

    for i in range(16):
        put(TEMPLATE + 2 * i, rng.choice(EDGE + [rng.randrange(0o200000)] * 3))
    for i in range(64):
        put(PTRS + 2 * i, DATA + 2 * rng.randrange(16) + (rng.random() < 0.05))
    for i, w in enumerate([0o060001, 0o000207]):
        put(SUB + 2 * i, w)
    for i, w in enumerate([0o005202, 0o000201]):
        put(SUB_R1 + 2 * i, w)
    put(SUB_R5, 0o000205)
    # Handlers: MOV #vector,@#MARK; MOV (SP),@#MARK; BIC #20,2(SP) (one trace trap, not
    # forever); RTI.
    h = HANDLERS
    for v in VECTORS:
        put(v, h)
        put(v + 2, 0o340)
        for w in (0o012737, v, MARK, 0o011637, MARK, 0o042766, 0o20, 2, 0o000002):
            put(h, w)
            h += 2
    # The console's vector: MOV #64,@#MARK; MOV (SP),@#MARK; CLR @#177564; RTI.
    put(TTY_VECTOR, h)
    put(TTY_VECTOR + 2, 0o340)
    for w in (0o012737, TTY_VECTOR, MARK, 0o011637, MARK, 0o005037, 0o177564, 0o000002):
        put(h, w)
        h += 2
    a = Seq(CODE)
    n = 0
    while True:
        trial = Seq(a.pc)
        state = rng.getstate()
        sequence(rng, trial)
        if trial.pc + 8 > CODE_END or (count is not None and n >= count):
            rng.setstate(state)
            break
        a.emit(*trial.w)
        BOUNDS.append((trial.org, trial.pc))
        n += 1
    a.emit(0o012737, 0, 0o177676)  # MOV #0,@#177676: end of run
    for i, w in enumerate(a.w):
        put(CODE + 2 * i, w)
    return bytes(img), n


LINE = re.compile(r"^(?:MARK (\d+) cyc=(\d+)|tty cyc=(\d+): (\d+))")


def marks(text):
    """(is_tty, value, cycle) per MARK and tty line."""
    out = []
    for m in map(LINE.match, text.splitlines()):
        if m and m.group(1):
            out.append((False, int(m.group(1), 8), int(m.group(2))))
        elif m:
            out.append((True, int(m.group(4), 8), int(m.group(3))))
    return out


CORE = None


def run_core(path, trace=False):
    """The core's output for the image (vm2_run); with trace, an `I CYC PC TEXT` line
    before each instruction too."""
    global CORE
    if CORE is None:
        subprocess.run(["cargo", "build", "-q", "--release", "-p", "pdp11", "--example", "vm2_run"], cwd=ROOT,
                       check=True)
        target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
        CORE = os.path.join(target, "release", "examples", "vm2_run")
    env = dict(os.environ, VM2_TRACE="1") if trace else None
    return subprocess.run([CORE, path], capture_output=True, text=True, check=True, env=env).stdout


def form(text):
    """An instruction's form from its disassembly: numbers become n, R0-R5 become R."""
    t = re.sub(r"\b[0-7]{6}\b", "n", text)
    return re.sub(r"\bR[0-5]\b", "R", t)


def analyse(seeds, sim, work, show):
    """The body intervals that differ from the model by 2 clk_f1 or more, placed on the
    instructions the core ran in them: per form (and per pair of consecutive forms), the
    intervals it occurs in that differ against all it occurs in, and the mean signed
    difference (model - core) of the differing ones."""
    rows = []
    every = collections.Counter()
    for seed in seeds:
        img, _ = image(seed, None)
        path = os.path.join(work, f"batch-{seed}-None.bin")
        if not os.path.exists(path) or open(path, "rb").read() != img:
            open(path, "wb").write(img)
        model, _ = model_output(path, img, sim)
        core = run_core(path, trace=True)
        trace = [(int(m.group(1)), m.group(2)) for m in re.finditer(r"^I (\d+) [0-7]+ (.*)$", core, re.M)]
        starts = [c for c, _ in trace]
        ms, cs = split(marks(model)), split(marks(core))
        import bisect
        for i, (m, c) in enumerate(zip(ms, cs)):
            if [v for v, _ in m] != [v for v, _ in c]:
                continue
            for j in range(1, len(m)):
                dm, dc = m[j][1] - m[j - 1][1], c[j][1] - c[j - 1][1]
                lo, hi = bisect.bisect_left(starts, c[j - 1][1]), bisect.bisect_left(starts, c[j][1])
                forms = [form(t) for _, t in trace[lo:hi]]
                keys = set(forms) | {a + " ; " + b for a, b in zip(forms, forms[1:])}
                every.update(keys)
                if abs(dm - dc) >= 2:
                    rows.append((seed, i, j, dm, dc, forms, keys))
    print(f"{len(rows)} body intervals differ by 2 clk_f1 or more")
    bad = collections.Counter()
    signed = collections.defaultdict(list)
    for r in rows:
        for k in r[6]:
            bad[k] += 1
            signed[k].append(r[3] - r[4])
    ranked = sorted(bad, key=lambda k: (-bad[k] / every[k], -bad[k]))
    print("form or pair: differing intervals / all intervals it occurs in; mean model - core")
    for k in ranked[:show]:
        if bad[k] >= 3:
            print(f"  {bad[k]:4d} / {every[k]:5d}  {sum(signed[k]) / len(signed[k]):+.1f}  {k}")
    return rows


def split(ms):
    """Per sequence: (value, cycle) from its tty opener up to the next."""
    seqs = []
    for tty, v, c in ms:
        if tty and v == 1:  # the opener (the WAIT form writes other values)
            seqs.append([])
        if seqs:
            seqs[-1].append((v, c))
    return seqs


SPREAD = collections.Counter()  # |model - core| clk_f1 per interval (9: 9 or more)


def compare(model, core):
    """Differences as text lines; cycle differences counted separately."""
    diffs, cyc = [], []
    ms, cs = split(marks(model)), split(marks(core))
    if len(ms) != len(cs):
        diffs.append(f"sequences: model {len(ms)}, core {len(cs)}")
    for i, (m, c) in enumerate(zip(ms, cs)):
        mv, cv = [v for v, _ in m], [v for v, _ in c]
        if mv != cv:
            diffs.append(f"sequence {i}: model " + " ".join(f"{v:06o}" for v in mv))
            diffs.append(f"sequence {i}: core  " + " ".join(f"{v:06o}" for v in cv))
            continue
        # Intervals within the sequence and from its last line to the next opener (the
        # same slack as tests/vm2_diff.rs: 1 + 3%, for overlaps the core does not model).
        nxt = ms[i + 1][:1] if i + 1 < len(ms) and i + 1 < len(cs) else []
        nxc = cs[i + 1][:1] if nxt else []
        mm, cc = m + nxt, c + nxc
        for j in range(1, len(mm)):
            dm, dc = mm[j][1] - mm[j - 1][1], cc[j][1] - cc[j - 1][1]
            # The interval from a sequence's last line to the next opener is the checksum
            # and reload frame (its copy loop is the overlap the core does not model).
            SPREAD[("frame" if j == len(m) else "body", min(abs(dm - dc), 9))] += 1
            if abs(dm - dc) > 1 + dm * 3 // 100:
                cyc.append((i, j, dm, dc))
    return diffs, cyc


def model_output(path, img, sim):
    """The model's output for the image at path, cached beside it per simulator (`record`
    after `run` needs no second model run)."""
    cache = f"{path}.{sim}.txt"
    if os.path.exists(cache) and open(cache + ".img", "rb").read() == img:
        return open(cache).read(), False
    model = vm2_model.run(path, sim)
    open(cache, "w").write(model)
    open(cache + ".img", "wb").write(img)
    return model, True


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cmd", choices=["run", "record", "check", "show", "analyse"])
    ap.add_argument("--seq", type=int, default=0, help="show: the sequence's index in the batch")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--batches", type=int, default=1)
    ap.add_argument("--count", type=int, default=None, help="sequences per batch (default: fill)")
    ap.add_argument("--sim", default="auto", choices=["auto", "icarus", "verilator"])
    ap.add_argument("--quiet", action="store_true", help="one line per batch only when it differs")
    args = ap.parse_args()
    sim = vm2_model.which(args.sim)
    work = os.environ.get("VM2_DIFF_WORK", "/tmp/vm2-diff")
    os.makedirs(work, exist_ok=True)
    total = bad = badcyc = instrs = 0
    t_model = t_core = 0.0
    t_start = time.time()
    recorded = []
    if args.cmd == "analyse":
        rows = analyse(range(args.seed, args.seed + args.batches), sim, work, 60)
        if not args.quiet:
            for seed, i, j, dm, dc, forms, _ in rows:
                print(f"seed {seed} sequence {i} line {j}: model {dm}, core {dc}: " + " / ".join(forms))
        return
    for b in range(args.batches):
        seed = args.seed + b
        img, n = image(seed, args.count)
        path = os.path.join(work, f"batch-{seed}-{args.count}.bin")
        if not os.path.exists(path) or open(path, "rb").read() != img:
            open(path, "wb").write(img)
        if args.cmd == "show":
            first, end = BOUNDS[args.seq]
            words = struct.unpack_from(f"<{(end - first) // 2}H", img, first)
            print(f"seed {seed} sequence {args.seq} at {first:06o}:")
            for i in range(0, len(words), 8):
                print(f"  {first + 2 * i:06o}: " + " ".join(f"{w:06o}" for w in words[i:i + 8]))
            for name, text in (("model", model_output(path, img, sim)[0]), ("core", run_core(path))):
                seq = split(marks(text))[args.seq]
                print(f"  {name}: " + " ".join(f"{v:06o}@{c}" for v, c in seq))
            return
        if args.cmd == "check":
            t0 = time.time()
            d = vm2_model.check(path)
            t_model += time.time() - t0
            total += n
            bad += bool(d)
            print(f"seed {seed}: {n} sequences: Icarus and Verilator " + ("differ:" if d else "agree"), flush=True)
            for line in d[:10]:
                print("  " + line)
            continue
        t0 = time.time()
        model, _ = model_output(path, img, sim)
        t_model += time.time() - t0
        if "Access to shadow register" not in model:
            print(f"seed {seed}: the model did not finish:\n{model[-1500:]}")
            bad += 1
            continue
        t0 = time.time()
        core = run_core(path)
        t_core += time.time() - t0
        diffs, cyc = compare(model, core)
        total += n
        bad += len(diffs) // 2
        badcyc += len(cyc)
        if not args.quiet or diffs or cyc:
            print(f"seed {seed}: {n} sequences, {len(diffs) // 2} differ, {len(cyc)} mark intervals "
                  f"differ in cycles by more than 1 + 3%", flush=True)
        for d in diffs[:20]:
            print("  " + d)
        for i, j, dm, dc in cyc[:10]:
            print(f"  sequence {i}, mark {j}: model {dm} clk_f1, core {dc}")
        if args.cmd == "record":
            recorded.append((seed, n, [ln.split(" t=")[0] for ln in model.splitlines() if LINE.match(ln)]))
    wall = time.time() - t_start
    if args.cmd == "check":
        print(f"total: {total} sequences in {args.batches} batches; {bad} batches differ between the simulators")
        sys.exit(1 if bad else 0)
    groups = collections.Counter(k[0] for k in COVER)
    print(f"total: {total} sequences; {bad} differ in values; {badcyc} intervals differ in cycles")
    print(f"forms: {sum(COVER.values())} instructions generated, {len(COVER)} distinct (opcode, source mode, "
          f"destination mode) forms in {len(groups)} opcode groups")
    for part in ("body", "frame"):
        ks = sorted(k for p, k in SPREAD if p == part)
        n_int = sum(SPREAD[(part, k)] for k in ks)
        print(f"cycles, {part}: {n_int} intervals between output lines; |model - core| in clk_f1: " +
              ", ".join(f"{k if k < 9 else '>=9'}: {SPREAD[(part, k)]}" for k in ks))
    print(f"time: {wall:.1f} s wall ({t_model:.1f} s model on {sim}, {t_core:.1f} s core): "
          f"{total * 60 / max(wall, 1e-9):.0f} sequences per minute")
    if args.cmd == "record":
        out = ["# GENERATED by tools/vm2-diff.py record: random sequences (the tool's docs) run on",
               f"# the K1801VM2 gate-level model ({sim} build, tools/vm2_model.py); its MARK and",
               "# tty lines quoted as it printed them.",
               "# batch SEED COUNT, then the model's lines; the image the batch ran is",
               "# vm2-diff-SEED.bin beside this file (crates/pdp11/tests/vm2_diff.rs runs it)."]
        for seed, n, lines in recorded:
            out.append(f"batch {seed} {n}")
            out.extend(lines)
            img, _ = image(seed, args.count)
            open(os.path.join(os.path.dirname(RECORD), f"vm2-diff-{seed}.bin"), "wb").write(img)
        open(RECORD, "w").write("\n".join(out) + "\n")
        print(f"wrote {RECORD}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
