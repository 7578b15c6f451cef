//! Instruction semantics. One `match` on the decoded [`Op`]; operand fields come from the
//! instruction word.
//!
//! VM2 specifics (hardware.md §1.1, after UKNCBTL):
//! - word accesses ignore address bit 0;
//! - the source operand is fully evaluated (address and value) before the destination
//!   address, so `MOV R0,(R0)+` stores the old R0, and `MOV PC,X(R)` stores the address
//!   of the index word;
//! - byte writes to memory read the byte first (MOVB, CLRB, MFPS and the read-modify-write
//!   byte ops); word MOV, CLR and SXT write without reading;
//! - MOVB to a register sign-extends; MFPS to a register sign-extends;
//! - MTPS in USER mode cannot change T; in HALT mode it loads the whole low byte;
//! - JMP/JSR with a register destination trap to 4;
//! - RTI/RTT load all nine PS bits when the popped PC is 160000 or above, else the low
//!   byte; RTT suppresses the T-bit trap for one instruction;
//! - DIV by zero sets V and C and clears N and Z; quotient overflow sets V; in both cases
//!   the registers are unchanged.

use crate::cpu::{Bus, Cpu, Fault, psw};
use crate::decode::Op;
use crate::timing;

/// An operand location: a register or a memory address.
#[derive(Clone, Copy)]
enum Loc {
    Reg(usize),
    Mem(u16),
}

type R<T> = Result<T, Fault>;

#[inline(always)]
pub(crate) fn nz16(v: u16) -> u16 {
    (if v & 0x8000 != 0 { psw::N } else { 0 }) | (if v == 0 { psw::Z } else { 0 })
}

#[inline(always)]
pub(crate) fn nz8(v: u8) -> u16 {
    (if v & 0x80 != 0 { psw::N } else { 0 }) | (if v == 0 { psw::Z } else { 0 })
}

/// `a - b` on words and its N Z V C flags (CMP computes src - dst, SUB dst - src).
/// V and C are the host's signed and unsigned overflow of the same subtraction (V: the
/// operands' signs differ and the result's sign is the subtrahend's; C: the borrow).
#[inline(always)]
pub(crate) fn sub16(a: u16, b: u16) -> (u16, u16) {
    let (r, c) = a.overflowing_sub(b);
    let v = (a as i16).overflowing_sub(b as i16).1;
    (r, nz16(r) | (v as u16) << 1 | c as u16)
}

/// `d + s` on words and its V C flags (the host's signed overflow and carry of the sum).
#[inline(always)]
pub(crate) fn add16(d: u16, s: u16) -> (u16, u16) {
    let (r, c) = d.overflowing_add(s);
    let v = (d as i16).overflowing_add(s as i16).1;
    (r, (v as u16) << 1 | c as u16)
}

/// The word instructions that combine source and destination, by index: 1 CMP, 2 BIT,
/// 3 BIC, 4 BIS, 5 ADD, 6 SUB (0 is MOV, which does not read the destination: each
/// caller stores it itself). Gives the word to store (none for CMP and BIT), the PS bits
/// kept and the new N Z V C. One definition for the general executor and the fast forms.
#[inline(always)]
pub(crate) fn word_op(i: u8, s: u16, d: u16) -> (Option<u16>, u16, u16) {
    match i {
        1 => (None, 0, sub16(s, d).1),
        2 => (None, psw::C, nz16(s & d)),
        3 => (Some(d & !s), psw::C, nz16(d & !s)),
        4 => (Some(d | s), psw::C, nz16(d | s)),
        5 => {
            let (r, f) = add16(d, s);
            (Some(r), 0, nz16(r) | f)
        }
        _ => {
            let (r, f) = sub16(d, s);
            (Some(r), 0, f)
        }
    }
}

/// Whether the branch `op` is taken with the flags in `ps` (BR always).
#[inline(always)]
pub(crate) const fn branch_taken(op: Op, ps: u16) -> bool {
    let (n, z) = (ps & psw::N != 0, ps & psw::Z != 0);
    let (v, c) = (ps & psw::V != 0, ps & psw::C != 0);
    match op {
        Op::Br => true,
        Op::Bne => !z,
        Op::Beq => z,
        Op::Bpl => !n,
        Op::Bmi => n,
        Op::Bvc => !v,
        Op::Bvs => v,
        Op::Bcc => !c,
        Op::Bcs => c,
        Op::Bge => n == v,
        Op::Blt => n != v,
        Op::Bgt => !z && n == v,
        Op::Ble => z || n != v,
        Op::Bhi => !c && !z,
        _ => c || z,
    }
}

