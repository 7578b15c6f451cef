//! Instruction timing, in CPU clock (CLC) periods at 8 MHz.
//!
//! The tables are UKNCBTL's measurements of the K1801VM2 (hardware.md §1.6, decimal
//! numbers). UKNCBTL loads `T` into an idle counter and then spends `T` more clock calls,
//! so one instruction costs `T + 1` periods; [`cost`] adds that one.
//!
//! UNCONFIRMED for the DVK: the tables were measured on the UKNC, whose DRAM wait states may
//! differ from the MS 1201.02's. Every number lives here, so a better measurement changes
//! one table and nothing else. The tables are indexed by addressing mode only; PC modes
//! (`#n`, `@#n`) cost what the corresponding register modes cost.

/// Cycles actually charged for an instruction whose table entry is `t`.
#[inline(always)]
pub const fn cost(t: u16) -> u32 {
    t as u32 + 1
}

/// MOV (word), BIC, BIS: `[source mode][destination mode]`. SWAB uses `[d][d]`.
pub const MOV: [[u16; 8]; 8] = [
    [11, 34, 34, 51, 34, 55, 51, 67],
    [32, 49, 55, 67, 59, 71, 67, 84],
    [32, 55, 55, 67, 59, 71, 67, 83],
    [37, 67, 67, 79, 71, 84, 79, 96],
    [32, 55, 55, 67, 59, 71, 67, 83],
    [37, 67, 67, 79, 71, 84, 79, 96],
    [41, 57, 63, 76, 63, 76, 75, 92],
    [53, 69, 76, 87, 76, 87, 87, 104],
];

/// MOVB, BICB, BISB, ADD, SUB: `[source mode][destination mode]`.
pub const MOVB: [[u16; 8]; 8] = [
    [11, 37, 43, 55, 47, 59, 59, 71],
    [24, 53, 59, 71, 63, 76, 75, 87],
    [25, 59, 59, 71, 64, 75, 76, 87],
    [37, 71, 71, 84, 75, 87, 87, 99],
    [25, 59, 59, 71, 64, 75, 76, 87],
    [37, 71, 71, 84, 75, 87, 87, 99],
    [41, 61, 67, 79, 67, 79, 84, 95],
    [53, 73, 79, 91, 79, 91, 95, 108],
];

/// CMP(B), BIT(B): `[source mode][destination mode]`.
pub const CMP: [[u16; 8]; 8] = [
    [11, 28, 29, 41, 33, 45, 53, 65],
    [24, 45, 45, 57, 49, 61, 69, 81],
    [25, 45, 45, 57, 49, 61, 69, 81],
    [37, 57, 57, 69, 61, 73, 81, 94],
    [25, 45, 45, 57, 49, 61, 69, 81],
    [37, 57, 57, 69, 61, 73, 81, 94],
    [41, 53, 53, 65, 53, 65, 77, 90],
    [53, 65, 65, 78, 65, 78, 90, 101],
];

/// CLR(B), COM, INC, DEC, NEG, ADC, SBC, ROR, ROL, ASR, ASL (and byte forms), SXT, MFPS.
pub const CLR: [u16; 8] = [11, 28, 35, 47, 35, 47, 47, 63];
/// TST(B).
pub const TST: [u16; 8] = [11, 24, 25, 37, 25, 37, 49, 61];
/// MTPS.
pub const MTPS: [u16; 8] = [24, 41, 41, 53, 41, 53, 65, 77];
/// XOR.
pub const XOR: [u16; 8] = [11, 37, 43, 55, 47, 59, 59, 71];
/// ASH, plus [`PER_SHIFT`] for every bit shifted.
pub const ASH: [u16; 8] = [41, 61, 61, 73, 65, 77, 85, 98];
/// ASHC, plus [`PER_SHIFT`] for every bit shifted.
pub const ASHC: [u16; 8] = [57, 78, 77, 90, 81, 93, 102, 114];
/// Extra cost of each bit position shifted by ASH/ASHC.
pub const PER_SHIFT: u16 = 8;
/// MUL.
pub const MUL: [u16; 8] = [96, 199, 199, 212, 202, 216, 225, 236];
/// DIV.
pub const DIV: [u16; 8] = [128, 232, 231, 244, 235, 248, 256, 269];
/// JMP by destination mode (mode 0 is the illegal-mode trap).
pub const JMP: [u16; 8] = [0, 45, 45, 61, 45, 61, 49, 65];
/// JSR by destination mode.
pub const JSR: [u16; 8] = [0, 69, 69, 86, 69, 86, 73, 89];

/// Conditional branch taken, and BR.
pub const BRANCH_TAKEN: u16 = 37;
/// Conditional branch not taken.
pub const BRANCH_NOT_TAKEN: u16 = 16;
/// SOB that loops.
pub const SOB_LOOP: u16 = 45;
/// SOB that falls through.
pub const SOB_EXIT: u16 = 25;
/// NOP, CCC/SCC and the copy-register instructions RCPC/RCPS/WCPC/WCPS.
pub const NOP: u16 = 16;
/// RTS.
pub const RTS: u16 = 49;
/// RTI, RTT.
pub const RTI: u16 = 89;
/// MARK.
pub const MARK: u16 = 65;
/// BPT.
pub const BPT: u16 = 148;
/// EMT, TRAP, IOT, and every trap or interrupt entry.
pub const EMT: u16 = 156;
/// RESET: 105 + 968 for the INIT pulse ("ТО КМ1801ВМ2", p. 134, via UKNCBTL).
pub const RESET: u16 = 1073;
/// MFUS, MTUS: charged as MOV R,(R)+.
pub const MFUS: u16 = MOV[0][2];
/// START, STEP, RSEL, HALT, WAIT and the 000030 operation: UKNCBTL gives them no table
/// entry, so they cost the bare instruction cycle.
pub const BARE: u16 = 0;
