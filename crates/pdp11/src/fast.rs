//! The run loop's fast path: the common instructions executed with the PC, the PS, the
//! clock and the general registers held in locals (host registers and the stack frame)
//! instead of in [`Cpu`], so that the PC and the cycle count do not make a round trip
//! through memory on every instruction.
//!
//! It runs USER-mode code fetched below the I/O page, and covers the instructions that can
//! neither change PS bits 4-8 nor take a trap by themselves (a bus error aside): the double-
//! and single-operand word and byte instructions, XOR, MFPS, SOB, the branches, JMP, JSR,
//! RTS, MARK and the condition-code operators. Any other instruction (EIS, MTPS, traps,
//! RTI/RTT, WAIT, HALT, RESET, the HALT-mode group, reserved words), any instruction in
//! HALT mode or fetched from the I/O page, goes through the general executor (module
//! `execute`) with the locals written back first.
//!
//! The words it runs by itself are those with a handler (`kind`, chosen once per opcode in
//! the decode table): the word double-operand instructions on `R` (a handler per operation
//! and destination register), `(R)`, `#n` and the relative `A`, the byte double-operand
//! ones (MOVB CMPB BITB BICB BISB) on the same, the word and byte single-operand ones on `R` and `(R)`, SOB (a
//! handler per register), the branches, the condition-code operators, `JSR R,@#A` and RTS;
//! any other mode goes through the general arm: the executor's own operand flow and
//! instructions ([`Core::operate`], written once over the [`Core`] trait that both this
//! loop's state and the executor's implement), out of line.
//!
//! How the loop is kept short (each measured with cachegrind's host instruction count per
//! guest instruction, which the host load does not disturb): the loop is a function of its
//! own (`run_fast`) whose state lives in locals that never have their address taken (the
//! general arm gets and gives back the state by value), so that the PC, PS, clock and
//! counts stay in host registers; the registers are a copy in that function's frame; an
//! I/O-page access branches to a cold copy of the bus call, so the RAM case is the straight
//! path; each handler goes on to the next instruction by itself rather than through a
//! result the loop tests; and the dispatch `match` lists every value of the masked handler
//! number, so that its jump table needs no range check. Host instructions per guest
//! instruction, before this rework and after: `dvk bench` loop (a) 55.0 -> 42.0, loop (b)
//! 70.4 -> 49.7, 791401 68.9 -> 57.8. Tried and dropped, being slower: a clock counting
//! down to the limit, a two-byte table of handler and cost for the fast path, and a match
//! over all 256 handler values without the mask. Each exit writes the state back and
//! returns by itself (`leave!`), rather than through a value the loop breaks with, so that
//! the hot path carries nothing for a shared exit block: (a) 42.0 -> 38.0, (b) 49.7 ->
//! 45.7, 791401 57.7 -> 53.7. Tried and dropped: the fetch, checks and dispatch as one
//! block with the checks as conditional moves (40.0 on (a), but slower by the clock), and
//! every handler with its own copy of the fetch and dispatch (48.5 and 44.5 on (a), in two
//! versions of the loop).
//!
//! N and Z are kept as the result that set them (`Fast::nz`), not as PS bits: most
//! instructions set them and few read them (the branches, MFPS, the condition-code
//! operators and the way out put the PS together).
//! (a) 38.0 -> 35.0, (b) 45.7 -> 43.7, 791401 53.7 -> 52.8. SOB with a handler per
//! register: (a) 35.0 -> 33.5, (b) 43.7 -> 42.4. The register-register double-operand
//! forms with a handler per destination register: (a) 33.5 -> 32.5. The `(R)` forms apart
//! by which operand is in memory (source alone, or destination): (b) 42.4 -> 37.1. The
//! branches one arm again, their condition looked up by the PS put together: (b) 37.1 ->
//! 38.1 and 791401 54.6 -> 62.0, but 791401 about a third faster by the clock (98-106
//! MIPS against 74-82, 5 runs in turn): all the branches are one target of the dispatch,
//! where fifteen arms gave the host's predictor fifteen (cachegrind's branch model, 6
//! passes of 791401: 4.0 -> 3.2 million mispredicted dispatches).
//!
//! Host instructions are not the whole story on the development machine: builds with
//! fewer of them ran up to 2.7 times slower, with the board's RAM held inline rather than
//! boxed, with the PC held in 32 bits, and with the end checks as conditional moves (the
//! causes not found: the machine has no performance counters); and code the loops do not
//! run moved their speed by up to 11 % by moving the hot handlers. The workspace's
//! .cargo/config.toml therefore starts every jump target on a 32-byte boundary, and each
//! change here was kept only if `dvk bench`, run in turn with the build before it, was
//! faster too.
//!
//! The workspace's crates are compiled with the static relocation model on
//! x86_64-unknown-linux-gnu (tools/rustc-static, cargo's rustc wrapper for workspace
//! members). Position-independent code dispatches through the jump table in three
//! instructions (load the entry, add the table's address, jump) and holds the table's
//! address in a host register; the static model jumps through the table in one: (a) 32.5 ->
//! 30.0, (b) 38.1 -> 35.1, 791401 61.9 -> 55.7; by the clock, in turn with the build
//! before, 791401 -1 to +26 % per run (7 runs), the register loop 2-16 % on the best round,
//! the memory loop within the noise.
//!
//! The immediate and byte double-operand handlers also take the relative `A` (mode 6 on the
//! PC): 791401 55.7 -> 53.8, 1-5 % faster by the clock in each of 8 runs in turn; the
//! loops, which do not run them, (a) 30.0 -> 30.5 and (b) 35.1 -> 34.4, the register loop
//! the same by the clock. Tried and dropped: the same handlers on every mode without
//! deferral (`(R)+`, `-(R)` and `X(R)` besides): 51.7 on 791401, but 5 % slower by the
//! clock in 5 runs in turn (the cause not found).
//!
//! The general arm and the immediate, byte and single-operand handlers run the executor's
//! own code (`Core::operate` and the tails `Core::double_at`, `double_b_at`, `single_at`,
//! `single_b_at`), this loop's state implementing `Core`, where this module had a copy of
//! it: (a) 30.5 -> 29.0, (b) 34.4 -> 34.4, 791401 53.8 -> 55.0; by the clock, in turn with
//! the build before: the register loop best 398.9 against 389.3 MIPS (6 rounds), 791401
//! 100.5-116.9 against 96.0-108.6 MIPS (6 runs).
//!
//! Semantics and timing are the general executor's: the same helpers compute the results
//! and V and C (N and Z follow from the same results), the decode table's cost is charged
//! once per instruction, the same bus transfers happen in the same order with the same
//! wait states and clock, and a bus error is handled by the same [`Cpu::fault`]. An access
//! to the I/O page ends the batch after its instruction (the general path's `flag_io`), so
//! that the CPU re-reads its interrupt lines.