/// The [`word_op`] index of CMP, BIT, BIC, BIS, ADD and SUB.
#[inline(always)]
pub(crate) fn word_op_index(op: Op) -> u8 {
    match op {
        Op::Cmp => 1,
        Op::Bit => 2,
        Op::Bic => 3,
        Op::Bis => 4,
        Op::Add => 5,
        _ => 6,
    }
}

/// `a - b` on bytes and its N Z V C flags (CMPB).
#[inline(always)]
pub(crate) fn sub8(a: u8, b: u8) -> u16 {
    let r = a.wrapping_sub(b);
    let v = if (a ^ b) & (a ^ r) & 0x80 != 0 {
        psw::V
    } else {
        0
    };
    let c = if a < b { psw::C } else { 0 };
    nz8(r) | v | c
}

impl Cpu {
    #[inline(always)]
    fn rd_w<B: Bus>(&mut self, bus: &mut B, addr: u16) -> R<u16> {
        self.flag_io(addr);
        self.cycles += B::WAIT_STATES;
        Ok(bus.read_word(addr & !1, self.halt_mode(), self.cycles)?)
    }

    #[inline(always)]
    fn wr_w<B: Bus>(&mut self, bus: &mut B, addr: u16, v: u16) -> R<()> {
        self.flag_io(addr);
        self.cycles += B::WAIT_STATES;
        Ok(bus.write_word(addr & !1, v, self.halt_mode(), self.cycles)?)
    }

    #[inline(always)]
    fn rd_b<B: Bus>(&mut self, bus: &mut B, addr: u16) -> R<u8> {
        self.flag_io(addr);
        self.cycles += B::WAIT_STATES;
        Ok(bus.read_byte(addr, self.halt_mode(), self.cycles)?)
    }

    #[inline(always)]
    fn wr_b<B: Bus>(&mut self, bus: &mut B, addr: u16, v: u8) -> R<()> {
        self.flag_io(addr);
        self.cycles += B::WAIT_STATES;
        Ok(bus.write_byte(addr, v, self.halt_mode(), self.cycles)?)
    }

    #[inline(always)]
    fn fetch<B: Bus>(&mut self, bus: &mut B) -> R<u16> {
        let pc = self.r[7];
        let w = self.rd_w(bus, pc)?;
        self.r[7] = pc.wrapping_add(2);
        Ok(w)
    }

    /// Effective address for modes 1-7. `step` is 1 for byte operands on R0-R5.
    #[inline(always)]
    fn ea<B: Bus>(&mut self, bus: &mut B, mode: u16, r: usize, step: u16) -> R<u16> {
        Ok(match mode {
            1 => self.r[r],
            2 => {
                let a = self.r[r];
                self.r[r] = a.wrapping_add(step);
                a
            }
            3 => {
                let a = self.r[r];
                self.r[r] = a.wrapping_add(2);
                self.rd_w(bus, a)?
            }
            4 => {
                let a = self.r[r].wrapping_sub(step);
                self.r[r] = a;
                a
            }
            5 => {
                let a = self.r[r].wrapping_sub(2);
                self.r[r] = a;
                self.rd_w(bus, a)?
            }
            6 => {
                let x = self.fetch(bus)?;
                self.r[r].wrapping_add(x)
            }
            _ => {
                let x = self.fetch(bus)?;
                let a = self.r[r].wrapping_add(x);
                self.rd_w(bus, a)?
            }
        })
    }

    #[inline(always)]
    fn loc_w<B: Bus>(&mut self, bus: &mut B, mode: u16, r: usize) -> R<Loc> {
        if mode == 0 {
            Ok(Loc::Reg(r))
        } else {
            Ok(Loc::Mem(self.ea(bus, mode, r, 2)?))
        }
    }

