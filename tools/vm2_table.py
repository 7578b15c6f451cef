"""Writes crates/pdp11/src/timing_vm2.rs from tools/vm2-timing.tsv (see vm2-timing.py).

Each table entry is a measured form (clk_f1 cycles). Entries the model could not give
directly are derived from measured ones by difference, and say so in the generated file.
"""

MODES = ["R", "(R)", "(R)+", "@(R)+", "-(R)", "@-(R)", "X(R)", "@X(R)", "#n", "@#a", "rel", "@rel"]
DOUBLE = ["MOV", "CMP", "BIT", "BIC", "BIS", "ADD", "MOVB", "CMPB", "BITB", "BICB", "BISB", "SUB"]
SINGLE = ["CLR", "COM", "INC", "DEC", "NEG", "ADC", "SBC", "TST", "ROR", "ROL", "ASR", "ASL",
          "SWAB", "SXT", "MTPS", "MFPS", "CLRB", "COMB", "INCB", "DECB", "NEGB", "ADCB", "SBCB",
          "TSTB", "RORB", "ROLB", "ASRB", "ASLB"]


# Classes whose figures the table may take from a measured class of the same shape (the
# same bus transfers: a read-only destination, a read-modify-write one, a byte RMW one),
# when not every form of theirs was measured. The measured forms must agree.
SIBLING = {"BIT": "CMP", "CMPB": "CMP", "BITB": "CMP", "BIC": "ADD", "BIS": "ADD",
           "SUB": "ADD", "BICB": "MOVB", "BISB": "MOVB",
           "COM": "INC", "DEC": "INC", "NEG": "INC", "ADC": "INC", "SBC": "INC", "ROR": "INC",
           "ROL": "INC", "ASR": "INC", "ASL": "INC", "SWAB": "INC", "SXT": "CLR",
           "CLRB": "INC", "COMB": "INC", "INCB": "INC", "DECB": "INC", "NEGB": "INC",
           "ADCB": "INC", "SBCB": "INC", "TSTB": "TST", "RORB": "INC", "ROLB": "INC",
           "ASRB": "INC", "ASLB": "INC"}


# A byte instruction with an immediate source (#n) costs more than the word form (the
# model: MOVB #n,dst against ADD #n,dst; CMPB, BITB #n against CMP): the extra is added
# when a byte class takes a word sibling's #n figures.
BYTE_WORD_SIBLINGS = {"CMPB", "BITB"}


def byte_imm_extra(t):
    return t["MOVB #n,R"] - t["ADD #n,R"]


def value(t, c, form):
    """The figure of form `c form`: measured, or the sibling's."""
    name = f"{c} {form}"
    if name in t:
        return t[name]
    sib = f"{SIBLING.get(c, '?')} {form}"
    if sib not in t:
        raise SystemExit(f"vm2_table: form {name!r} not measured, nor its sibling {sib!r}")
    extra = byte_imm_extra(t) if c in BYTE_WORD_SIBLINGS and form.startswith("#n,") else 0
    return t[sib] + extra


def filled(t, c, forms, notes):
    """'' when every form of class c was measured, else a note naming the sibling; the
    measured forms that disagree with the sibling go into notes."""
    have = [f for f in forms if f"{c} {f}" in t]
    if len(have) == len(forms):
        return ""
    sib = SIBLING.get(c)
    if sib is None:
        raise SystemExit(f"vm2_table: class {c}: {len(forms) - len(have)} forms not measured")
    def predicted(f):
        extra = byte_imm_extra(t) if c in BYTE_WORD_SIBLINGS and f.startswith("#n,") else 0
        return t[f"{sib} {f}"] + extra

    bad = [f for f in have if f"{sib} {f}" in t and t[f"{c} {f}"] != predicted(f)]
    for f in bad:
        notes.append(f"{c} {f}: {t[c + ' ' + f]}, predicted from {sib}'s {predicted(f)} (the measured figure is used)")
    how = f"{sib}'s" + (" (+ the byte #n extra)" if c in BYTE_WORD_SIBLINGS else "")
    return f" ({len(have)} of {len(forms)} forms measured, {len(have) - len(bad)} as predicted; the rest {how})"