use crate::cpu::{Bus, BusError, Cpu, Fault, psw};
use crate::decode::{Entry, Op};
use crate::execute::{Core, Loc, R, alu, nz_bits, w32};
use crate::timing;

/// The fast path's handlers, one per decode-table [`Entry::kind`]: what the word's
/// operand modes allow, found once per opcode when the table is built.
pub(crate) mod kind {
    use crate::decode::Op;

    /// The fast path's general match (any mode; may hand the word to the executor).
    pub const GENERAL: u8 = 0;
    /// Word double-operand, both operands R0-R6 in mode 0: `RR + 7 * index + destination`
    /// (index in [`DOUBLE`]: MOV CMP BIT BIC BIS ADD SUB), each destination register a
    /// handler of its own, so that its address is a constant.
    pub const RR: u8 = 76;
    /// The last [`RR`] handler (SUB to R6).
    pub const RR_LAST: u8 = RR + 7 * 7 - 1;
    /// The same with the destination `(R)` and the source `R` or `(R)`, R0-R6: `MEM +
    /// index`.
    pub const MEM: u8 = 8;
    /// The same with the source `(R)` and the destination `R`: `MEM_SRC + index`.
    pub const MEM_SRC: u8 = 1;
    /// SOB on R0; on R1-R6 [`SOB_R1`] and on: each register a handler of its own, so that
    /// the counter's address is a constant.
    pub const SOB: u8 = 15;
    /// A conditional or unconditional branch: `BRANCH + condition` (see [`COND`]).
    pub const BRANCH: u8 = 16;
    /// The condition-code operators.
    pub const CCC: u8 = 31;
    /// RTS.
    pub const RTS: u8 = 32;
    /// Word double-operand with one or both operands an immediate `#n` (mode 2 on the
    /// PC) or a relative address `A` (mode 6 on the PC), any other one `R` or `(R)` with
    /// R0-R6: `IMM + index`.
    pub const IMM: u8 = 33;
    /// `JSR R,@#A`.
    pub const JSR_ABS: u8 = 40;
    /// Word single-operand on `R` or `(R)` with R0-R6: `SINGLE + index` (see [`SINGLES`]).
    pub const SINGLE: u8 = 41;

    /// Byte single-operand on `R` or `(R)` with R0-R6: `SINGLE_B + index` (see
    /// [`SINGLES_B`]).
    pub const SINGLE_B: u8 = 53;
    /// Byte double-operand (MOVB CMPB BITB BICB BISB) with each operand `R` or `(R)` with
    /// R0-R6, an immediate `#n` or a relative address `A`: `DOUBLE_B + index` (see
    /// [`DOUBLES_B`]).
    pub const DOUBLE_B: u8 = 65;
    /// SOB on R1: `SOB_R1 + register - 1` for R1-R6.
    pub const SOB_R1: u8 = 70;

    /// The byte single-operand instructions of [`SINGLE_B`], in index order (opcode
    /// order).
    pub const SINGLES_B: [Op; 12] = crate::decode::SINGLE_B;

    /// The byte double-operand instructions of [`DOUBLE_B`], in index order.
    pub const DOUBLES_B: [Op; 5] = crate::execute::DOUBLES_B;

    /// The single-operand instructions of [`SINGLE`], in index order (opcode order).
    pub const SINGLES: [Op; 12] = crate::decode::SINGLE;