    #[inline(always)]
    fn loc_b<B: Bus>(&mut self, bus: &mut B, mode: u16, r: usize) -> R<Loc> {
        if mode == 0 {
            Ok(Loc::Reg(r))
        } else {
            let step = if r < 6 { 1 } else { 2 };
            Ok(Loc::Mem(self.ea(bus, mode, r, step)?))
        }
    }

    #[inline(always)]
    fn get_w<B: Bus>(&mut self, bus: &mut B, l: Loc) -> R<u16> {
        match l {
            Loc::Reg(r) => Ok(self.r[r]),
            Loc::Mem(a) => self.rd_w(bus, a),
        }
    }

    #[inline(always)]
    fn put_w<B: Bus>(&mut self, bus: &mut B, l: Loc, v: u16) -> R<()> {
        match l {
            Loc::Reg(r) => {
                self.r[r] = v;
                Ok(())
            }
            Loc::Mem(a) => self.wr_w(bus, a, v),
        }
    }

    #[inline(always)]
    fn get_b<B: Bus>(&mut self, bus: &mut B, l: Loc) -> R<u8> {
        match l {
            Loc::Reg(r) => Ok(self.r[r] as u8),
            Loc::Mem(a) => self.rd_b(bus, a),
        }
    }

    /// Stores a byte into the low half of a register or into memory.
    #[inline(always)]
    fn put_b<B: Bus>(&mut self, bus: &mut B, l: Loc, v: u8) -> R<()> {
        match l {
            Loc::Reg(r) => {
                self.r[r] = (self.r[r] & 0xff00) | v as u16;
                Ok(())
            }
            Loc::Mem(a) => self.wr_b(bus, a, v),
        }
    }

    /// A byte write that first reads the byte, as the VM2 does for MOVB, CLRB and MFPS.
    #[inline(always)]
    fn put_b_rmw<B: Bus>(&mut self, bus: &mut B, l: Loc, v: u8) -> R<()> {
        if let Loc::Mem(a) = l {
            self.rd_b(bus, a)?;
        }
        self.put_b(bus, l, v)
    }

    #[inline(always)]
    fn flags(&mut self, mask_keep: u16, set: u16) {
        self.ps = (self.ps & (mask_keep | !0o17)) | set;
    }

    #[inline(always)]
    fn charge(&mut self, t: u16) {
        self.cycles += t as u64;
    }

    #[inline(always)]
    fn branch(&mut self, word: u16, cond: bool) {
        if cond {
            let off = (word as u8 as i8 as i16 as u16).wrapping_mul(2);
            self.r[7] = self.r[7].wrapping_add(off);
            self.charge(timing::BRANCH_TAKEN_EXTRA);
        }
    }

    fn pop<B: Bus>(&mut self, bus: &mut B) -> R<u16> {
        let sp = self.r[6];
        let v = self.rd_w(bus, sp)?;
        self.r[6] = sp.wrapping_add(2);
        Ok(v)
    }

    fn push<B: Bus>(&mut self, bus: &mut B, v: u16) -> R<()> {
        let sp = self.r[6].wrapping_sub(2);
        self.r[6] = sp;
        self.wr_w(bus, sp, v)
    }

    /// RTI and RTT: pop PC, then PS with the VM2's loading rule.
    fn return_from_interrupt<B: Bus>(&mut self, bus: &mut B) -> R<()> {
        let pc = self.pop(bus)?;
        self.r[7] = pc;
        let ps = self.pop(bus)?;
        if pc >= 0o160000 {
            self.set_ps(ps);
        } else {
            self.set_ps((self.ps & 0o400) | (ps & 0o377));
        }
        Ok(())
    }