def load(tsv):
    t = {}
    for line in open(tsv):
        if line.strip() and not line.startswith("#"):
            name, cyc = line.rstrip("\n").split("\t")[:2]
            t[name] = int(cyc)
    return t


# The module docs' account of where a sequence costs other than the sum of its forms
# (tools/vm2-diff.py analyse places the differing intervals on the forms they ran; the pairs
# were then measured on the model: tools/vm2-timing.py's group `pairs`).
SEQUENCE_DOC = """

# Sequences: what the sum of the forms misses

Each figure is a form run after a copy of itself. In a sequence the chip overlaps the end
of one instruction with the start of the next, and a few neighbours cost other than their
sum. The differential runs (tools/vm2-diff.py, seeds 1000-1049, 3843 sequences, 39,286
intervals between output lines inside sequences) had 1669 intervals 1 clk_f1 off and 213
off by 2-5 with RTS at 15; `vm2-diff.py analyse` sorts the 213 by the forms they ran. The
model's figures for the neighbours found there (clk_f1, form after form; the counts of
the 213 taken in this order: RESET, MARK call, two or more JSR PC calls, two or more
push/pop pairs, the T-bit handler, SOB loops):

- RTS PC after a register instruction is 14 (`MOV PC,-(SP); ADD #10,(SP); ADD R1,R2;
  RTS PC` 48 less the form without RTS 34; JSR PC,@#a; ADD R1,R2; RTS PC; BR 46), 15
  after the read-modify-write ADD #6,(SP). The table has 14: the subroutine calls
  (JSR PC; ADD R,R; RTS PC; 48 of the 213) each came out 1 over. RTI and RTT are 26
  after either.
- RESET after an instruction whose last bus cycle writes is shorter: INC (R2); RESET 530
  and INCB (R2); RESET 530 (13 + 521 less 4), MOV R1,(R2); RESET 528 (less 3), TST (R2);
  RESET 531, NOP; RESET 527, INC R1; RESET 525, BR; RESET 529 (none). 33 of the 213
  (RESET after a byte or word read-modify-write, the core 3-4 over). Not modelled: the
  core would have to know how the instruction before RESET ended, which the run loop
  does not keep.
- A word MOV to memory followed by a different instruction costs 1 more than the sum:
  MOV R1,(R2); INC R1 15, MOV R1,(R2); TST (R2) 21, MOV R1,(R2); MOV (R2),R1 21, MOV
  R1,-(SP); ADD R1,R2 15, MOV R1,(R2); BR .+2 19 (MOV R1,(R2) after itself 10, INC R1 4,
  TST (R2) 10, BR 8); MOV R1,(R2); NOP 16 and CLR (R2); ADD R1,R2 14 do not. So does a
  pop before a push: MOV (SP)+,R1; MOV R1,-(SP) 21. The push/pop pairs of the generator
  (MOV R,-(SP); MOV (SP)+,R, 21 against 10 + 10) were 21 of the 213, the core 2 under
  after two pairs. Not modelled (the same reason).
- MARK as a caller runs it (MOV SP,R5; JSR PC,@#a; RTS R5; MARK N): the MARK forms give
  18 for MARK less the table's RTS (the RTS R5 there follows the JSR's push, 15); 23 of
  the 213 had a MARK call (21 of them the core 2 under, with RTS at 15 and MARK at 17).
- The rest (the T-bit handler BIC #20,2(SP); RTI, 17; SOB loops, 15; others, 56) are
  sums of the 1-clk_f1 neighbours above in longer sequences.

With this table (RTS 14, MARK 18) the same runs give 37,910 intervals exact, 1249 off by
1 and 127 off by 2-5: RESET after a write 29 (the core over), MARK calls 24 and two or
more push/pop pairs 24 (the core under: the pushes before them), SOB loops 11, the T-bit
handler 8, others 30, one with JSR PC calls. `tools/vm2-timing.py measure pairs`
measures the neighbours quoted here (tools/vm2-timing.tsv, the forms named "pair: ...").
"""