    /// The double-operand instructions of [`RR`] and [`MEM`], in index order.
    pub const DOUBLE: [Op; 7] = [
        Op::Mov,
        Op::Cmp,
        Op::Bit,
        Op::Bic,
        Op::Bis,
        Op::Add,
        Op::Sub,
    ];
    /// The branches, in condition order.
    pub const BRANCHES: [Op; 15] = [
        Op::Br,
        Op::Bne,
        Op::Beq,
        Op::Bge,
        Op::Blt,
        Op::Bgt,
        Op::Ble,
        Op::Bpl,
        Op::Bmi,
        Op::Bhi,
        Op::Blos,
        Op::Bvc,
        Op::Bvs,
        Op::Bcc,
        Op::Bcs,
    ];

    /// For each branch condition, bit `NZVC` (the PS's low four bits as a number) is set
    /// when the branch is taken with those flags: the executor's `branch_taken` as a table.
    pub const COND: [u16; 16] = {
        let mut t = [0u16; 16];
        let mut k = 0;
        while k < BRANCHES.len() {
            let mut f = 0;
            while f < 16 {
                if crate::execute::branch_taken(BRANCHES[k], f) {
                    t[k] |= 1 << f;
                }
                f += 1;
            }
            k += 1;
        }
        t
    };

    /// The [`crate::decode::Fast`] form of a word with handler `k` (its constants follow
    /// [`DOUBLE`]'s order from 1), or 0.
    #[inline(always)]
    pub fn fast_form(k: u8) -> u8 {
        match k {
            RR..=RR_LAST => (k - RR) / 7 + 1,
            MEM_SRC..MEM => k - MEM_SRC + 1,
            MEM..SOB => k - MEM + 1,
            _ => 0,
        }
    }

    /// The handler for word `w` decoded as `op`.
    pub fn of(op: Op, w: u16) -> u8 {
        let (sm, sr, dm, dr) = ((w >> 9) & 7, (w >> 6) & 7, (w >> 3) & 7, w & 7);
        if let Some(i) = DOUBLE.iter().position(|&d| d == op)
            && sm <= 1
            && dm <= 1
            && sr != 7
            && dr != 7
        {
            return if sm == 0 && dm == 0 {
                RR + 7 * i as u8 + dr as u8
            } else {
                (if dm == 0 { MEM_SRC } else { MEM }) + i as u8
            };
        }
        // R or (R) with R0-R6, #n, or a relative address A (mode 6 on the PC).
        let simple = |m: u16, r: u16| m <= 1 && r != 7 || (m == 2 || m == 6) && r == 7;
        if let Some(i) = DOUBLE.iter().position(|&d| d == op)
            && simple(sm, sr)
            && simple(dm, dr)
        {
            return IMM + i as u8;
        }
        if op == Op::Jsr && dm == 3 && dr == 7 {
            return JSR_ABS;
        }
        if let Some(i) = SINGLES.iter().position(|&o| o == op)
            && dm <= 1
            && dr != 7
        {
            return SINGLE + i as u8;
        }
        if let Some(i) = SINGLES_B.iter().position(|&o| o == op)
            && dm <= 1
            && dr != 7
        {
            return SINGLE_B + i as u8;
        }
        if let Some(i) = DOUBLES_B.iter().position(|&d| d == op)
            && simple(sm, sr)
            && simple(dm, dr)
        {
            return DOUBLE_B + i as u8;
        }
        if let Some(i) = BRANCHES.iter().position(|&b| b == op) {
            return BRANCH + i as u8;
        }
        match op {
            Op::Sob if sr == 0 => SOB,
            Op::Sob if sr != 7 => SOB_R1 - 1 + sr as u8,
            Op::Ccc => CCC,
            Op::Rts => RTS,
            _ => GENERAL,
        }
    }
}

/// The [`Fast::nz`] of PS bits N and Z (`p`'s other bits ignored).
#[inline(always)]
fn nz_of(p: u16) -> u32 {
    ((p & psw::N) as u32) << 28 | (p & psw::Z == 0) as u32
}

/// First address of the I/O page (USER space).
const IO_PAGE: u16 = 0o160000;

/// Which operands of a [`Fast::double`] form are `(R)`.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mem {
    /// Neither.
    None,
    /// The source alone.
    Src,
    /// The destination, and the source if its mode says so.
    Dst,
}

/// The CPU state the fast path works on, copied out of [`Cpu`] and back.
///
/// The registers are a separate local array (indexed by the instruction's fields, it stays
/// in memory), so that the scalars here can live in host registers.
struct Fast<'a, B: Bus> {
    bus: &'a mut B,
    /// R0-R6; element 7 is not used (the PC is `pc`).
    r: &'a mut [u16; 8],
    pc: u16,
    /// The PS but N and Z, which are always clear here (they are `nz`).
    ps: u16,
    /// N and Z, kept as the result that set them, sign-extended to 32 bits: N is bit 31, Z
    /// is low 16 bits zero (see [`nz_of`]: N and Z set together is 0x80000000). Most
    /// instructions set N and Z from a result and few read them, so that a result is
    /// stored and not turned into two bits each time.
    nz: u32,
    cycles: u64,
    /// The batch's cycle limit; 0 once an access touched the I/O page, so that the loop's
    /// one deadline check also ends the batch after that instruction.
    limit: u64,
    /// The instruction touched the I/O page: the CPU must look at its interrupt lines.
    io: bool,
}