    /// Executes one instruction word (PC already points past it).
    #[inline(always)]
    pub(crate) fn execute<B: Bus>(&mut self, bus: &mut B, w: u16) -> R<()> {
        let e = self.table[w as usize];
        let op = e.op;
        // The form's cost, found once per opcode when the table was built; only
        // data-dependent extras are added below.
        self.cycles += e.cost as u64;
        let fast = e.fast();
        if fast != 0 {
            return self.fast_double(bus, w, fast);
        }
        let dm = (w >> 3) & 7;
        let dr = (w & 7) as usize;
        let sm = (w >> 9) & 7;
        let sr = ((w >> 6) & 7) as usize;
        match op {
            // ---- double operand, word ----
            Op::Mov => {
                let s = if sm == 0 {
                    self.r[sr]
                } else {
                    let a = self.ea(bus, sm, sr, 2)?;
                    self.rd_w(bus, a)?
                };
                let d = self.loc_w(bus, dm, dr)?;
                self.put_w(bus, d, s)?;
                self.flags(psw::C, nz16(s));
            }
            Op::Cmp | Op::Bit | Op::Bic | Op::Bis | Op::Add | Op::Sub => {
                let sl = self.loc_w(bus, sm, sr)?;
                let s = self.get_w(bus, sl)?;
                let dl = self.loc_w(bus, dm, dr)?;
                let d = self.get_w(bus, dl)?;
                let (r, keep, f) = word_op(word_op_index(op), s, d);
                if let Some(r) = r {
                    self.put_w(bus, dl, r)?;
                }
                self.flags(keep, f);
            }
            // ---- double operand, byte ----
            Op::Movb => {
                let sl = self.loc_b(bus, sm, sr)?;
                let s = self.get_b(bus, sl)?;
                let dl = self.loc_b(bus, dm, dr)?;
                match dl {
                    Loc::Reg(r) => self.r[r] = s as i8 as i16 as u16,
                    Loc::Mem(_) => self.put_b_rmw(bus, dl, s)?,
                }
                self.flags(psw::C, nz8(s));
            }
            Op::Cmpb | Op::Bitb => {
                let sl = self.loc_b(bus, sm, sr)?;
                let s = self.get_b(bus, sl)?;
                let dl = self.loc_b(bus, dm, dr)?;
                let d = self.get_b(bus, dl)?;
                if op == Op::Cmpb {
                    self.flags(0, sub8(s, d));
                } else {
                    self.flags(psw::C, nz8(s & d));
                }
            }
            Op::Bicb | Op::Bisb => {
                let sl = self.loc_b(bus, sm, sr)?;
                let s = self.get_b(bus, sl)?;
                let dl = self.loc_b(bus, dm, dr)?;
                let d = self.get_b(bus, dl)?;
                let r = if op == Op::Bicb { d & !s } else { d | s };
                self.put_b(bus, dl, r)?;
                self.flags(psw::C, nz8(r));
            }
            // ---- single operand, word ----
            Op::Clr => {
                let l = self.loc_w(bus, dm, dr)?;
                self.put_w(bus, l, 0)?;
                self.flags(0, psw::Z);
            }
            Op::Tst => {
                let l = self.loc_w(bus, dm, dr)?;
                let d = self.get_w(bus, l)?;
                self.flags(0, nz16(d));
            }
            Op::Com
            | Op::Inc
            | Op::Dec
            | Op::Neg
            | Op::Adc
            | Op::Sbc
            | Op::Ror
            | Op::Rol
            | Op::Asr
            | Op::Asl => {
                let l = self.loc_w(bus, dm, dr)?;
                let d = self.get_w(bus, l)?;
                let c_in = self.ps & psw::C;
                let (r, vc) = single_word(op, d, c_in);
                self.put_w(bus, l, r)?;
                self.flags(0, nz16(r) | vc);
            }
            Op::Swab => {
                let l = self.loc_w(bus, dm, dr)?;
                let d = self.get_w(bus, l)?;
                let r = d.rotate_left(8);
                self.put_w(bus, l, r)?;
                self.flags(0, nz8(r as u8));
            }
            Op::Sxt => {
                let n = self.ps & psw::N != 0;
                let l = self.loc_w(bus, dm, dr)?;
                self.put_w(bus, l, if n { 0xffff } else { 0 })?;
                self.flags(psw::N | psw::C, if n { 0 } else { psw::Z });
            }
            // ---- single operand, byte ----
            Op::Clrb => {
                let l = self.loc_b(bus, dm, dr)?;
                self.put_b_rmw(bus, l, 0)?;
                self.flags(0, psw::Z);
            }
            Op::Tstb => {
                let l = self.loc_b(bus, dm, dr)?;
                let d = self.get_b(bus, l)?;
                self.flags(0, nz8(d));
            }
            Op::Comb
            | Op::Incb
            | Op::Decb
            | Op::Negb
            | Op::Adcb
            | Op::Sbcb
            | Op::Rorb
            | Op::Rolb
            | Op::Asrb
            | Op::Aslb => {
                let l = self.loc_b(bus, dm, dr)?;
                let d = self.get_b(bus, l)?;
                let c_in = self.ps & psw::C;
                let (r, vc) = single_byte(op, d, c_in);
                self.put_b(bus, l, r)?;
                self.flags(0, nz8(r) | vc);
            }
            Op::Mtps => {
                let l = self.loc_b(bus, dm, dr)?;
                let s = self.get_b(bus, l)? as u16;
                let ps = if self.halt_mode() {
                    (self.ps & 0o400) | s
                } else {
                    (self.ps & (0o400 | psw::T)) | (s & !psw::T)
                };
                self.set_ps(ps);
            }
            Op::Mfps => {
                let v = self.ps as u8;
                let l = self.loc_b(bus, dm, dr)?;
                match l {
                    Loc::Reg(r) => self.r[r] = v as i8 as i16 as u16,
                    Loc::Mem(_) => self.put_b_rmw(bus, l, v)?,
                }
                self.flags(psw::C, nz8(v));
            }
            // ---- EIS ----
            Op::Mul => {
                let l = self.loc_w(bus, dm, dr)?;
                let s = self.get_w(bus, l)? as i16 as i32;
                let p = (self.r[sr] as i16 as i32) * s;
                self.r[sr] = (p >> 16) as u16;
                self.r[sr | 1] = p as u16;
                let c = if p != p as i16 as i32 { psw::C } else { 0 };
                let n = if p < 0 { psw::N } else { 0 };
                let z = if p == 0 { psw::Z } else { 0 };
                self.flags(0, n | z | c);
            }
            Op::Div => {
                let l = self.loc_w(bus, dm, dr)?;
                let s = self.get_w(bus, l)? as i16 as i32;
                let dividend = (((self.r[sr] as u32) << 16) | self.r[sr | 1] as u32) as i32;
                if s == 0 {
                    self.cycles += timing::DIV_BY_ZERO_EXTRA as u64;
                    self.flags(0, psw::V | psw::C);
                } else if dividend == i32::MIN && s == -1 {
                    self.cycles += timing::DIV_OVERFLOW_EXTRA as u64;
                    self.flags(0, psw::V);
                } else {
                    let q = dividend / s;
                    let rem = dividend % s;
                    if q != q as i16 as i32 {
                        self.cycles += timing::DIV_OVERFLOW_EXTRA as u64;
                        self.flags(0, psw::V);
                    } else {
                        self.r[sr | 1] = rem as u16;
                        self.r[sr] = q as u16;
                        self.flags(0, nz16(q as u16));
                    }
                }
            }
            Op::Ash => {
                let l = self.loc_w(bus, dm, dr)?;
                let n = self.get_w(bus, l)? & 0o77;
                let v = self.r[sr];
                let (r, c, ov, _) = ash16(v, n);
                self.r[sr] = r;
                self.flags(0, nz16(r) | c | ov);
                self.cycles += (timing::shift_steps(n) * timing::ASH_PER_SHIFT) as u64;
            }
            Op::Ashc => {
                let l = self.loc_w(bus, dm, dr)?;
                let n = self.get_w(bus, l)? & 0o77;
                let v = ((self.r[sr] as u32) << 16) | self.r[sr | 1] as u32;
                let (r, c, ov, _) = ash32(v, n);
                self.r[sr] = (r >> 16) as u16;
                self.r[sr | 1] = r as u16;
                let n_f = if r & 0x8000_0000 != 0 { psw::N } else { 0 };
                let z_f = if r == 0 { psw::Z } else { 0 };
                self.flags(0, n_f | z_f | c | ov);
                self.cycles += (timing::shift_steps(n) * timing::ASHC_PER_SHIFT) as u64;
            }
            Op::Xor => {
                let s = self.r[sr];
                let l = self.loc_w(bus, dm, dr)?;
                let d = self.get_w(bus, l)?;
                let r = d ^ s;
                self.put_w(bus, l, r)?;
                self.flags(psw::C, nz16(r));
            }
            Op::Sob => {
                let v = self.r[sr].wrapping_sub(1);
                self.r[sr] = v;
                if v != 0 {
                    self.r[7] = self.r[7].wrapping_sub((w & 0o77) * 2);
                } else {
                    self.cycles -= timing::SOB_EXIT_SAVES as u64;
                }
            }
            Op::Fis => {
                // FIS enters HALT mode (vector 010) when SEL bit 7 is clear; with it set,
                // the reserved-instruction path is charged by `fault`, and the model takes
                // longer to get there than a reserved opcode does.
                if bus.sel() & 0o200 != 0 {
                    self.charge(timing::FIS_TRAP_EXTRA);
                    return Err(Fault::Reserved);
                }
                self.charge(timing::FIS_HALT_ENTRY);
                self.enter_halt(bus, 0o010);
            }
            // ---- branches ----
            Op::Br
            | Op::Bne
            | Op::Beq
            | Op::Bpl
            | Op::Bmi
            | Op::Bvc
            | Op::Bvs
            | Op::Bcc
            | Op::Bcs
            | Op::Bge
            | Op::Blt
            | Op::Bgt
            | Op::Ble
            | Op::Bhi
            | Op::Blos => self.branch(w, branch_taken(op, self.ps)),
            // ---- control ----
            Op::Jmp => {
                if dm == 0 {
                    return Err(Fault::Illegal);
                }
                let a = self.ea(bus, dm, dr, 2)?;
                self.r[7] = a;
            }
            Op::Jsr => {
                if dm == 0 {
                    return Err(Fault::Illegal);
                }
                let a = self.ea(bus, dm, dr, 2)?;
                let v = self.r[sr];
                self.push(bus, v)?;
                self.r[sr] = self.r[7];
                self.r[7] = a;
            }
            Op::Rts => {
                self.r[7] = self.r[dr];
                let v = self.pop(bus)?;
                self.r[dr] = v;
            }
            Op::Mark => {
                self.r[6] = self.r[7].wrapping_add((w & 0o77) * 2);
                self.r[7] = self.r[5];
                let v = self.pop(bus)?;
                self.r[5] = v;
            }
            Op::Emt | Op::Trap | Op::Iot | Op::Bpt => {
                let vector = match op {
                    Op::Emt => 0o30,
                    Op::Trap => 0o34,
                    Op::Iot => 0o20,
                    _ => 0o14,
                };
                if self.halt_mode() {
                    // In HALT mode the frame is CPC/CPS, the USER state HALT mode was
                    // entered from, not the HALT-mode PC and PS: the gate-level model
                    // pushes them and its handler's RTI returns to USER mode at CPC
                    // (tools/vm2-halt.py, scenarios "EMT/IOT/BPT in HALT mode"; TRAP did
                    // the same in a run not recorded). An interrupt taken in HALT mode
                    // pushes the HALT-mode PC and PS (the module docs of `cpu`).
                    self.r[7] = self.cpc;
                    self.ps = self.cps;
                }
                self.user_trap(bus, vector);
            }
            Op::Halt => {
                self.enter_halt(bus, 0o170);
            }
            Op::Wait => {
                self.waiting = true;
                self.notify();
            }
            Op::Rti => {
                self.return_from_interrupt(bus)?;
                self.trace_after_rti = self.ps & psw::T != 0;
            }
            Op::Rtt => {
                self.return_from_interrupt(bus)?;
                // UKNCBTL (hardware.md §1.1 [UKN]) skips the next trap/interrupt check
                // only when the popped PS has T; without T, a pending interrupt is taken
                // at once.
                if self.ps & psw::T != 0 {
                    self.set_skip_trace();
                }
            }
            Op::Reset => {
                self.evnt = false;
                bus.reset(self.cycles);
                self.notify();
            }
            Op::Ccc => {
                let bits = w & 0o17;
                if w & 0o20 != 0 {
                    self.ps |= bits;
                } else {
                    self.ps &= !bits;
                }
            }
            // ---- HALT mode only ----
            Op::Start | Op::Step => {
                if !self.halt_mode() {
                    // In USER mode the reserved trap is the whole cost (the model).
                    self.cycles -= e.cost as u64;
                    return Err(Fault::Reserved);
                }
                self.r[7] = self.cpc;
                self.set_ps(self.cps);
                if op == Op::Step {
                    self.set_skip_trace();
                }
            }
            Op::Rsel => {
                if !self.halt_mode() {
                    // In USER mode the reserved trap is the whole cost (the model).
                    self.cycles -= e.cost as u64;
                    return Err(Fault::Reserved);
                }
                self.r[0] = bus.sel();
            }
            Op::Mfus => {
                if !self.halt_mode() {
                    // In USER mode the reserved trap is the whole cost (the model).
                    self.cycles -= e.cost as u64;
                    return Err(Fault::Reserved);
                }
                let a = self.r[5];
                let v = bus.read_word(a & !1, false, self.cycles)?;
                self.r[5] = a.wrapping_add(2);
                self.r[0] = v;
                self.notify();
            }
            Op::Mtus => {
                if !self.halt_mode() {
                    // In USER mode the reserved trap is the whole cost (the model).
                    self.cycles -= e.cost as u64;
                    return Err(Fault::Reserved);
                }
                let a = self.r[5].wrapping_sub(2);
                self.r[5] = a;
                bus.write_word(a & !1, self.r[0], false, self.cycles)?;
                self.notify();
            }
            Op::Rcpc | Op::Rcps | Op::Wcpc | Op::Wcps => {
                if !self.halt_mode() {
                    // In USER mode the reserved trap is the whole cost (the model).
                    self.cycles -= e.cost as u64;
                    return Err(Fault::Reserved);
                }
                match op {
                    Op::Rcpc => self.r[0] = self.cpc,
                    Op::Rcps => self.r[0] = self.cps,
                    Op::Wcpc => self.cpc = self.r[0],
                    _ => self.cps = self.r[0] & 0o777,
                }
            }
            Op::Op30 => {
                if !self.halt_mode() {
                    // In USER mode the reserved trap is the whole cost (the model).
                    self.cycles -= e.cost as u64;
                    return Err(Fault::Reserved);
                }
                self.op30();
            }
            Op::Reserved => return Err(Fault::Reserved),
        }
        Ok(())
    }

