//! Instruction semantics. One `match` on the decoded [`Op`]; operand fields come from the
//! instruction word. The addressing modes and the instructions the run loop's fast path
//! also runs (module `fast`) are written once, over the [`Core`] trait (registers, bus
//! transfers, condition codes), which the executor ([`Exec`]) and the fast path each
//! implement on their own state.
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
pub(crate) enum Loc {
    Reg(usize),
    Mem(u16),
}

pub(crate) type R<T> = Result<T, Fault>;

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
/// caller stores it itself). Gives the word to store (none for CMP and BIT) and the
/// condition codes as [`Core::cc`] takes them (V C bits kept, N and Z as the result
/// sign-extended, V and C). One definition for the general executor and the fast path.
#[inline(always)]
pub(crate) fn alu(i: u8, s: u16, d: u16) -> (Option<u16>, u16, u32, u16) {
    match i {
        1 => {
            let (r, f) = sub16(s, d);
            (None, 0, w32(r), f & 0o3)
        }
        2 => (None, psw::C, w32(s & d), 0),
        3 => {
            let r = d & !s;
            (Some(r), psw::C, w32(r), 0)
        }
        4 => {
            let r = d | s;
            (Some(r), psw::C, w32(r), 0)
        }
        5 => {
            let (r, f) = add16(d, s);
            (Some(r), 0, w32(r), f)
        }
        _ => {
            let (r, f) = sub16(d, s);
            (Some(r), 0, w32(r), f & 0o3)
        }
    }
}

/// A word result sign-extended: the N and Z that [`Core::cc`] takes from it (N bit 31, Z
/// the low 16 bits zero).
#[inline(always)]
pub(crate) fn w32(v: u16) -> u32 {
    v as i16 as i32 as u32
}

/// A byte result sign-extended, as [`w32`].
#[inline(always)]
pub(crate) fn b32(v: u8) -> u32 {
    v as i8 as i32 as u32
}