impl<B: Bus> Core for Fast<'_, B> {
    #[inline(always)]
    fn reg(&self, i: usize) -> u16 {
        if i == 7 { self.pc } else { self.r[i] }
    }

    #[inline(always)]
    fn set(&mut self, i: usize, v: u16) {
        if i == 7 {
            self.pc = v;
        } else {
            self.r[i] = v;
        }
    }

    // Each access is the same bus call whatever the address; the branch on the I/O page
    // sends the I/O case to a cold copy of the call, so that the RAM case is the straight
    // path and the flags are set on a branch rather than on every access.

    #[inline(always)]
    fn rd_w(&mut self, a: u16) -> R<u16> {
        self.cycles += B::WAIT_STATES;
        if a < IO_PAGE {
            Ok(self.bus.read_word(a & !1, false, self.cycles)?)
        } else {
            self.flag_io();
            Ok(io_read_word(self.bus, a & !1, self.cycles)?)
        }
    }

    #[inline(always)]
    fn wr_w(&mut self, a: u16, v: u16) -> R<()> {
        self.cycles += B::WAIT_STATES;
        if a < IO_PAGE {
            Ok(self.bus.write_word(a & !1, v, false, self.cycles)?)
        } else {
            self.flag_io();
            Ok(io_write_word(self.bus, a & !1, v, self.cycles)?)
        }
    }

    #[inline(always)]
    fn rd_b(&mut self, a: u16) -> R<u8> {
        self.cycles += B::WAIT_STATES;
        if a < IO_PAGE {
            Ok(self.bus.read_byte(a, false, self.cycles)?)
        } else {
            self.flag_io();
            Ok(io_read_byte(self.bus, a, self.cycles)?)
        }
    }

    #[inline(always)]
    fn wr_b(&mut self, a: u16, v: u8) -> R<()> {
        self.cycles += B::WAIT_STATES;
        if a < IO_PAGE {
            Ok(self.bus.write_byte(a, v, false, self.cycles)?)
        } else {
            self.flag_io();
            Ok(io_write_byte(self.bus, a, v, self.cycles)?)
        }
    }

    #[inline(always)]
    fn psw(&self) -> u16 {
        self.ps | nz_bits(self.nz)
    }

    #[inline(always)]
    fn set_psw(&mut self, p: u16) {
        self.ps = p & !(psw::N | psw::Z);
        self.nz = nz_of(p);
    }

    #[inline(always)]
    fn cc(&mut self, keep: u16, nz: u32, vc: u16) {
        self.nz = nz;
        self.ps = (self.ps & (keep | !0o3)) | vc;
    }

    #[inline(always)]
    fn carry(&self) -> u16 {
        self.ps & psw::C
    }

    #[inline(always)]
    fn negative(&self) -> bool {
        (self.nz as i32) < 0
    }

    #[inline(always)]
    fn clock(&mut self) -> &mut u64 {
        &mut self.cycles
    }
}