    /// The word double-operand instructions whose operands are both `R` or `(R)` with R0-R6
    /// (the decode table's [`crate::decode::Fast`] forms): the same semantics as the general
    /// path, without the addressing-mode dispatch.
    #[inline(always)]
    fn fast_double<B: Bus>(&mut self, bus: &mut B, w: u16, fast: u8) -> R<()> {
        use crate::decode::Fast;
        let sr = ((w >> 6) & 7) as usize;
        let dr = (w & 7) as usize;
        let s = if w & 0o7000 == 0 {
            self.r[sr]
        } else {
            let a = self.r[sr];
            self.rd_w(bus, a)?
        };
        let dmem = w & 0o70 != 0;
        let da = self.r[dr];
        if fast == Fast::MOV {
            if dmem {
                self.wr_w(bus, da, s)?;
            } else {
                self.r[dr] = s;
            }
            self.flags(psw::C, nz16(s));
            return Ok(());
        }
        let d = if dmem {
            self.rd_w(bus, da)?
        } else {
            self.r[dr]
        };
        // `Fast` numbers MOV..SUB from 1, `word_op` from 0.
        let (r, keep, f) = word_op(fast - Fast::MOV, s, d);
        if let Some(r) = r {
            if dmem {
                self.wr_w(bus, da, r)?;
            } else {
                self.r[dr] = r;
            }
        }
        self.flags(keep, f);
        Ok(())
    }