def halt_mode(tsv, get, rti, trap, emit, notes):
    """The HALT-mode constants, from tools/vm2-halt.tsv (tools/vm2-halt.py, next to tsv)."""
    import os

    path = os.path.join(os.path.dirname(tsv), "vm2-halt.tsv")
    h = load(path)

    def hget(name):
        if name not in h:
            raise SystemExit(f"vm2_table: {path}: figure {name!r} not measured (run tools/vm2-halt.py measure)")
        return h[name]

    cp = [hget(f"HALT-mode {n}") for n in ("RCPC", "RCPS", "WCPC", "WCPS")]
    if len(set(cp)) != 1:
        notes.append(f"RCPC RCPS WCPC WCPS differ: {cp} (CPC_ACCESS is RCPC's)")
    if hget("HALT-mode MFUS") != hget("HALT-mode MTUS"):
        notes.append(f"MTUS {hget('HALT-mode MTUS')}, MFUS {hget('HALT-mode MFUS')} (MFUS_MTUS is MFUS's)")
    if hget("HALT-mode NOP") != get("NOP"):
        notes.append(f"NOP in HALT mode: {hget('HALT-mode NOP')}, in USER mode {get('NOP')}")
    if hget("HALT-mode MOV (R1)+,(R2)+") != get("MOV (R)+,(R)+"):
        notes.append(f"MOV (R)+,(R)+ in HALT RAM: {hget('HALT-mode MOV (R1)+,(R2)+')}, in USER RAM "
                     f"{get('MOV (R)+,(R)+')}")
    emit("")
    emit("// HALT mode, from tools/vm2-halt.tsv (tools/vm2-halt.py: the model with a testbench that")
    emit("// answers the HALT space; each figure runs to the first fetch of the next instruction).")
    scalars = [
        ("HALT", hget("HALT"), "HALT in USER mode: the instruction and the HALT-mode entry (vector 170: no push, PC "
         "and PS to CPC/CPS, the start-up register read, the vector's two words)."),
        ("HALT_LINE", hget("HALT line"), "The HALT line's entry, taken after the instruction already fetched "
         "(the model ran one NOP after the write that raised it); the core has no HALT input."),
        ("START", hget("START"), "START: PC and PS from CPC/CPS, back to USER mode."),
        ("STEP", hget("STEP"), "STEP (START that skips the trace and interrupt check)."),
        ("FIS_HALT", hget("FIS to HALT mode"), "FIS with start-up register bit 7 clear: the HALT-mode entry "
         "through vector 010."),
        ("FIS_TRAP", hget("FIS to trap 10"), "FIS with start-up register bit 7 set: the USER trap 10 (EMT's "
         f"figure is {trap})."),
        ("HALT_BUS_ERROR", hget("bus error in HALT mode") - get("TST @#a"), "A data access with no reply in "
         "HALT mode: the timeout and the HALT vector 004 entry (TST @#100000 less TST @#a; CPC/CPS kept)."),
        ("HALT_FETCH_ERROR", hget("RTI to a USER PC, fetch bus error") - rti, "An instruction fetch with no "
         "reply in HALT mode: two timeouts and the HALT vector 174 entry, which saves PC+2 and PS to "
         "CPC/CPS (the form after an RTI, less RTI)."),
        ("TRAP_PUSH_ERROR", hget("EMT, double bus error") - trap, "A trap whose push gets no reply: after "
         "the trap's own figure, two timeouts and the HALT vector 174 entry (EMT with SP at 140000, less EMT)."),
        ("RSEL", hget("HALT-mode RSEL"), "RSEL: R0 from the start-up register (an addressless read)."),
        ("CPC_ACCESS", cp[0], "RCPC, RCPS, WCPC, WCPS."),
        ("MFUS_MTUS", hget("HALT-mode MFUS"), "MFUS and MTUS (a USER-space word through R5)."),
    ]
    for name, v, doc in scalars:
        emit(f"/// {doc}")
        emit(f"pub const {name}: u8 = {v};")