impl<B: Bus> Fast<'_, B> {
    /// An access to the I/O page: the batch ends after this instruction (`limit`), and the
    /// CPU re-reads its interrupt lines (`io`).
    #[inline(always)]
    fn flag_io(&mut self) {
        self.io = true;
        self.limit = 0;
    }

    /// Whether branch condition `c` (the index in [`kind::BRANCHES`]) holds: looked up by
    /// the condition codes as a number, without a branch of its own.
    #[inline(always)]
    fn taken(&self, c: u8) -> bool {
        kind::COND[c as usize] >> (self.psw() & 0o17) & 1 != 0
    }

    /// SOB on register `sr`.
    #[inline(always)]
    fn sob(&mut self, w: u16, sr: usize) {
        let v = self.r[sr].wrapping_sub(1);
        self.r[sr] = v;
        if v != 0 {
            self.pc = self.pc.wrapping_sub((w & 0o77) * 2);
        } else {
            self.cycles -= timing::SOB_EXIT_SAVES as u64;
        }
    }

    /// A word double-operand instruction (`kind::DOUBLE[i]`) on R0-R6, each operand in
    /// mode 0 or 1 (the executor's `fast_double`), `mem` saying which are `(R)`. Written out
    /// rather than through [`Core::double_at`]: with that, the memory loop measured 40.4
    /// host instructions per guest instruction against 34.4.
    #[inline(always)]
    fn double(&mut self, w: u16, i: u8, mem: Mem, dr: usize) -> R<()> {
        let sr = ((w >> 6) & 7) as usize;
        let smem = match mem {
            Mem::None => false,
            Mem::Src => true,
            Mem::Dst => w & 0o7000 != 0,
        };
        let s = if smem {
            let a = self.r[sr];
            self.rd_w(a)?
        } else {
            self.r[sr]
        };
        let dmem = mem == Mem::Dst;
        let da = self.r[dr];
        if i == 0 {
            if dmem {
                self.wr_w(da, s)?;
            } else {
                self.r[dr] = s;
            }
            self.cc(psw::C, w32(s), 0);
            return Ok(());
        }
        let d = if dmem { self.rd_w(da)? } else { self.r[dr] };
        let (r, keep, nz, vc) = alu(i, s, d);
        if let Some(r) = r {
            if dmem {
                self.wr_w(da, r)?;
            } else {
                self.r[dr] = r;
            }
        }
        self.cc(keep, nz, vc);
        Ok(())
    }

    /// The operand of a `kind::SINGLE` or `kind::SINGLE_B` word: `R` or `(R)`, R0-R6.
    #[inline(always)]
    fn single_loc(&self, w: u16) -> Loc {
        let dr = (w & 7) as usize;
        if w & 0o70 == 0 {
            Loc::Reg(dr)
        } else {
            Loc::Mem(self.r[dr])
        }
    }

    /// A word single-operand instruction (`kind::SINGLES`) on `R` or `(R)`, R0-R6.
    #[inline(always)]
    fn single(&mut self, w: u16, op: Op) -> R<()> {
        let l = self.single_loc(w);
        self.single_at(op, l)
    }

    /// A byte single-operand instruction (`kind::SINGLES_B`) on `R` or `(R)`, R0-R6.
    #[inline(always)]
    fn single_b(&mut self, w: u16, op: Op) -> R<()> {
        let l = self.single_loc(w);
        self.single_b_at(op, l)
    }

    /// An operand of `kind::IMM` or `kind::DOUBLE_B`: `R` or `(R)` with R0-R6, `#n` (mode
    /// 2 on the PC, which steps by 2 for bytes too) or a relative address `A` (mode 6 on the
    /// PC: the word after the instruction plus the PC past it), as the executor's `ea`.
    #[inline(always)]
    fn simple_loc(&mut self, mode: u16, r: usize) -> R<Loc> {
        Ok(match mode {
            0 => Loc::Reg(r),
            1 => Loc::Mem(self.r[r]),
            2 => {
                let a = self.pc;
                self.pc = a.wrapping_add(2);
                Loc::Mem(a)
            }
            _ => {
                let x = self.fetch()?;
                Loc::Mem(self.pc.wrapping_add(x))
            }
        })
    }

    /// A byte double-operand instruction (`kind::DOUBLES_B[i]`) on simple operands (the
    /// general arm's byte forms).
    #[inline(always)]
    fn double_b(&mut self, w: u16, i: u8) -> R<()> {
        let (sm, sr) = ((w >> 9) & 7, ((w >> 6) & 7) as usize);
        let (dm, dr) = ((w >> 3) & 7, (w & 7) as usize);
        let sl = self.simple_loc(sm, sr)?;
        let s = self.get_b(sl)?;
        let dl = self.simple_loc(dm, dr)?;
        self.double_b_at(i, s, dl)
    }

    /// [`Fast::double`] where an operand may also be an immediate or a relative address
    /// (`kind::IMM`).
    #[inline(always)]
    fn double_imm(&mut self, w: u16, i: u8) -> R<()> {
        let (sm, sr) = ((w >> 9) & 7, ((w >> 6) & 7) as usize);
        let (dm, dr) = ((w >> 3) & 7, (w & 7) as usize);
        let sl = self.simple_loc(sm, sr)?;
        let s = self.get_w(sl)?;
        let dl = self.simple_loc(dm, dr)?;
        self.double_at(i, s, dl)
    }

    /// [`Fast::exec_general`] out of line ([`general_arm`]), the state passed and given back
    /// by value: the hot loop's state (`self`) never has its address taken, so that it
    /// stays in host registers, and the general arm's many paths do not compete with the
    /// hot handlers for them.
    #[inline(always)]
    fn general(&mut self, w: u16, e: Entry) -> R<bool> {
        let (done, pc, ps, nz, cycles, limit, io) = general_arm(
            &mut *self.bus,
            &mut *self.r,
            w,
            e,
            (self.pc, self.ps, self.nz, self.cycles, self.limit, self.io),
        );
        self.pc = pc;
        self.ps = ps;
        self.nz = nz;
        self.cycles = cycles;
        self.limit = limit;
        self.io = io;
        done
    }

    /// A [`kind::GENERAL`] word, the cost already charged: the executor's flow for the
    /// instructions the fast path runs ([`Core::operate`]); false, with the cost given
    /// back, for any other.
    #[inline(always)]
    fn exec_general(&mut self, w: u16, e: Entry) -> R<bool> {
        let done = self.operate(w, e.op)?;
        if !done {
            self.cycles -= e.cost as u64;
        }
        Ok(done)
    }
}

