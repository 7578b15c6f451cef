#!/usr/bin/env python3
"""Measures HALT-mode entry and exit on the K1801VM2 gate-level model (../shared/vm2-model),
with a testbench of this project's (tools/vm2_halt_tb.v) that answers the HALT-mode address
space, so that a program runs into HALT mode and back. The model's testbench stops at the
HALT vector fetch; tools/vm2-timing.py measures everything else.

    tools/vm2-halt.py measure      run every scenario on the model (Icarus), write
                                   tools/vm2-halt.tsv (figures) and
                                   crates/pdp11/tests/data/vm2-halt.txt (programs and the
                                   model's output, for crates/pdp11/tests/vm2_halt.rs)
    tools/vm2-halt.py run NAME     one scenario, with the testbench's bus trace
    tools/vm2-halt.py list

The testbench's memory (see tools/vm2_halt_tb.v): USER RAM 000000-037777, HALT-space RAM
140000-177777, the start-up register (the addressless read) 140000 unless a scenario says
otherwise, so the HALT vectors are at 140000 + vector. Power-up reads 140000/140002: PC 1000,
PS 340, USER mode. Marks: a USER write of 177714 prints "MARK V cyc=N", a HALT-space write
of 177714 "HMARK V cyc=N"; a write of 177676 (either space) ends the run; a USER write of
177710 asserts the HALT line until the next HALT-space bus cycle.

Each scenario's program prints marks; a figure is an interval between two marks less the
same program's reference interval (two marks in a row: the mark instruction alone, CLR @#a
or MOV R0,@#a, 15 clk_f1 in every space) and less named instructions between them. Every
HALT vector the scenario does not use leads to a handler that prints the vector (HMARK V)
and ends the run, so an unexpected entry shows in the output.
"""
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MODEL = os.environ.get("VM2_MODEL", os.path.join(ROOT, "..", "shared", "vm2-model"))
if not os.path.isdir(MODEL):
    MODEL = "/work/shared/vm2-model"
WORK = os.path.join(os.environ.get("VM2_MODEL_WORK", "/tmp/vm2-model"), "halt")
TB = os.path.join(HERE, "vm2_halt_tb.v")
TSV = os.path.join(HERE, "vm2-halt.tsv")
DATA = os.path.join(ROOT, "crates", "pdp11", "tests", "data", "vm2-halt.txt")

MARK = [0o005037, 0o177714]  # CLR @#177714: a mark in either space
MARK_R0 = [0o010037, 0o177714]  # MOV R0,@#177714: a mark that prints R0
END = [0o005037, 0o177676]  # CLR @#177676: the end of the run
SP_USER = [0o012706, 0o37000]  # MOV #37000,SP
HALT_HANDLER = 0o150000  # the scenario's HALT-mode code
GENERIC = 0o152000  # per-vector handlers: MOV #V,@#177714; CLR @#177676
# USER vectors 4, 10, 14, 20, 30, 64 -> MARK; RTI here (PS 340); vector 34 (TRAP) -> the RTI.
USER_TRAP = 0o700
NOP = 0o000240
# RCPC; MOV R0,@#177714; RCPS; MOV R0,@#177714: print CPC and CPS.
CPC_CPS = [0o000022] + MARK_R0 + [0o000024] + MARK_R0
NOP_F1 = 6  # tools/vm2-timing.tsv


class Scenario:
    """A program: USER code at 1000; HALT code blocks, each (HALT vectors, words) at
    HALT_HANDLER + 1000 * i; the start-up register; figures (name, interval index, marks
    to subtract, other clk_f1 to subtract, how it was measured)."""

    def __init__(self, name, user, halt=(), sel=0o140000, figures=()):
        self.name, self.user, self.halt, self.sel = name, list(user), list(halt), sel
        self.figures = list(figures)