def write(tsv, out):
    t = load(tsv)
    notes = []

    def get(name):
        if name not in t:
            raise SystemExit(f"vm2_table: {tsv}: form {name!r} not measured (run `measure`)")
        return t[name]

    def rows(vals):
        return "[" + ", ".join(str(v) for v in vals) + "]"

    lines = []
    emit = lines.append
    emit("//! K1801VM2 timing measured on the gate-level model, in `clk_f1` cycles (two CPU")
    emit("//! cycles each, see `timing`). GENERATED by `tools/vm2-timing.py table` from")
    emit("//! tools/vm2-timing.tsv; do not edit. Mode index: 0-7 register modes, 8 #n, 9 @#a,")
    emit("//! 10 X(PC), 11 @X(PC).")
    for ln in [""] + SEQUENCE_DOC.strip("\n").split("\n"):
        emit(("//! " + ln).rstrip())
    emit("")
    emit("/// Double-operand forms `[class][source mode][destination mode]`; classes MOV CMP BIT")
    emit("/// BIC BIS ADD MOVB CMPB BITB BICB BISB SUB.")
    emit("///")
    emit("/// A class not measured in every form takes its sibling's figures (the comment says")
    emit("/// which, and how many of its own forms were measured and agree); `measure double-X`")
    emit("/// measures the rest.")
    emit("pub static DOUBLE: [[[u8; 12]; 12]; 12] = [")
    for c in DOUBLE:
        src = filled(t, c, [f"{s},{d}" for s in MODES for d in MODES], notes)
        emit(f"    // {c}{src}")
        emit("    [")
        for s in MODES:
            emit("        " + rows(value(t, c, f"{s},{d}") for d in MODES) + ",")
        emit("    ],")
    emit("];")
    emit("")
    emit("/// Single-operand forms `[class][destination mode]`; classes " + " ".join(SINGLE) + ".")
    emit("pub static SINGLE: [[u8; 12]; 28] = [")
    for c in SINGLE:
        src = filled(t, c, MODES, notes)
        emit(f"    {rows(value(t, c, d) for d in MODES)}, // {c}{src}")
    emit("];")
    emit("")
    emit("/// XOR R0,dst by destination mode.")
    emit(f"pub static XOR: [u8; 12] = {rows(get(f'XOR {d}') for d in MODES)};")
    prefix = get("EIS prefix")
    # ASH/ASHC: the per-mode forms shift left by 3. The per-shift cost from counts 0 and
    # 15; a right shift by n costs what a left shift by n - 1 does (the model: counts 77,
    # 70, 41 are right shifts by 1, 8, 31).
    per = {}
    for op in ("ASH", "ASHC"):
        c0 = get(f"{op}-0 #n")
        per[op] = (get(f"{op}-17 #n") - c0) // 15
        for n in (1, 2, 5, 0o17, 0o37):
            dc = get(f"{op}-{n:o} #n") - c0
            if dc != per[op] * n:
                notes.append(f"{op} by {n}: {dc} over a count of 0, not {per[op] * n}")
        for n, cnt in ((0o77, 1), (0o70, 8), (0o41, 31)):
            dc = get(f"{op}-{n:o} #n") - c0
            if dc != per[op] * (cnt - 1):
                notes.append(f"{op} by {n:o} (right {cnt}): {dc} over a count of 0, not {per[op] * (cnt - 1)}")
    emit("")
    emit("/// MUL, DIV, ASH, ASHC by source mode (EIS prefix subtracted; ASH/ASHC at a count of 0).")
    emit(f"pub static MUL: [u8; 12] = {rows(get(f'MUL {d}') - prefix for d in MODES)};")
    emit(f"pub static DIV: [u8; 12] = {rows(get(f'DIV {d}') - prefix for d in MODES)};")
    for op in ("ASH", "ASHC"):
        emit(f"pub static {op}: [u8; 12] = {rows(get(f'{op} {d}') - prefix - 3 * per[op] for d in MODES)};")
    for op in ("ASH", "ASHC"):
        emit(f"/// {op}: cycles per bit shifted left; a right shift by n costs n - 1 of them (counts 0")
        emit(f"/// and 15 from #n: {get(op + '-0 #n') - prefix}, {get(op + '-17 #n') - prefix}).")
        emit(f"pub const {op}_PER_SHIFT: u8 = {per[op]};")
    for n in ("MUL-177777", "MUL-0", "MUL-77777", "MUL-1"):
        if get(n + " #n") != get("MUL #n"):
            notes.append(f"{n}: {get(n + ' #n') - prefix}, MUL #3: {get('MUL #n') - prefix}")
    div0 = get("DIV-0 #n") - get("DIV #n")
    for n in ("DIV-1", "DIV-177777", "DIV-77777"):
        if get(n + " #n") != get("DIV #n"):
            notes.append(f"DIV by {n[4:]}: {get(n + ' #n') - prefix} (DIV #3: {get('DIV #n') - prefix})")
    emit("/// DIV by 0: cycles over DIV #3 (by 1, 177777 and 77777 the same as by 3, unless a note")
    emit("/// below says otherwise).")
    emit(f"pub const DIV_BY_ZERO_EXTRA: u8 = {div0};")
    # Control.
    rti = get("CLR -(SP); MOV PC,-(SP); ADD #6,(SP); RTI") - get("CLR -(SP); MOV PC,-(SP); ADD #6,(SP)")
    rtt = get("CLR -(SP); MOV PC,-(SP); ADD #6,(SP); RTT") - get("CLR -(SP); MOV PC,-(SP); ADD #6,(SP)")
    # RTS after a register instruction (what a subroutine's last instruction mostly is);
    # after the read-modify-write ADD #6,(SP) the model takes 1 clk_f1 more (a note).
    rts = get("MOV PC,-(SP); ADD #10,(SP); ADD R1,R2; RTS PC") - get("MOV PC,-(SP); ADD #10,(SP); ADD R1,R2")
    rts_rmw = get("MOV PC,-(SP); ADD #6,(SP); RTS PC") - get("MOV PC,-(SP); ADD #6,(SP)")
    if rts_rmw != rts:
        notes.append(f"RTS PC after ADD #6,(SP) (a read-modify-write): {rts_rmw}; after ADD R1,R2: {rts} (the table's)")
    for n in ("RTI", "RTT"):
        after_reg = (get(f"CLR -(SP); MOV PC,-(SP); ADD #10,(SP); ADD R1,R2; {n}")
                     - get("CLR -(SP); MOV PC,-(SP); ADD #10,(SP); ADD R1,R2"))
        if after_reg != (rti if n == "RTI" else rtt):
            notes.append(f"{n} after ADD R1,R2: {after_reg}")
    trap = get("EMT; RTI") - rti
    for n in ("TRAP; RTI", "IOT; RTI", "reserved 000007; RTI", "JMP R0; RTI"):
        if get(n) - rti != trap:
            notes.append(f"{n}: trap entry {get(n) - rti}, EMT's {trap}")
    bpt = get("BPT; RTI") - rti
    interrupt = None
    iname = "MTPS #340; MOV #100,@#177564; MTPS #0; interrupt; CLR @#177564; RTI"
    if iname in t:
        interrupt = t[iname] - 2 * get("MTPS #n") - get("MOV #n,@#a") - get("CLR @#a") - rti
    timeout = get("TST @#100000 (bus error); RTI") - rti - trap - get("TST @#30000")
    jmp2 = get("MOV PC,R2; CMP (R2)+,(R2)+")
    jmp = {1: get("MOV PC,R2; CMP (R2)+,(R2)+; JMP (R2)") - jmp2,
           2: get("MOV PC,R2; CMP (R2)+,(R2)+; JMP (R2)+") - jmp2,
           4: get("MOV PC,R2; ADD #10,R2; JMP -(R2)") - get("MOV PC,R2; ADD #10,R2"),
           6: get("JMP X(R)"), 9: get("JMP @#a"), 10: get("JMP rel")}
    jsr = {1: get("MOV PC,R2; CMP (R2)+,(R2)+; JSR PC,(R2)") - jmp2,
           6: get("JSR PC,X(R)"), 9: get("JSR PC,@#a"), 10: get("JSR PC,rel")}
    # Forms that cannot jump to the next instruction by themselves: the measured neighbour
    # plus what the extra pointer read costs TST.
    tst = {d: get(f"TST {d}") for d in MODES}
    derived = []
    for tab in (jmp, jsr):
        tab.setdefault(2, tab[1])
        tab.setdefault(4, tab[1])
        tab[3] = tab[2] + tst["@(R)+"] - tst["(R)+"]
        tab[5] = tab[4] + tst["@-(R)"] - tst["-(R)"]
        tab[7] = tab[6] + tst["@X(R)"] - tst["X(R)"]
        tab[8] = tab[2]
        tab[11] = tab[10] + tst["@rel"] - tst["rel"]
        tab[0] = 0
    derived.append("JMP/JSR @(R)+, @-(R), @X(R), @rel: the form without @ plus TST's extra for the @")
    derived.append("JSR (R)+, -(R): JSR (R)")
    emit("")
    emit("/// JMP by destination mode (mode 0 traps). Measured: (R), (R)+, -(R), X(R), @#a, rel;")
    emit("/// derived: @(R)+, @-(R), @X(R), @rel (the form without @ plus TST's extra for it), #n (= (R)+).")
    emit(f"pub static JMP: [u8; 12] = {rows(jmp[i] for i in range(12))};")
    emit("/// JSR PC by destination mode. Measured: (R), X(R), @#a, rel; (R)+ and -(R) = (R); the")
    emit("/// deferred modes derived as for JMP.")
    emit(f"pub static JSR: [u8; 12] = {rows(jsr[i] for i in range(12))};")
    scalars = [
        ("BRANCH_TAKEN", get("BR taken"), "A branch taken (BR and every Bxx, measured each)."),
        ("BRANCH_NOT_TAKEN", get("BEQ not-taken"), "A conditional branch not taken."),
        ("SOB_LOOP", get("SOB loop"), "SOB that loops."),
        ("SOB_EXIT", get("SOB exit") - get("INC R5"), "SOB that falls through (INC R5; SOB less INC R5)."),
        ("NOP", get("NOP"), "NOP and CCC/SCC."),
        ("RTS", rts, "RTS PC (after a register instruction; see the notes)."),
        ("RTI", rti, "RTI."),
        ("RTT", rtt, "RTT."),
        ("TRAP", trap, "EMT (and TRAP, IOT, a reserved instruction, JMP R0): instruction and trap entry."),
        ("BPT", bpt, "BPT and its trap entry."),
        ("BUS_TIMEOUT", timeout, "Bus error: what TST @#100000 costs over TST @#30000 and a trap entry."),
    ]
    # Less the table's RTS (after a register instruction): the RTS R5 there follows the
    # JSR's push, after which the model's RTS takes 1 more, so MARK carries that 1 and the
    # sequence as a caller runs it (JSR, RTS R5, MARK) sums to the model's figure.
    mark = get("MARK 0 prologue; JSR PC,@#a; RTS R5; MARK 0") - get("MARK 0 prologue") - jsr[9] - rts
    if get("MARK 2 prologue; JSR PC,@#a; RTS R5; MARK 2") - get("MARK 2 prologue") - jsr[9] - rts != mark:
        notes.append("MARK 2 costs other than MARK 0")
    scalars.append(("MARK", mark, "MARK N (any N): the MARK forms less their prologue, JSR PC,@#a and RTS (1 more than "
                    "the MARK alone: the RTS R5 before it follows a push, see the notes)."))
    scalars.append(("RESET", get("RESET"), "RESET, the INIT pulse included."))
    scalars.append(("DIV_OVERFLOW_EXTRA", get("MOV #40000,R0; CLR R1; DIV #2,R0 (overflow)")
                    - get("MOV #0,R0; CLR R1; DIV #2,R0"),
                    "DIV whose quotient overflows (the divisor not 0): cycles over one that does not."))
    scalars.append(("EIS_PC_SOURCE", get("MUL PC") - get("MUL R"),
                    "MUL, DIV, ASH, ASHC with PC itself as the source register: over R0-R6 (MUL PC less MUL R)."))
    if interrupt is not None:
        scalars.append(("INTERRUPT", interrupt, "Interrupt entry (the console transmitter's, taken after MTPS #0): the form less MTPS #n twice, MOV #n,@#a, CLR @#a and RTI."))
    for name, v, doc in scalars:
        emit(f"/// {doc}")
        emit(f"pub const {name}: {'u8' if v < 256 else 'u16'} = {v};")
    for tab in ("BNE", "BGE", "BLT", "BGT", "BLE", "BPL", "BMI", "BHI", "BLOS", "BVC", "BVS", "BCC", "BCS", "BEQ"):
        if get(f"{tab} taken") != get("BR taken"):
            notes.append(f"{tab} taken: {get(tab + ' taken')}")
        if get(f"{tab} not-taken") != get("BEQ not-taken"):
            notes.append(f"{tab} not taken: {get(tab + ' not-taken')}")
    halt_mode(tsv, get, rti, trap, emit, notes)
    emit("")
    emit("// Notes from the measurements (forms that differ from the table's assumptions):")
    for n in notes or ["none"]:
        emit(f"// - {n}")
    open(out, "w").write("\n".join(lines) + "\n")
    print(f"wrote {out}; notes:")
    for n in notes:
        print("  " + n)