impl Cpu {
    /// Runs instructions until `cycles >= limit` or something sets `attention` (the hot
    /// loop of [`Cpu::run`]): the fast path where it applies, the general executor
    /// elsewhere, one instruction at a time, with the same results and timing as
    /// [`Cpu::step`] would give instruction by instruction.
    pub(crate) fn run_batch<B: Bus>(&mut self, bus: &mut B, limit: u64) {
        let table = self.table;
        loop {
            if self.cycles >= limit || self.attention() {
                return;
            }
            if self.halt_mode() || self.r[7] >= IO_PAGE {
                self.step_general(bus);
                continue;
            }
            let mut regs = self.r;
            let mut st = State {
                pc: self.r[7],
                ps: self.ps,
                cycles: self.cycles,
                instructions: self.instructions,
                io: false,
            };
            let outcome = run_fast(bus, &mut regs, table, limit, &mut st);
            self.r = regs;
            self.r[7] = st.pc;
            self.ps = st.ps;
            self.cycles = st.cycles;
            self.instructions = st.instructions;
            if st.io {
                self.notify();
            }
            match outcome {
                Ok(None) => {}
                Ok(Some(w)) => self.execute_general(bus, w),
                Err(fault) => self.fault(bus, fault),
            }
        }
    }
}

/// [`Bus::read_word`] in USER space, out of line for the I/O page.
#[cold]
#[inline(never)]
fn io_read_word<B: Bus>(bus: &mut B, a: u16, now: u64) -> Result<u16, BusError> {
    bus.read_word(a, false, now)
}

/// [`Bus::write_word`] in USER space, out of line for the I/O page.
#[cold]
#[inline(never)]
fn io_write_word<B: Bus>(bus: &mut B, a: u16, v: u16, now: u64) -> Result<(), BusError> {
    bus.write_word(a, v, false, now)
}

/// [`Bus::read_byte`] in USER space, out of line for the I/O page.
#[cold]
#[inline(never)]
fn io_read_byte<B: Bus>(bus: &mut B, a: u16, now: u64) -> Result<u8, BusError> {
    bus.read_byte(a, false, now)
}

/// [`Bus::write_byte`] in USER space, out of line for the I/O page.
#[cold]
#[inline(never)]
fn io_write_byte<B: Bus>(bus: &mut B, a: u16, v: u8, now: u64) -> Result<(), BusError> {
    bus.write_byte(a, v, false, now)
}

/// [`Fast::exec_general`] on the state `(pc, ps, nz, cycles, limit, io)`; gives back its
/// result and the new state.
#[inline(never)]
fn general_arm<B: Bus>(
    bus: &mut B,
    r: &mut [u16; 8],
    w: u16,
    e: Entry,
    (pc, ps, nz, cycles, limit, io): (u16, u16, u32, u64, u64, bool),
) -> (R<bool>, u16, u16, u32, u64, u64, bool) {
    let mut g = Fast {
        bus,
        r,
        pc,
        ps,
        nz,
        cycles,
        limit,
        io,
    };
    let done = g.exec_general(w, e);
    (done, g.pc, g.ps, g.nz, g.cycles, g.limit, g.io)
}

/// The CPU state [`run_fast`] takes and gives back, besides the registers.
struct State {
    pc: u16,
    ps: u16,
    cycles: u64,
    instructions: u64,
    /// Out: an access touched the I/O page.
    io: bool,
}