def images(s):
    """(USER words at 0, HALT words at 140000) as two 8192-word lists."""
    user, halt = [0] * 8192, [0] * 8192

    def put(mem, base, addr, words):
        for i, w in enumerate(words):
            mem[(addr - base) // 2 + i] = w & 0xFFFF

    put(user, 0, 0o1000, s.user)
    for v in (0o4, 0o10, 0o14, 0o20, 0o30, 0o64):
        put(user, 0, v, [USER_TRAP, 0o340])
    put(user, 0, USER_TRAP, MARK + [0o000002])
    put(user, 0, 0o34, [USER_TRAP + 4, 0o340])
    base = s.sel & 0o177400
    put(halt, 0o140000, base, [0o1000, 0o340])
    for v in range(4, 0o400, 4):
        put(halt, 0o140000, base + v, [GENERIC + 4 * v, 0o740])
        put(halt, 0o140000, GENERIC + 4 * v, [0o012737, v, 0o177714] + END)
    for i, (vecs, words) in enumerate(s.halt):
        for v in vecs:
            put(halt, 0o140000, base + v, [HALT_HANDLER + 0o1000 * i, 0o740])
        put(halt, 0o140000, HALT_HANDLER + 0o1000 * i, words)
    return user, halt


# HALT-mode instructions measured as forms between HALT-space marks: HMARK; F; HMARK; F; F;
# HMARK (figure: the second interval less the first), in the HALT handler of one program.
HFORMS = [
    ("NOP", [NOP]),
    ("RSEL", [0o000020]),
    ("RCPC", [0o000022]),
    ("WCPC", [0o000032]),  # R0 = CPC from RCPC: writes it back
    ("RCPS", [0o000024]),
    ("WCPS", [0o000034]),  # R0 = CPS from RCPS
    ("MFUS", [0o000021]),  # R5 -> USER 20000 up
    ("MTUS", [0o000031]),
    ("MOV (R1)+,(R2)+", [0o012122]),  # HALT RAM 160000 -> 161000
]


def hform_code():
    code = [0o012705, 0o20000, 0o012701, 0o160000, 0o012702, 0o161000, 0o012706, 0o37000]
    for _, f in HFORMS:
        code += MARK + f + MARK + f + f + MARK
    return code + [0o000010]


def scenarios():
    ref = SP_USER + MARK + MARK
    back = ref + [0o000000] + MARK + END
    out = [
        Scenario("HALT, START", back, [((0o170,), MARK + [0o000010])],
                 figures=[("HALT", 1, 1, 0, "HALT in USER mode, to the first fetch in HALT mode"),
                          ("START", 2, 1, 0, "START, to the first USER fetch")]),
        Scenario("HALT, STEP", back, [((0o170,), MARK + [0o000014])],
                 figures=[("STEP", 2, 1, 0, "STEP, to the first USER fetch")]),
        # RTI from HALT mode with a USER frame (PS 0, the PC after the HALT) pushed on a
        # HALT-RAM stack: PC < 160000 loads only the PS low byte, so the chip stays in
        # HALT mode, and the fetch at 1016 in HALT space gets no reply.
        Scenario("HALT, RTI", back,
                 [((0o170,), [0o012706, 0o177000, 0o005046, 0o012746, 0o1016] + MARK + [0o000002]),
                  ((0o174, 0o4), MARK + CPC_CPS + END)],
                 figures=[("RTI to a USER PC, fetch bus error", 2, 1, 0,
                           "RTI in HALT mode popping PC 1016 and PS 0, the fetch at 1016 in HALT "
                           "space (no reply), the HALT-mode entry")]),
        # The HALT line, asserted by the write of 177710; the handler prints CPC (RCPC), the
        # USER PC it was taken at, which says how many NOPs ran.
        Scenario("HALT line", ref + [0o005037, 0o177710] + [NOP] * 8 + MARK + END,
                 [((0o170,), MARK + [0o000022] + MARK_R0 + [0o000010])],
                 figures=[("HALT line", 1, 2, "nops", "CLR @#177710 (a mark's figure), the NOPs "
                           "that ran before it was taken (CPC, the second HMARK), the entry")]),
        Scenario("FIS to HALT mode", ref + [0o075001] + MARK + END, [((0o10,), MARK + [0o000010])],
                 figures=[("FIS to HALT mode", 1, 1, 0, "FADD R1 with SEL bit 7 clear, to the "
                           "first fetch in HALT mode")]),
        Scenario("FIS to trap 10", ref + [0o075001] + MARK + END, [], sel=0o140200,
                 figures=[("FIS to trap 10", 1, 1, 0, "FADD R1 with SEL bit 7 set: the USER trap "
                           "10, to its handler's first fetch")]),
        Scenario("bus error in HALT mode", back,
                 [((0o170,), MARK + [0o005737, 0o100000]), ((0o4,), MARK + CPC_CPS + [0o000010])],
                 figures=[("bus error in HALT mode", 2, 1, 0, "TST @#100000 in HALT mode (no "
                           "reply below 140000), its timeout and the HALT vector 4 entry")]),
        Scenario("double bus error", [0o012706, 0o140000] + MARK + MARK + [0o104000] + MARK + END,
                 [((0o174,), MARK + CPC_CPS + [0o000010])],
                 figures=[("EMT, double bus error", 1, 1, 0, "EMT with SP at 140000 (no USER "
                           "memory): the push gets no reply, HALT vector 174")]),
        # A trap instruction in HALT mode: the model pushes CPC and CPS (not the HALT-mode PC
        # and PS) and takes the USER trap; the handler (MARK; RTI at 700) returns to CPC.
        *[Scenario(f"{n} in HALT mode", back, [((0o170,), MARK + [w])],
                   figures=[(f"{n} in HALT mode", 2, 1, 0, f"{n} in HALT mode to the USER handler's first "
                             "fetch (the handler's mark less a mark)")])
          for n, w in (("EMT", 0o104000), ("IOT", 0o000004), ("BPT", 0o000003))],
        Scenario("HALT-mode forms", SP_USER + [0o000000] + MARK + END, [((0o170,), hform_code())]),
    ]
    return {s.name: s for s in out}


def compile_tb():
    os.makedirs(WORK, exist_ok=True)
    vvp = os.path.join(WORK, "vm2_halt_tb.vvp")
    srcs = [os.path.join(MODEL, "rtl", n) for n in ("vm2_qbus.v", "vm2_plm.v", "vm2.v")]
    srcs += [os.path.join(MODEL, "tb", "config.v"), TB]
    if not os.path.exists(vvp) or any(os.path.getmtime(p) > os.path.getmtime(vvp) for p in srcs):
        subprocess.run(["iverilog", "-g2005", "-I", os.path.join(MODEL, "tb"), "-o", vvp, "-s", "vm2_halt_tb"]
                       + srcs, check=True)
    return vvp


def run(s, trace=False, limit=20000):
    """The testbench's output for scenario s."""
    vvp = compile_tb()
    user, halt = images(s)
    tag = re.sub(r"\W+", "-", s.name)
    um, hm = os.path.join(WORK, tag + ".u.mem"), os.path.join(WORK, tag + ".h.mem")
    open(um, "w").write("\n".join("%04x" % w for w in user) + "\n")
    open(hm, "w").write("\n".join("%04x" % w for w in halt) + "\n")
    args = ["nice", "-n", "10", "vvp", "-n", vvp, "+MEM=" + um, "+HMEM=" + hm, f"+SEL={s.sel:o}", f"+LIMIT={limit}"]
    if trace:
        args.append("+TRACE")
    return subprocess.run(args, capture_output=True, text=True, cwd=WORK, timeout=3600).stdout


LINE = re.compile(r"^(H?MARK) (\d+) cyc=(\d+)$")


def marks(out):
    """(kind, value, cycle) per mark line; raises unless the run reached its end."""
    if not re.search(r"^END cyc=", out, re.M):
        raise RuntimeError("the model did not reach the end of the program:\n" + out[-2000:])
    return [(m.group(1), int(m.group(2), 8), int(m.group(3)))
            for m in map(LINE.match, out.splitlines()) if m]


def figures(s, ms):
    """(name, clk_f1, how) for scenario s from its marks."""
    iv = [ms[i + 1][2] - ms[i][2] for i in range(len(ms) - 1)]
    out = []
    if s.name == "HALT-mode forms":
        for i, (name, _) in enumerate(HFORMS):
            d1, d2 = iv[3 * i], iv[3 * i + 1]
            out.append((f"HALT-mode {name}", d2 - d1, "HMARK; F; HMARK; F; F; HMARK in HALT mode"))
        return out
    ref = iv[0]
    for name, i, nmarks, minus, how in s.figures:
        if minus == "nops":
            # The NOPs at 1020 up that ran before the entry: CPC, printed by the second HMARK.
            nops = (ms[3][1] - 0o1020) // 2
            minus = NOP_F1 * nops
            how += f"; {nops} NOP ran, {NOP_F1} clk_f1 each"
        out.append((name, iv[i] - nmarks * ref - minus, how))
    return out


def runs(mem, base):
    """(address, words) for each stretch of the memory between runs of zero words."""
    out, i = [], 0
    while i < len(mem):
        if mem[i] == 0:
            i += 1
            continue
        j = i
        while j < len(mem) and any(mem[j:j + 4]):
            j += 1
        while mem[j - 1] == 0:
            j -= 1
        out.append((base + 2 * i, mem[i:j]))
        i = j
    return out


def measure():
    lines = ["# GENERATED by tools/vm2-halt.py measure: HALT-mode scenarios on the K1801VM2",
             "# gate-level model (tools/vm2_halt_tb.v on Icarus), replayed on the core by",
             "# crates/pdp11/tests/vm2_halt.rs. Per scenario: the start-up register (sel), the",
             "# memory before the run (user/halt ADDR WORDS: USER space and HALT space; all else",
             "# 0), the model's output lines quoted (model), the figures derived (figure NAME",
             "# CLK_F1). Octal but for cycles.",
             ]
    tsv = ["# GENERATED by tools/vm2-halt.py measure: figure<TAB>clk_f1<TAB>how"]
    for s in scenarios().values():
        out = run(s)
        ms = marks(out)
        user, halt = images(s)
        lines.append(f"scenario {s.name}")
        lines.append(f"sel {s.sel:o}")
        for space, mem, base in (("user", user, 0), ("halt", halt, 0o140000)):
            for addr, words in runs(mem, base):
                lines.append(f"{space} {addr:o} " + " ".join(f"{w:o}" for w in words))
        for ln in out.splitlines():
            if LINE.match(ln) or ln.startswith("END "):
                lines.append("model " + ln)
        for name, f1, how in figures(s, ms):
            lines.append(f"figure {name}\t{f1}")
            tsv.append(f"{name}\t{f1}\t{how}")
            print(f"{name}: {f1}  ({how})", flush=True)
    os.makedirs(os.path.dirname(DATA), exist_ok=True)
    open(DATA, "w").write("\n".join(lines) + "\n")
    open(TSV, "w").write("\n".join(tsv) + "\n")
    print(f"wrote {DATA} and {TSV}")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    cmd = sys.argv[1]
    if cmd == "measure":
        measure()
    elif cmd == "list":
        for n in scenarios():
            print(n)
    elif cmd == "run" and len(sys.argv) == 3:
        s = scenarios().get(sys.argv[2])
        if s is None:
            sys.exit(f"vm2-halt: no scenario {sys.argv[2]!r} (see `list`)")
        print(run(s, trace=True), end="")
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