    /// HALT-mode instruction 000030, as UKNCBTL describes it: clear R0, then until bit 7
    /// of R0 or R2 is set, shift R1 left, shift C into the low byte of R2 (sign-extending
    /// it) and into R3, and count in R0. Flags: Z from R0, N V C cleared.
    fn op30(&mut self) {
        self.r[0] = 0;
        let c = self.ps & psw::C;
        while self.r[0] & 0o200 == 0 && self.r[2] & 0o200 == 0 {
            self.r[1] <<= 1;
            let low = ((self.r[2] as u8 as u16) << 1) | c;
            self.r[2] = if low & 0o200 != 0 { 0xff00 } else { 0 } | (low & 0xff);
            self.r[3] = (self.r[3] << 1) | c;
            self.r[0] += 1;
        }
        self.flags(0, if self.r[0] == 0 { psw::Z } else { 0 });
    }
}

/// Defines the function giving the result and the V/C bits of the read-modify-write
/// single-operand instructions for one operand width, so that the word and byte forms share
/// one definition.
macro_rules! single_op {
    ($(#[$doc:meta])* $name:ident, $t:ty,
     $com:ident, $inc:ident, $dec:ident, $neg:ident, $adc:ident, $sbc:ident,
     $ror:ident, $rol:ident, $asr:ident) => {
        $(#[$doc])*
        #[inline(always)]
        pub(crate) fn $name(op: Op, d: $t, c_in: u16) -> ($t, u16) {
            const TOP: u32 = <$t>::BITS - 1;
            const SIGN: $t = 1 << TOP;
            let c = c_in as $t;
            // V = N xor C after a shift or rotate.
            let shifted = |r: $t, out: $t| {
                let n = r >> TOP;
                (r, if n ^ out != 0 { psw::V } else { 0 } | out as u16)
            };
            match op {
                Op::$com => (!d, psw::C),
                Op::$inc => {
                    let r = d.wrapping_add(1);
                    (r, if r == SIGN { psw::V } else { 0 } | c_in)
                }
                Op::$dec => {
                    let r = d.wrapping_sub(1);
                    (r, if r == SIGN - 1 { psw::V } else { 0 } | c_in)
                }
                Op::$neg => {
                    let r = d.wrapping_neg();
                    (r, if r == SIGN { psw::V } else { 0 } | if r != 0 { psw::C } else { 0 })
                }
                Op::$adc => {
                    let r = d.wrapping_add(c);
                    let v = if d == SIGN - 1 && c != 0 { psw::V } else { 0 };
                    let cy = if d == <$t>::MAX && c != 0 { psw::C } else { 0 };
                    (r, v | cy)
                }
                Op::$sbc => {
                    let r = d.wrapping_sub(c);
                    let v = if d == SIGN && c != 0 { psw::V } else { 0 };
                    let cy = if d == 0 && c != 0 { psw::C } else { 0 };
                    (r, v | cy)
                }
                Op::$ror => shifted((d >> 1) | (c << TOP), d & 1),
                Op::$rol => shifted((d << 1) | c, d >> TOP),
                Op::$asr => shifted((d >> 1) | (d & SIGN), d & 1),
                _ => shifted(d << 1, d >> TOP),
            }
        }
    };
}

single_op!(
    /// COM INC DEC NEG ADC SBC ROR ROL ASR ASL on a word.
    single_word, u16, Com, Inc, Dec, Neg, Adc, Sbc, Ror, Rol, Asr
);
single_op!(
    /// The byte forms COMB .. ASLB.
    single_byte, u8, Comb, Incb, Decb, Negb, Adcb, Sbcb, Rorb, Rolb, Asrb
);

/// ASH: shift a word by a signed 6-bit count. Returns result, C, V, bits shifted.
/// C is the last bit shifted out; V is set if the sign changed at any step.
pub(crate) fn ash16(v: u16, n: u16) -> (u16, u16, u16, u16) {
    let count = if n & 0o40 != 0 {
        n as i16 - 0o100
    } else {
        n as i16
    };
    let mut r = v;
    let mut c = 0;
    let mut ov = 0;
    if count > 0 {
        for _ in 0..count {
            c = r >> 15;
            let nr = r << 1;
            if (nr ^ r) & 0x8000 != 0 {
                ov = psw::V;
            }
            r = nr;
        }
    } else if count < 0 {
        for _ in 0..(-count) {
            c = r & 1;
            r = ((r as i16) >> 1) as u16;
        }
    }
    (r, c, ov, count.unsigned_abs())
}

/// ASHC: the same on the 32-bit pair.
pub(crate) fn ash32(v: u32, n: u16) -> (u32, u16, u16, u16) {
    let count = if n & 0o40 != 0 {
        n as i16 - 0o100
    } else {
        n as i16
    };
    let mut r = v;
    let mut c = 0;
    let mut ov = 0;
    if count > 0 {
        for _ in 0..count {
            c = (r >> 31) as u16;
            let nr = r << 1;
            if (nr ^ r) & 0x8000_0000 != 0 {
                ov = psw::V;
            }
            r = nr;
        }
    } else if count < 0 {
        for _ in 0..(-count) {
            c = (r & 1) as u16;
            r = ((r as i32) >> 1) as u32;
        }
    }
    (r, c, ov, count.unsigned_abs())
}