/// PS bits N and Z of a [`w32`]-style result.
#[inline(always)]
pub(crate) fn nz_bits(nz: u32) -> u16 {
    ((nz >> 31) as u16) << 3 | ((nz as u16 == 0) as u16) << 2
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

/// The byte double-operand instructions, by the index [`Core::double_b_at`] takes.
pub(crate) const DOUBLES_B: [Op; 5] = [Op::Movb, Op::Cmpb, Op::Bitb, Op::Bicb, Op::Bisb];

/// The [`alu`] index of MOV, CMP, BIT, BIC, BIS, ADD and SUB (MOV 0, see
/// [`Core::double_at`]).
#[inline(always)]
pub(crate) fn word_op_index(op: Op) -> u8 {
    match op {
        Op::Mov => 0,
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

/// The CPU state an instruction works on, as the general executor ([`Exec`]: the [`Cpu`]
/// and its bus) and the fast path (module `fast`: locals of its loop) each hold it. The
/// operand flow and the instructions both of them run ([`Core::operate`]) are written
/// once, here, over it; each holder gives its own register file, bus transfers (with their
/// wait states and the I/O-page flag) and condition codes.
pub(crate) trait Core {
    /// Register `i`, 7 being the PC.
    fn reg(&self, i: usize) -> u16;
    /// Sets register `i`.
    fn set(&mut self, i: usize, v: u16);
    /// Reads a word (address bit 0 ignored).
    fn rd_w(&mut self, a: u16) -> R<u16>;
    /// Writes a word (address bit 0 ignored).
    fn wr_w(&mut self, a: u16, v: u16) -> R<()>;
    /// Reads a byte.
    fn rd_b(&mut self, a: u16) -> R<u8>;
    /// Writes a byte.
    fn wr_b(&mut self, a: u16, v: u8) -> R<()>;
    /// The whole PS.
    fn psw(&self) -> u16;
    /// Sets the PS's condition codes and the rest as `p` (CCC and SCC only change the
    /// former).
    fn set_psw(&mut self, p: u16);
    /// Sets N and Z from `nz` (a result sign-extended, [`w32`] or [`b32`]) and V and C to
    /// `vc`, keeping the V or C bits of `keep`.
    fn cc(&mut self, keep: u16, nz: u32, vc: u16);
    /// The C bit as PS bit 0.
    fn carry(&self) -> u16;
    /// The N bit.
    fn negative(&self) -> bool;
    /// The clock, for the extras the decode table's cost does not include.
    fn clock(&mut self) -> &mut u64;

    #[inline(always)]
    fn fetch(&mut self) -> R<u16> {
        let pc = self.reg(7);
        let w = self.rd_w(pc)?;
        self.set(7, pc.wrapping_add(2));
        Ok(w)
    }

    /// Effective address for modes 1-7. `step` is 1 for byte operands on R0-R5.
    #[inline(always)]
    fn ea(&mut self, mode: u16, r: usize, step: u16) -> R<u16> {
        Ok(match mode {
            1 => self.reg(r),
            2 => {
                let a = self.reg(r);
                self.set(r, a.wrapping_add(step));
                a
            }
            3 => {
                let a = self.reg(r);
                self.set(r, a.wrapping_add(2));
                self.rd_w(a)?
            }
            4 => {
                let a = self.reg(r).wrapping_sub(step);
                self.set(r, a);
                a
            }
            5 => {
                let a = self.reg(r).wrapping_sub(2);
                self.set(r, a);
                self.rd_w(a)?
            }
            6 => {
                let x = self.fetch()?;
                self.reg(r).wrapping_add(x)
            }
            _ => {
                let x = self.fetch()?;
                let a = self.reg(r).wrapping_add(x);
                self.rd_w(a)?
            }
        })
    }

    #[inline(always)]
    fn loc_w(&mut self, mode: u16, r: usize) -> R<Loc> {
        if mode == 0 {
            Ok(Loc::Reg(r))
        } else {
            Ok(Loc::Mem(self.ea(mode, r, 2)?))
        }
    }

    #[inline(always)]
    fn loc_b(&mut self, mode: u16, r: usize) -> R<Loc> {
        if mode == 0 {
            Ok(Loc::Reg(r))
        } else {
            let step = if r < 6 { 1 } else { 2 };
            Ok(Loc::Mem(self.ea(mode, r, step)?))
        }
    }

    #[inline(always)]
    fn get_w(&mut self, l: Loc) -> R<u16> {
        match l {
            Loc::Reg(r) => Ok(self.reg(r)),
            Loc::Mem(a) => self.rd_w(a),
        }
    }

    #[inline(always)]
    fn put_w(&mut self, l: Loc, v: u16) -> R<()> {
        match l {
            Loc::Reg(r) => {
                self.set(r, v);
                Ok(())
            }
            Loc::Mem(a) => self.wr_w(a, v),
        }
    }

    #[inline(always)]
    fn get_b(&mut self, l: Loc) -> R<u8> {
        match l {
            Loc::Reg(r) => Ok(self.reg(r) as u8),
            Loc::Mem(a) => self.rd_b(a),
        }
    }

    /// Stores a byte into the low half of a register or into memory.
    #[inline(always)]
    fn put_b(&mut self, l: Loc, v: u8) -> R<()> {
        match l {
            Loc::Reg(r) => {
                let old = self.reg(r);
                self.set(r, (old & 0xff00) | v as u16);
                Ok(())
            }
            Loc::Mem(a) => self.wr_b(a, v),
        }
    }

    /// A byte write that first reads the byte, as the VM2 does for MOVB, CLRB and MFPS.
    #[inline(always)]
    fn put_b_rmw(&mut self, l: Loc, v: u8) -> R<()> {
        if let Loc::Mem(a) = l {
            self.rd_b(a)?;
        }
        self.put_b(l, v)
    }

    #[inline(always)]
    fn branch(&mut self, w: u16, cond: bool) {
        if cond {
            let off = (w as u8 as i8 as i16 as u16).wrapping_mul(2);
            let pc = self.reg(7);
            self.set(7, pc.wrapping_add(off));
            *self.clock() += timing::BRANCH_TAKEN_EXTRA as u64;
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> R<u16> {
        let sp = self.reg(6);
        let v = self.rd_w(sp)?;
        self.set(6, sp.wrapping_add(2));
        Ok(v)
    }

    #[inline(always)]
    fn push(&mut self, v: u16) -> R<()> {
        let sp = self.reg(6).wrapping_sub(2);
        self.set(6, sp);
        self.wr_w(sp, v)
    }

    /// A word double-operand instruction, `i` its [`alu`] index (0 MOV, which does not
    /// read the destination), on the source value `s` and the destination `dl`.
    #[inline(always)]
    fn double_at(&mut self, i: u8, s: u16, dl: Loc) -> R<()> {
        if i == 0 {
            self.put_w(dl, s)?;
            self.cc(psw::C, w32(s), 0);
            return Ok(());
        }
        let d = self.get_w(dl)?;
        let (r, keep, nz, vc) = alu(i, s, d);
        if let Some(r) = r {
            self.put_w(dl, r)?;
        }
        self.cc(keep, nz, vc);
        Ok(())
    }

    /// A byte double-operand instruction, `DOUBLES_B[i]`, on the source byte `s` and the
    /// destination `dl`.
    #[inline(always)]
    fn double_b_at(&mut self, i: u8, s: u8, dl: Loc) -> R<()> {
        match i {
            0 => {
                match dl {
                    Loc::Reg(r) => self.set(r, s as i8 as i16 as u16),
                    Loc::Mem(_) => self.put_b_rmw(dl, s)?,
                }
                self.cc(psw::C, b32(s), 0);
            }
            1 => {
                let d = self.get_b(dl)?;
                self.cc(0, b32(s.wrapping_sub(d)), sub8(s, d) & 0o3);
            }
            2 => {
                let d = self.get_b(dl)?;
                self.cc(psw::C, b32(s & d), 0);
            }
            _ => {
                let d = self.get_b(dl)?;
                let r = if i == 3 { d & !s } else { d | s };
                self.put_b(dl, r)?;
                self.cc(psw::C, b32(r), 0);
            }
        }
        Ok(())
    }

    /// A word single-operand instruction of CLR-ASL (the opcode group 0050-0063) on `l`.
    #[inline(always)]
    fn single_at(&mut self, op: Op, l: Loc) -> R<()> {
        match op {
            Op::Clr => {
                self.put_w(l, 0)?;
                self.cc(0, 0, 0);
            }
            Op::Tst => {
                let d = self.get_w(l)?;
                self.cc(0, w32(d), 0);
            }
            _ => {
                let d = self.get_w(l)?;
                let c_in = self.carry();
                let (r, vc) = single_word(op, d, c_in);
                self.put_w(l, r)?;
                self.cc(0, w32(r), vc);
            }
        }
        Ok(())
    }

    /// Their byte forms (1050-1063) on `l`.
    #[inline(always)]
    fn single_b_at(&mut self, op: Op, l: Loc) -> R<()> {
        match op {
            Op::Clrb => {
                self.put_b_rmw(l, 0)?;
                self.cc(0, 0, 0);
            }
            Op::Tstb => {
                let d = self.get_b(l)?;
                self.cc(0, b32(d), 0);
            }
            _ => {
                let d = self.get_b(l)?;
                let c_in = self.carry();
                let (r, vc) = single_byte(op, d, c_in);
                self.put_b(l, r)?;
                self.cc(0, b32(r), vc);
            }
        }
        Ok(())
    }

    /// The instructions that can neither change PS bits 4-8 nor take a trap by themselves
    /// (a bus error, and JMP or JSR to a register, aside), in any addressing mode, the
    /// decode table's cost already charged: the double- and single-operand word and byte
    /// instructions, MFPS, XOR, SOB, the branches, JMP, JSR, RTS, MARK and the
    /// condition-code operators. False for any other `op`, with nothing done.
    #[inline(always)]
    fn operate(&mut self, w: u16, op: Op) -> R<bool> {
        let dm = (w >> 3) & 7;
        let dr = (w & 7) as usize;
        let sm = (w >> 9) & 7;
        let sr = ((w >> 6) & 7) as usize;
        match op {
            // ---- double operand ----
            Op::Mov | Op::Cmp | Op::Bit | Op::Bic | Op::Bis | Op::Add | Op::Sub => {
                let sl = self.loc_w(sm, sr)?;
                let s = self.get_w(sl)?;
                let dl = self.loc_w(dm, dr)?;
                self.double_at(word_op_index(op), s, dl)?;
            }
            Op::Movb | Op::Cmpb | Op::Bitb | Op::Bicb | Op::Bisb => {
                let sl = self.loc_b(sm, sr)?;
                let s = self.get_b(sl)?;
                let dl = self.loc_b(dm, dr)?;
                let i = match op {
                    Op::Movb => 0,
                    Op::Cmpb => 1,
                    Op::Bitb => 2,
                    Op::Bicb => 3,
                    _ => 4,
                };
                self.double_b_at(i, s, dl)?;
            }
            // ---- single operand ----
            Op::Clr
            | Op::Tst
            | Op::Com
            | Op::Inc
            | Op::Dec
            | Op::Neg
            | Op::Adc
            | Op::Sbc
            | Op::Ror
            | Op::Rol
            | Op::Asr
            | Op::Asl => {
                let l = self.loc_w(dm, dr)?;
                self.single_at(op, l)?;
            }
            Op::Swab => {
                let l = self.loc_w(dm, dr)?;
                let d = self.get_w(l)?;
                let r = d.rotate_left(8);
                self.put_w(l, r)?;
                self.cc(0, b32(r as u8), 0);
            }
            Op::Sxt => {
                // N unchanged, Z its complement: the result's own N and Z.
                let r = if self.negative() { 0xffff } else { 0 };
                let l = self.loc_w(dm, dr)?;
                self.put_w(l, r)?;
                self.cc(psw::C, w32(r), 0);
            }
            Op::Clrb
            | Op::Tstb
            | Op::Comb
            | Op::Incb
            | Op::Decb
            | Op::Negb
            | Op::Adcb
            | Op::Sbcb
            | Op::Rorb
            | Op::Rolb
            | Op::Asrb
            | Op::Aslb => {
                let l = self.loc_b(dm, dr)?;
                self.single_b_at(op, l)?;
            }
            Op::Mfps => {
                let v = self.psw() as u8;
                let l = self.loc_b(dm, dr)?;
                match l {
                    Loc::Reg(r) => self.set(r, v as i8 as i16 as u16),
                    Loc::Mem(_) => self.put_b_rmw(l, v)?,
                }
                self.cc(psw::C, b32(v), 0);
            }
            Op::Xor => {
                let s = self.reg(sr);
                let l = self.loc_w(dm, dr)?;
                let d = self.get_w(l)?;
                let r = d ^ s;
                self.put_w(l, r)?;
                self.cc(psw::C, w32(r), 0);
            }
            Op::Sob => {
                let v = self.reg(sr).wrapping_sub(1);
                self.set(sr, v);
                if v != 0 {
                    let pc = self.reg(7);
                    self.set(7, pc.wrapping_sub((w & 0o77) * 2));
                } else {
                    *self.clock() -= timing::SOB_EXIT_SAVES as u64;
                }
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
            | Op::Blos => {
                let taken = branch_taken(op, self.psw());
                self.branch(w, taken);
            }
            // ---- control ----
            Op::Jmp => {
                if dm == 0 {
                    return Err(Fault::Illegal);
                }
                let a = self.ea(dm, dr, 2)?;
                self.set(7, a);
            }
            Op::Jsr => {
                if dm == 0 {
                    return Err(Fault::Illegal);
                }
                let a = self.ea(dm, dr, 2)?;
                let v = self.reg(sr);
                self.push(v)?;
                let link = self.reg(7);
                self.set(sr, link);
                self.set(7, a);
            }
            Op::Rts => {
                let target = self.reg(dr);
                self.set(7, target);
                let v = self.pop()?;
                self.set(dr, v);
            }
            Op::Mark => {
                let pc = self.reg(7);
                self.set(6, pc.wrapping_add((w & 0o77) * 2));
                let r5 = self.reg(5);
                self.set(7, r5);
                let v = self.pop()?;
                self.set(5, v);
            }
            Op::Ccc => {
                let bits = w & 0o17;
                let p = self.psw();
                self.set_psw(if w & 0o20 != 0 { p | bits } else { p & !bits });
            }
            _ => return Ok(false),
        }
        Ok(true)
    }
}

/// The general executor's [`Core`]: the CPU's own registers and PS, and its bus in the
/// address space of its mode.
pub(crate) struct Exec<'a, B: Bus> {
    cpu: &'a mut Cpu,
    bus: &'a mut B,
}

impl<B: Bus> Core for Exec<'_, B> {
    #[inline(always)]
    fn reg(&self, i: usize) -> u16 {
        self.cpu.r[i]
    }

    #[inline(always)]
    fn set(&mut self, i: usize, v: u16) {
        self.cpu.r[i] = v;
    }

    #[inline(always)]
    fn rd_w(&mut self, a: u16) -> R<u16> {
        let c = &mut *self.cpu;
        c.flag_io(a);
        c.cycles += B::WAIT_STATES;
        Ok(self.bus.read_word(a & !1, c.halt_mode(), c.cycles)?)
    }

    #[inline(always)]
    fn wr_w(&mut self, a: u16, v: u16) -> R<()> {
        let c = &mut *self.cpu;
        c.flag_io(a);
        c.cycles += B::WAIT_STATES;
        Ok(self.bus.write_word(a & !1, v, c.halt_mode(), c.cycles)?)
    }

    #[inline(always)]
    fn rd_b(&mut self, a: u16) -> R<u8> {
        let c = &mut *self.cpu;
        c.flag_io(a);
        c.cycles += B::WAIT_STATES;
        Ok(self.bus.read_byte(a, c.halt_mode(), c.cycles)?)
    }

    #[inline(always)]
    fn wr_b(&mut self, a: u16, v: u8) -> R<()> {
        let c = &mut *self.cpu;
        c.flag_io(a);
        c.cycles += B::WAIT_STATES;
        Ok(self.bus.write_byte(a, v, c.halt_mode(), c.cycles)?)
    }

    #[inline(always)]
    fn psw(&self) -> u16 {
        self.cpu.ps
    }

    #[inline(always)]
    fn set_psw(&mut self, p: u16) {
        self.cpu.ps = p;
    }

    #[inline(always)]
    fn cc(&mut self, keep: u16, nz: u32, vc: u16) {
        self.cpu.flags(keep, nz_bits(nz) | vc);
    }

    #[inline(always)]
    fn carry(&self) -> u16 {
        self.cpu.ps & psw::C
    }

    #[inline(always)]
    fn negative(&self) -> bool {
        self.cpu.ps & psw::N != 0
    }

    #[inline(always)]
    fn clock(&mut self) -> &mut u64 {
        &mut self.cpu.cycles
    }
}

impl Cpu {
    /// The CPU and `bus` as the shared operand flow's [`Core`].
    #[inline(always)]
    fn core<'a, B: Bus>(&'a mut self, bus: &'a mut B) -> Exec<'a, B> {
        Exec { cpu: self, bus }
    }

    #[inline(always)]
    fn flags(&mut self, mask_keep: u16, set: u16) {
        self.ps = (self.ps & (mask_keep | !0o17)) | set;
    }

    #[inline(always)]
    fn charge(&mut self, t: u16) {
        self.cycles += t as u64;
    }

    /// RTI and RTT: pop PC, then PS with the VM2's loading rule.
    fn return_from_interrupt<B: Bus>(&mut self, bus: &mut B) -> R<()> {
        let pc = self.core(bus).pop()?;
        self.r[7] = pc;
        let ps = self.core(bus).pop()?;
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
        let sr = ((w >> 6) & 7) as usize;
        match op {
            // The instructions the fast path runs too: their flow is shared.
            Op::Mov
            | Op::Cmp
            | Op::Bit
            | Op::Bic
            | Op::Bis
            | Op::Add
            | Op::Sub
            | Op::Movb
            | Op::Cmpb
            | Op::Bitb
            | Op::Bicb
            | Op::Bisb
            | Op::Clr
            | Op::Tst
            | Op::Com
            | Op::Inc
            | Op::Dec
            | Op::Neg
            | Op::Adc
            | Op::Sbc
            | Op::Ror
            | Op::Rol
            | Op::Asr
            | Op::Asl
            | Op::Swab
            | Op::Sxt
            | Op::Clrb
            | Op::Tstb
            | Op::Comb
            | Op::Incb
            | Op::Decb
            | Op::Negb
            | Op::Adcb
            | Op::Sbcb
            | Op::Rorb
            | Op::Rolb
            | Op::Asrb
            | Op::Aslb
            | Op::Mfps
            | Op::Xor
            | Op::Sob
            | Op::Br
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
            | Op::Blos
            | Op::Jmp
            | Op::Jsr
            | Op::Rts
            | Op::Mark
            | Op::Ccc => {
                let done = self.core(bus).operate(w, op)?;
                debug_assert!(done, "{op:?} is one of Core::operate's");
            }
            Op::Mtps => {
                let l = self.core(bus).loc_b(dm, dr)?;
                let s = self.core(bus).get_b(l)? as u16;
                let ps = if self.halt_mode() {
                    (self.ps & 0o400) | s
                } else {
                    (self.ps & (0o400 | psw::T)) | (s & !psw::T)
                };
                self.set_ps(ps);
            }
            // ---- EIS ----
            Op::Mul => {
                let l = self.core(bus).loc_w(dm, dr)?;
                let s = self.core(bus).get_w(l)? as i16 as i32;
                let p = (self.r[sr] as i16 as i32) * s;
                self.r[sr] = (p >> 16) as u16;
                self.r[sr | 1] = p as u16;
                let c = if p != p as i16 as i32 { psw::C } else { 0 };
                let n = if p < 0 { psw::N } else { 0 };
                let z = if p == 0 { psw::Z } else { 0 };
                self.flags(0, n | z | c);
            }
            Op::Div => {
                let l = self.core(bus).loc_w(dm, dr)?;
                let s = self.core(bus).get_w(l)? as i16 as i32;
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
                let l = self.core(bus).loc_w(dm, dr)?;
                let n = self.core(bus).get_w(l)? & 0o77;
                let v = self.r[sr];
                let (r, c, ov, _) = ash16(v, n);
                self.r[sr] = r;
                self.flags(0, nz16(r) | c | ov);
                self.cycles += (timing::shift_steps(n) * timing::ASH_PER_SHIFT) as u64;
            }
            Op::Ashc => {
                let l = self.core(bus).loc_w(dm, dr)?;
                let n = self.core(bus).get_w(l)? & 0o77;
                let v = ((self.r[sr] as u32) << 16) | self.r[sr | 1] as u32;
                let (r, c, ov, _) = ash32(v, n);
                self.r[sr] = (r >> 16) as u16;
                self.r[sr | 1] = r as u16;
                let n_f = if r & 0x8000_0000 != 0 { psw::N } else { 0 };
                let z_f = if r == 0 { psw::Z } else { 0 };
                self.flags(0, n_f | z_f | c | ov);
                self.cycles += (timing::shift_steps(n) * timing::ASHC_PER_SHIFT) as u64;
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
        let (sr, dr) = (((w >> 6) & 7) as usize, (w & 7) as usize);
        let at = |mem: bool, r: usize, cpu: &Cpu| {
            if mem { Loc::Mem(cpu.r[r]) } else { Loc::Reg(r) }
        };
        let sl = at(w & 0o7000 != 0, sr, self);
        let dl = at(w & 0o70 != 0, dr, self);
        let mut x = self.core(bus);
        let s = x.get_w(sl)?;
        // `Fast` numbers MOV..SUB from 1, `alu` from 0.
        x.double_at(fast - Fast::MOV, s, dl)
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