# The UKNC's ADD table (real hardware, the model README: rows source R1 (R1) (R2)+ (PC)+
# @(R2)+ -(R1) @-(R1) Addr @Tab(R1); columns destination R0 (R0) (R2)+ @(R2)+ -(R1) @-(R1)
# Addr (PC)+ @Tab(R0)), CLC periods.
UKNC_ADD = """13 40 40 59 40 59 59 57 72
33 59 59 76 64 80 75 76 93
33 59 59 75 64 80 75 76 93
33 60 60 80 60 80 75 75 93
47 72 72 85 80 94 93 93 107
33 59 59 74 64 80 74 74 93
47 71 71 85 80 94 93 93 107
47 79 79 93 79 93 85 85 106
60 88 88 107 88 107 106 101 120"""
# (model form, bus transfers: source reads, destination reads and writes; the fetch adds 1)
UKNC_SRC = [("R", 0), ("(R)", 1), ("(R)+", 1), ("#n", 1), ("@(R)+", 2), ("-(R)", 1), ("@-(R)", 2),
            ("@#a", 2), ("@X(R)", 3)]
UKNC_DST = [("R", 0), ("(R)", 2), ("(R)+", 2), ("@(R)+", 3), ("-(R)", 2), ("@-(R)", 3), ("@#a", 3),
            ("#n", 2), ("@X(R)", 4)]


def uknc(tsv):
    """Wait states per bus transfer that turn the model's ADD table into the UKNC's."""
    t = load(tsv)
    xs, ys = [], []
    for i, row in enumerate(UKNC_ADD.split("\n")):
        for j, v in enumerate(row.split()):
            (s, ns), (d, nd) = UKNC_SRC[i], UKNC_DST[j]
            xs.append(1 + ns + nd)
            ys.append(int(v) - 2 * t[f"ADD {s},{d}"])
    w = sum(x * y for x, y in zip(xs, ys)) / sum(x * x for x in xs)
    res = [y - w * x for x, y in zip(xs, ys)]
    rms = (sum(r * r for r in res) / len(res)) ** 0.5
    print(f"UKNC - model: {w:.2f} CLC per bus transfer (least squares through 0 over {len(xs)} "
          f"forms; residual rms {rms:.2f}, range {min(res):.1f} .. {max(res):.1f})")