/// The fast path's loop, until `cycles >= limit`, an access to the I/O page, a PC in the
/// I/O page, a fault (`Err`) or a word it does not run (`Ok(Some(w))`: fetched and counted,
/// for the general executor). A function of its own, with its state in locals that never
/// have their address taken, so that the register allocator sees this loop alone and keeps
/// the PC, the PS, the clock and the counts in host registers.
// The match lists handler numbers one by one where a range would read better: a range
// pattern is tested apart from the jump table (measured: 5 host instructions more per
// guest instruction).
#[allow(clippy::manual_range_patterns)]
#[inline(never)]
fn run_fast<B: Bus>(
    bus: &mut B,
    r: &mut [u16; 8],
    table: &[Entry; 0o200000],
    limit: u64,
    st: &mut State,
) -> R<Option<u16>> {
    // A copy in this frame: addressed from the stack pointer, the registers need no host
    // register of their own for their address.
    let mut regs = *r;
    let mut f = Fast {
        bus,
        r: &mut regs,
        pc: st.pc,
        ps: st.ps & !(psw::N | psw::Z),
        nz: nz_of(st.ps),
        cycles: st.cycles,
        limit,
        io: false,
    };
    let mut n = st.instructions;
    // Leaves the loop with the state written back: each exit on its own, so that the hot
    // path carries no values for a shared exit.
    macro_rules! leave {
        ($outcome:expr) => {{
            let outcome = $outcome;
            *r = *f.r;
            *st = State {
                pc: f.pc,
                ps: f.psw(),
                cycles: f.cycles,
                instructions: n,
                io: f.io,
            };
            return outcome;
        }};
    }
    // A handler's result: a fault leaves the loop.
    macro_rules! ok {
        ($e:expr) => {
            match $e {
                Ok(v) => v,
                Err(fault) => leave!(Err(fault)),
            }
        };
    }
    loop {
        // Also true after an access to the I/O page (`Fast::limit`).
        if f.cycles >= f.limit {
            leave!(Ok(None));
        }
        let pc = f.pc;
        if pc >= IO_PAGE {
            leave!(Ok(None));
        }
        f.cycles += B::WAIT_STATES;
        let w = match f.bus.read_word(pc & !1, false, f.cycles) {
            Ok(w) => w,
            Err(_) => leave!(Err(Fault::Bus)),
        };
        f.pc = pc.wrapping_add(2);
        n += 1;
        let e = table[w as usize];
        f.cycles += e.cost as u64;
        // One arm per handler, each double-operand form with its operation a constant, so
        // that the dispatch is one jump table; the mask (no handler is numbered 128 or more)
        // lets it go without a range check. Each arm goes on to the next instruction by
        // itself, and leaves the loop only on a fault or a word for the general executor.
        match e.kind & 0o177 {
            kind::GENERAL => match f.general(w, e) {
                Ok(true) => {}
                Ok(false) => leave!(Ok(Some(w))),
                Err(fault) => leave!(Err(fault)),
            },
            1 => ok!(f.double(w, 0, Mem::Src, (w & 7) as usize)),
            2 => ok!(f.double(w, 1, Mem::Src, (w & 7) as usize)),
            3 => ok!(f.double(w, 2, Mem::Src, (w & 7) as usize)),
            4 => ok!(f.double(w, 3, Mem::Src, (w & 7) as usize)),
            5 => ok!(f.double(w, 4, Mem::Src, (w & 7) as usize)),
            6 => ok!(f.double(w, 5, Mem::Src, (w & 7) as usize)),
            7 => ok!(f.double(w, 6, Mem::Src, (w & 7) as usize)),
            8 => ok!(f.double(w, 0, Mem::Dst, (w & 7) as usize)),
            9 => ok!(f.double(w, 1, Mem::Dst, (w & 7) as usize)),
            10 => ok!(f.double(w, 2, Mem::Dst, (w & 7) as usize)),
            11 => ok!(f.double(w, 3, Mem::Dst, (w & 7) as usize)),
            12 => ok!(f.double(w, 4, Mem::Dst, (w & 7) as usize)),
            13 => ok!(f.double(w, 5, Mem::Dst, (w & 7) as usize)),
            14 => ok!(f.double(w, 6, Mem::Dst, (w & 7) as usize)),
            kind::SOB => f.sob(w, 0),
            70 => f.sob(w, 1),
            71 => f.sob(w, 2),
            72 => f.sob(w, 3),
            73 => f.sob(w, 4),
            74 => f.sob(w, 5),
            75 => f.sob(w, 6),
            // All the branches in one arm, so that they are one target of the dispatch for
            // the host's branch predictor (15 arms of their own measured a quarter more
            // mispredicted dispatches on 791401, under cachegrind's model). Listed value by
            // value: a range pattern would be tested apart from the jump table.
            k @ (16 | 17 | 18 | 19 | 20 | 21 | 22 | 23 | 24 | 25 | 26 | 27 | 28 | 29 | 30) => {
                f.branch(w, f.taken(k - kind::BRANCH))
            }
            kind::CCC => {
                let bits = w & 0o17;
                let p = f.psw();
                f.set_psw(if w & 0o20 != 0 { p | bits } else { p & !bits });
            }
            33 => ok!(f.double_imm(w, 0)),
            34 => ok!(f.double_imm(w, 1)),
            35 => ok!(f.double_imm(w, 2)),
            36 => ok!(f.double_imm(w, 3)),
            37 => ok!(f.double_imm(w, 4)),
            38 => ok!(f.double_imm(w, 5)),
            39 => ok!(f.double_imm(w, 6)),
            kind::JSR_ABS => {
                let sr = ((w >> 6) & 7) as usize;
                // @#A is @(PC)+: the word after the instruction is the address.
                let target = ok!(f.fetch());
                let v = f.reg(sr);
                let sp = f.r[6].wrapping_sub(2);
                f.r[6] = sp;
                ok!(f.wr_w(sp, v));
                let link = f.pc;
                f.set(sr, link);
                f.pc = target;
            }
            41 => ok!(f.single(w, kind::SINGLES[0])),
            42 => ok!(f.single(w, kind::SINGLES[1])),
            43 => ok!(f.single(w, kind::SINGLES[2])),
            44 => ok!(f.single(w, kind::SINGLES[3])),
            45 => ok!(f.single(w, kind::SINGLES[4])),
            46 => ok!(f.single(w, kind::SINGLES[5])),
            47 => ok!(f.single(w, kind::SINGLES[6])),
            48 => ok!(f.single(w, kind::SINGLES[7])),
            49 => ok!(f.single(w, kind::SINGLES[8])),
            50 => ok!(f.single(w, kind::SINGLES[9])),
            51 => ok!(f.single(w, kind::SINGLES[10])),
            52 => ok!(f.single(w, kind::SINGLES[11])),
            kind::RTS => {
                let dr = (w & 7) as usize;
                let target = f.reg(dr);
                f.pc = target;
                let v = ok!(f.pop());
                f.set(dr, v);
            }
            53 => ok!(f.single_b(w, kind::SINGLES_B[0])),
            54 => ok!(f.single_b(w, kind::SINGLES_B[1])),
            55 => ok!(f.single_b(w, kind::SINGLES_B[2])),
            56 => ok!(f.single_b(w, kind::SINGLES_B[3])),
            57 => ok!(f.single_b(w, kind::SINGLES_B[4])),
            58 => ok!(f.single_b(w, kind::SINGLES_B[5])),
            59 => ok!(f.single_b(w, kind::SINGLES_B[6])),
            60 => ok!(f.single_b(w, kind::SINGLES_B[7])),
            61 => ok!(f.single_b(w, kind::SINGLES_B[8])),
            62 => ok!(f.single_b(w, kind::SINGLES_B[9])),
            63 => ok!(f.single_b(w, kind::SINGLES_B[10])),
            64 => ok!(f.single_b(w, kind::SINGLES_B[11])),
            65 => ok!(f.double_b(w, 0)),
            66 => ok!(f.double_b(w, 1)),
            67 => ok!(f.double_b(w, 2)),
            68 => ok!(f.double_b(w, 3)),
            69 => ok!(f.double_b(w, 4)),
            76 => ok!(f.double(w, 0, Mem::None, 0)),
            77 => ok!(f.double(w, 0, Mem::None, 1)),
            78 => ok!(f.double(w, 0, Mem::None, 2)),
            79 => ok!(f.double(w, 0, Mem::None, 3)),
            80 => ok!(f.double(w, 0, Mem::None, 4)),
            81 => ok!(f.double(w, 0, Mem::None, 5)),
            82 => ok!(f.double(w, 0, Mem::None, 6)),
            83 => ok!(f.double(w, 1, Mem::None, 0)),
            84 => ok!(f.double(w, 1, Mem::None, 1)),
            85 => ok!(f.double(w, 1, Mem::None, 2)),
            86 => ok!(f.double(w, 1, Mem::None, 3)),
            87 => ok!(f.double(w, 1, Mem::None, 4)),
            88 => ok!(f.double(w, 1, Mem::None, 5)),
            89 => ok!(f.double(w, 1, Mem::None, 6)),
            90 => ok!(f.double(w, 2, Mem::None, 0)),
            91 => ok!(f.double(w, 2, Mem::None, 1)),
            92 => ok!(f.double(w, 2, Mem::None, 2)),
            93 => ok!(f.double(w, 2, Mem::None, 3)),
            94 => ok!(f.double(w, 2, Mem::None, 4)),
            95 => ok!(f.double(w, 2, Mem::None, 5)),
            96 => ok!(f.double(w, 2, Mem::None, 6)),
            97 => ok!(f.double(w, 3, Mem::None, 0)),
            98 => ok!(f.double(w, 3, Mem::None, 1)),
            99 => ok!(f.double(w, 3, Mem::None, 2)),
            100 => ok!(f.double(w, 3, Mem::None, 3)),
            101 => ok!(f.double(w, 3, Mem::None, 4)),
            102 => ok!(f.double(w, 3, Mem::None, 5)),
            103 => ok!(f.double(w, 3, Mem::None, 6)),
            104 => ok!(f.double(w, 4, Mem::None, 0)),
            105 => ok!(f.double(w, 4, Mem::None, 1)),
            106 => ok!(f.double(w, 4, Mem::None, 2)),
            107 => ok!(f.double(w, 4, Mem::None, 3)),
            108 => ok!(f.double(w, 4, Mem::None, 4)),
            109 => ok!(f.double(w, 4, Mem::None, 5)),
            110 => ok!(f.double(w, 4, Mem::None, 6)),
            111 => ok!(f.double(w, 5, Mem::None, 0)),
            112 => ok!(f.double(w, 5, Mem::None, 1)),
            113 => ok!(f.double(w, 5, Mem::None, 2)),
            114 => ok!(f.double(w, 5, Mem::None, 3)),
            115 => ok!(f.double(w, 5, Mem::None, 4)),
            116 => ok!(f.double(w, 5, Mem::None, 5)),
            117 => ok!(f.double(w, 5, Mem::None, 6)),
            118 => ok!(f.double(w, 6, Mem::None, 0)),
            119 => ok!(f.double(w, 6, Mem::None, 1)),
            120 => ok!(f.double(w, 6, Mem::None, 2)),
            121 => ok!(f.double(w, 6, Mem::None, 3)),
            122 => ok!(f.double(w, 6, Mem::None, 4)),
            123 => ok!(f.double(w, 6, Mem::None, 5)),
            124 => ok!(f.double(w, 6, Mem::None, 6)),
            // No word has these: with every value of the mask listed, the jump table
            // needs no range check. An arm apart from GENERAL's, though the same: as one
            // arm the loops measured 3 host instructions more per guest instruction.
            125 | 126 | 127 => match f.general(w, e) {
                Ok(true) => {}
                Ok(false) => leave!(Ok(Some(w))),
                Err(fault) => leave!(Err(fault)),
            },
            128.. => unreachable!("the handler number is masked to seven bits"),
        }
    }
}
