//! The two-pass driver: input frames, statements, labels, sections and emitted bytes.
//!
//! Both passes read the same lines; pass 1 only defines symbols and section sizes, pass 2
//! emits bytes, the listing and the errors (MACRO-11 is a two-pass assembler, manual 1.1).
//! Errors are reported from pass 2 only, so each is reported once; a fact learnt in pass 1
//! that pass 2 cannot see again (a forward reference in `.BLKW`, say) is kept by line index
//! and reported when pass 2 reaches that line.
//!
//! Sections. Outputs here are absolute, so sections are placed as follows (choices, since
//! no linker runs): with no section directive the program is in the absolute section
//! `. ABS.` from 000000 (as `.ASECT`); `.PSECT name,ABS` is another absolute section from 0;
//! relocatable sections (`.CSECT`, `.PSECT` without ABS) are placed one after another, in
//! the order they first appear, each at an even address, starting from
//! `Options::relocatable_base` (000000 unless set). Their bases are fixed after pass 1.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::rc::Rc;

use crate::error::{Diagnostic, ErrorLetter};
use crate::instructions::{Form, opcode_table};
use crate::lexer::{Cursor, display_text, sig};
use crate::listing::{ListLine, Listing};
use crate::macros::Macro;
use crate::{Options, Symbol, SymbolKind};

/// Maximum nesting of macro calls, repeat blocks and includes.
const MAX_DEPTH: usize = 200;
/// Maximum lines read in one pass; stops runaway recursion or huge `.REPT`s.
pub(crate) const MAX_LINES: u64 = 1_000_000;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Kind {
    Abs,
    Rel(usize),
    Reg,
}

/// Value of an expression.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Val {
    pub v: u16,
    pub kind: Kind,
    /// Some symbol in it was undefined (taken as 0).
    pub undef: bool,
}

impl Val {
    pub fn abs(v: u16) -> Val {
        Val {
            v,
            kind: Kind::Abs,
            undef: false,
        }
    }
    fn same(&self, o: &Val) -> bool {
        self.v == o.v && self.kind == o.kind
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum SymKind {
    Label,
    Assign,
}

#[derive(Clone, Debug)]
pub(crate) struct Sym {
    pub name: String,
    pub val: Val,
    pub kind: SymKind,
    pub global: bool,
    pub multiple: bool,
    pub defined_pass: u8,
    pub permanent_reg: bool,
    pub defined: bool,
}

pub(crate) struct Section {
    pub name: String,
    pub abs: bool,
    pub base: u16,
    pub loc: u32,
    pub size: u32,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum CondMode {
    Plain,
    IfTrue,
    IfFalse,
    Both,
}

#[derive(Clone, Copy)]
pub(crate) struct Cond {
    pub parent_active: bool,
    pub test: bool,
    pub mode: CondMode,
}

impl Cond {
    fn active(&self) -> bool {
        self.parent_active
            && match self.mode {
                CondMode::Plain | CondMode::IfTrue => self.test,
                CondMode::IfFalse => !self.test,
                CondMode::Both => true,
            }
    }
}

pub(crate) enum FrameKind {
    File {
        path: Option<PathBuf>,
    },
    Expansion {
        cond_depth: usize,
        name: String,
        narg: Option<u16>,
    },
}

pub(crate) struct Frame {
    pub kind: FrameKind,
    pub lines: Rc<Vec<Vec<u8>>>,
    pub next: usize,
    /// File name used in messages.
    pub file: Rc<str>,
    /// For expansions: the line of the call in `file`.
    pub origin_line: u32,
}

/// What a block being collected will become.
pub(crate) enum CollectKind {
    Macro(Macro),
    Rept(u16),
    Irp { param: String, args: Vec<Vec<u8>> },
}

pub(crate) struct Collect {
    pub kind: CollectKind,
    pub depth: u32,
    pub lines: Vec<Vec<u8>>,
}

pub(crate) struct Source {
    pub name: Rc<str>,
    pub path: Option<PathBuf>,
    pub lines: Rc<Vec<Vec<u8>>>,
}

/// Bytes emitted by the current line, for the listing.
#[derive(Clone, Copy)]
pub(crate) struct Emitted {
    pub val: u16,
    pub word: bool,
}

#[derive(Default)]
pub(crate) struct LineState {
    pub errs: Vec<(ErrorLetter, String)>,
    pub loc: Option<u16>,
    pub code: Vec<Emitted>,
    pub value: Option<u16>,
    /// The listing control directive without arguments: listed only with `.LIST LD`.
    pub level_directive: bool,
}

pub(crate) struct ListFlags {
    pub level: i32,
    pub me: bool,
    pub meb: bool,
    pub cnd: bool,
    pub md: bool,
    pub ld: bool,
    pub sym: bool,
    pub bin: bool,
    pub loc: bool,
    pub seq: bool,
    pub src: bool,
    pub com: bool,
}

impl Default for ListFlags {
    fn default() -> Self {
        ListFlags {
            level: 0,
            me: false,
            meb: false,
            cnd: true,
            md: true,
            ld: false,
            sym: true,
            bin: true,
            loc: true,
            seq: true,
            src: true,
            com: true,
        }
    }
}

pub(crate) struct Assembler<'o> {
    pub opts: &'o Options,
    pub pass: u8,
    pub syms: HashMap<String, Sym>,
    pub locals: HashMap<(u32, u32), (Val, u8)>,
    pub local_block: u32,
    pub lsb: bool,
    pub sections: Vec<Section>,
    pub section_order: Vec<usize>,
    pub cur_sec: usize,
    pub radix: u32,
    pub ama: bool,
    pub lc: bool,
    pub reg_enabled: bool,
    pub macros: HashMap<String, Rc<Macro>>,
    pub frames: Vec<Frame>,
    pub cond: Vec<Cond>,
    pub collecting: Option<Collect>,
    pub next_created_local: u32,
    pub ended: bool,
    pub start: Option<u16>,
    pub mem: BTreeMap<u16, u8>,
    pub diags: Vec<Diagnostic>,
    pub line: LineState,
    pub line_index: u64,
    pub pass1_errs: HashMap<u64, Vec<(ErrorLetter, String)>>,
    pub listing: Listing,
    pub list: ListFlags,
    pub title: String,
    pub subtitle: String,
    pub ident: String,
    pub limits: Vec<u16>,
    pub prints: Vec<String>,
    pub opcodes: HashMap<&'static str, (u16, Form)>,
    pub include_cache: HashMap<PathBuf, Rc<Vec<Vec<u8>>>>,
    pub sources: Vec<Source>,
    pub next_source: usize,
    pub cur_file: Rc<str>,
    pub cur_line_no: u32,
    pub in_expansion: bool,
    pub last_file: Rc<str>,
    pub last_line: u32,
    /// The current line before case folding, and where the statement being parsed starts
    /// in it (non-zero for the statement of `.IIF`).
    pub raw: Vec<u8>,
    pub raw_off: usize,
    /// Nesting of terms being parsed, bounded so that `<<<<...` cannot exhaust the stack.
    pub term_depth: u32,
}

/// Splits file contents into lines, dropping CR, NUL and form feeds (page breaks).
pub(crate) fn split_lines(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut out: Vec<Vec<u8>> = bytes
        .split(|&b| b == b'\n')
        .map(|l| {
            l.iter()
                .copied()
                .filter(|&b| b != b'\r' && b != 0 && b != 0x0c)
                .collect()
        })
        .collect();
    if bytes.ends_with(b"\n") {
        out.pop();
    }
    out
}

impl<'o> Assembler<'o> {
    pub fn new(opts: &'o Options, sources: Vec<Source>) -> Self {
        let mut a = Assembler {
            opts,
            pass: 1,
            syms: HashMap::new(),
            locals: HashMap::new(),
            local_block: 0,
            lsb: false,
            sections: vec![Section {
                name: ". ABS.".into(),
                abs: true,
                base: 0,
                loc: 0,
                size: 0,
            }],
            section_order: Vec::new(),
            cur_sec: 0,
            radix: 8,
            ama: false,
            lc: false,
            reg_enabled: true,
            macros: HashMap::new(),
            frames: Vec::new(),
            cond: Vec::new(),
            collecting: None,
            next_created_local: 30000,
            ended: false,
            start: None,
            mem: BTreeMap::new(),
            diags: Vec::new(),
            line: LineState::default(),
            line_index: 0,
            pass1_errs: HashMap::new(),
            listing: Listing::default(),
            list: ListFlags::default(),
            title: String::new(),
            subtitle: String::new(),
            ident: String::new(),
            limits: Vec::new(),
            prints: Vec::new(),
            opcodes: opcode_table(),
            include_cache: HashMap::new(),
            sources,
            next_source: 0,
            cur_file: Rc::from(""),
            cur_line_no: 0,
            in_expansion: false,
            last_file: Rc::from(""),
            last_line: 0,
            raw: Vec::new(),
            raw_off: 0,
            term_depth: 0,
        };
        for (i, name) in ["R0", "R1", "R2", "R3", "R4", "R5", "SP", "PC"]
            .iter()
            .enumerate()
        {
            a.syms.insert(
                name.to_string(),
                Sym {
                    name: name.to_string(),
                    val: Val {
                        v: i as u16,
                        kind: Kind::Reg,
                        undef: false,
                    },
                    kind: SymKind::Assign,
                    global: false,
                    multiple: false,
                    defined_pass: 0,
                    permanent_reg: true,
                    defined: true,
                },
            );
        }
        a
    }

    pub fn run(&mut self) {
        self.run_pass(1);
        self.place_sections();
        self.run_pass(2);
        self.fill_limits();
    }

    fn place_sections(&mut self) {
        let mut next = self.opts.relocatable_base as u32;
        for &i in &self.section_order {
            let s = &mut self.sections[i];
            if s.abs {
                continue;
            }
            next = (next + 1) & !1;
            s.base = next as u16;
            next += s.size;
        }
    }

    fn run_pass(&mut self, pass: u8) {
        self.pass = pass;
        self.local_block = 0;
        self.lsb = false;
        for s in &mut self.sections {
            s.loc = 0;
        }
        self.cur_sec = 0;
        self.radix = 8;
        self.ama = false;
        self.lc = false;
        self.reg_enabled = true;
        self.macros.clear();
        self.frames.clear();
        self.cond.clear();
        self.collecting = None;
        self.next_created_local = 30000;
        self.ended = false;
        self.start = None;
        self.line_index = 0;
        self.list = ListFlags::default();
        self.next_source = 0;
        self.limits.clear();
        self.prints.clear();
        if pass == 2 {
            self.mem.clear();
        }
        while let Some(text) = self.next_line() {
            self.line_index += 1;
            if self.line_index > MAX_LINES {
                self.err(
                    ErrorLetter::O,
                    "assembly stopped: more than 1000000 lines read (runaway macro or .REPT?)",
                );
                self.finish_line(&text);
                break;
            }
            self.line = LineState::default();
            if self.pass == 2
                && let Some(errs) = self.pass1_errs.remove(&self.line_index)
            {
                self.line.errs.extend(errs);
            }
            self.process(&text);
            self.finish_line(&text);
            if self.ended {
                break;
            }
        }
        self.line = LineState::default();
        if self.collecting.is_some() {
            self.err(
                ErrorLetter::E,
                "end of source inside a .MACRO/.REPT/.IRP block without .ENDM",
            );
        }
        if !self.cond.is_empty() {
            self.err(
                ErrorLetter::E,
                "end of source inside a conditional block without .ENDC",
            );
        }
        if !self.ended {
            self.err(ErrorLetter::E, "end of source without .END");
        }
        if !self.line.errs.is_empty() {
            self.cur_file = self.last_file.clone();
            self.cur_line_no = self.last_line;
            self.in_expansion = false;
            let t: Vec<u8> = Vec::new();
            self.finish_line_inner(&t, false);
        }
    }

    /// The next line to assemble, stepping through macro expansions, includes and files.
    fn next_line(&mut self) -> Option<Vec<u8>> {
        loop {
            if let Some(f) = self.frames.last_mut() {
                if f.next < f.lines.len() {
                    let text = f.lines[f.next].clone();
                    f.next += 1;
                    match f.kind {
                        FrameKind::File { .. } => {
                            self.cur_file = f.file.clone();
                            self.cur_line_no = f.next as u32;
                            self.in_expansion = false;
                        }
                        FrameKind::Expansion { .. } => {
                            self.cur_file = f.file.clone();
                            self.cur_line_no = f.origin_line;
                            self.in_expansion = true;
                        }
                    }
                    self.last_file = self.cur_file.clone();
                    self.last_line = self.cur_line_no;
                    return Some(text);
                }
                let f = self.frames.pop()?;
                if let FrameKind::Expansion {
                    cond_depth, name, ..
                } = f.kind
                    && self.cond.len() != cond_depth
                {
                    self.line = LineState::default();
                    self.cur_file = f.file.clone();
                    self.cur_line_no = f.origin_line;
                    self.err(
                        ErrorLetter::O,
                        format!("conditional block left open at the end of {name}"),
                    );
                    self.cond.truncate(cond_depth.min(self.cond.len()));
                    let t: Vec<u8> = Vec::new();
                    self.finish_line_inner(&t, false);
                }
                continue;
            }
            let src = self.sources.get(self.next_source)?;
            self.next_source += 1;
            self.frames.push(Frame {
                kind: FrameKind::File {
                    path: src.path.clone(),
                },
                lines: src.lines.clone(),
                next: 0,
                file: src.name.clone(),
                origin_line: 0,
            });
        }
    }

    /// Records an error against the current line.
    pub(crate) fn err(&mut self, letter: ErrorLetter, msg: impl Into<String>) {
        let msg = msg.into();
        if !self
            .line
            .errs
            .iter()
            .any(|(l, m)| *l == letter && *m == msg)
        {
            self.line.errs.push((letter, msg));
        }
    }

    /// An error found in pass 1 that pass 2 would not see: kept for pass 2's line.
    pub(crate) fn err_pass1(&mut self, letter: ErrorLetter, msg: impl Into<String>) {
        if self.pass == 1 {
            self.pass1_errs
                .entry(self.line_index)
                .or_default()
                .push((letter, msg.into()));
        }
    }

    pub(crate) fn bad_syntax(&mut self, c: &Cursor, msg: impl Into<String>) {
        let msg = msg.into();
        match c.peek() {
            Some(b) if b < 0x20 && b != b'\t' => self.err(
                ErrorLetter::I,
                format!("illegal character (code {b:03o}) in the statement"),
            ),
            _ => self.err(ErrorLetter::Q, msg),
        }
    }

    fn finish_line(&mut self, text: &[u8]) {
        let exp = self.in_expansion;
        self.finish_line_inner(text, exp);
    }

    fn finish_line_inner(&mut self, text: &[u8], expansion: bool) {
        if self.pass != 2 {
            return;
        }
        let line = std::mem::take(&mut self.line);
        for (letter, message) in &line.errs {
            let message = if expansion {
                format!("{message} (in a macro or repeat expansion)")
            } else {
                message.clone()
            };
            self.diags.push(Diagnostic {
                file: self.cur_file.to_string(),
                line: self.cur_line_no,
                letter: *letter,
                message,
            });
        }
        let listed = self.listed(&line, expansion);
        if listed {
            let mut letters: Vec<char> = line.errs.iter().map(|(l, _)| l.as_char()).collect();
            letters.sort();
            letters.dedup();
            self.listing.push(ListLine {
                errs: letters.into_iter().collect(),
                seq: if expansion {
                    None
                } else {
                    Some(self.cur_line_no)
                },
                loc: line.loc,
                code: line.code,
                value: line.value,
                text: display_text(text),
                flags: (self.list.seq, self.list.loc, self.list.bin, self.list.src),
            });
        }
    }

    fn listed(&self, line: &LineState, expansion: bool) -> bool {
        if !line.errs.is_empty() {
            return true;
        }
        if line.level_directive && !self.list.ld {
            return false;
        }
        if self.list.level < 0 {
            return false;
        }
        if self.list.level > 0 {
            return true;
        }
        if expansion {
            return self.list.me || (self.list.meb && !line.code.is_empty());
        }
        true
    }

    // ---------------------------------------------------------------- location counter

    pub(crate) fn location(&self) -> Val {
        let s = &self.sections[self.cur_sec];
        Val {
            v: s.loc as u16,
            kind: if s.abs {
                Kind::Abs
            } else {
                Kind::Rel(self.cur_sec)
            },
            undef: false,
        }
    }

    pub(crate) fn cur_abs(&self) -> u16 {
        let s = &self.sections[self.cur_sec];
        s.base.wrapping_add(s.loc as u16)
    }

    pub(crate) fn flatten(&self, v: Val) -> u16 {
        match v.kind {
            Kind::Rel(s) => self.sections[s].base.wrapping_add(v.v),
            _ => v.v,
        }
    }

    pub(crate) fn advance(&mut self, n: u32) {
        let s = &mut self.sections[self.cur_sec];
        s.loc += n;
        if s.loc > 0x10000 {
            s.loc &= 0xFFFF;
            self.err(
                ErrorLetter::A,
                "location counter passed 177777 and wrapped to 000000",
            );
        }
        let s = &mut self.sections[self.cur_sec];
        s.size = s.size.max(s.loc);
    }

    pub(crate) fn set_loc(&mut self, loc: u16) {
        let s = &mut self.sections[self.cur_sec];
        s.loc = loc as u32;
        s.size = s.size.max(s.loc);
    }

    fn note_loc(&mut self) {
        if self.line.loc.is_none() {
            self.line.loc = Some(self.cur_abs());
        }
    }

    /// Makes the location even for word data or an instruction (error B if it was odd).
    pub(crate) fn align_word(&mut self) {
        if self.sections[self.cur_sec].loc & 1 == 1 {
            self.err(
                ErrorLetter::B,
                "word data or instruction at an odd address; moved to the next even address",
            );
            self.advance(1);
        }
    }

    pub(crate) fn emit_byte(&mut self, b: u8) {
        self.note_loc();
        if self.pass == 2 {
            let a = self.cur_abs();
            self.mem.insert(a, b);
            self.line.code.push(Emitted {
                val: b as u16,
                word: false,
            });
        }
        self.advance(1);
    }

    pub(crate) fn emit_word(&mut self, w: u16) {
        self.align_word();
        self.note_loc();
        if self.pass == 2 {
            let a = self.cur_abs();
            self.mem.insert(a, w as u8);
            self.mem.insert(a.wrapping_add(1), (w >> 8) as u8);
            self.line.code.push(Emitted { val: w, word: true });
        }
        self.advance(2);
    }

    // ---------------------------------------------------------------- symbols

    pub(crate) fn symbol_value(&mut self, name: &str) -> Val {
        let key = sig(name);
        if let Some(s) = self.syms.get(&key)
            && s.defined
        {
            let v = s.val;
            if s.multiple {
                self.err(
                    ErrorLetter::D,
                    format!("{key} is defined more than once; its first value is used"),
                );
            }
            return v;
        }
        if let Some(&(op, _)) = self.opcodes.get(key.as_str()) {
            return Val::abs(op);
        }
        if self.pass == 2 {
            self.err(ErrorLetter::U, format!("undefined symbol {key}"));
        }
        Val {
            v: 0,
            kind: Kind::Abs,
            undef: true,
        }
    }

    pub(crate) fn is_defined(&self, name: &str) -> bool {
        let key = sig(name);
        self.syms.get(&key).is_some_and(|s| s.defined)
    }

    pub(crate) fn local_value(&mut self, n: u32) -> Val {
        match self.locals.get(&(self.local_block, n)) {
            Some(&(v, _)) => v,
            None => {
                if self.pass == 2 {
                    self.err(
                        ErrorLetter::U,
                        format!("local symbol {n}$ is not defined in this local symbol block"),
                    );
                }
                Val {
                    v: 0,
                    kind: Kind::Abs,
                    undef: true,
                }
            }
        }
    }

    fn define_label(&mut self, name: &str, global: bool) {
        let key = sig(name);
        let val = self.location();
        if !self.lsb {
            self.local_block += 1;
        }
        let pass = self.pass;
        match self.syms.get_mut(&key) {
            Some(s) if s.permanent_reg => {
                self.err(
                    ErrorLetter::R,
                    format!("{key} is a register and cannot be a label"),
                );
            }
            Some(s) if s.defined && s.defined_pass == pass => {
                s.multiple = true;
                self.err(
                    ErrorLetter::M,
                    format!("label {key} is defined more than once"),
                );
            }
            Some(s) if s.defined && s.kind == SymKind::Assign && s.defined_pass == pass => {
                s.multiple = true;
                self.err(
                    ErrorLetter::M,
                    format!("{key} is already an assigned symbol"),
                );
            }
            Some(s) => {
                let was = s.val;
                let had = s.defined && s.kind == SymKind::Label;
                let multiple = s.multiple;
                s.val = val;
                s.kind = SymKind::Label;
                s.defined = true;
                s.defined_pass = pass;
                s.global |= global;
                if multiple && pass == 2 {
                    self.err(
                        ErrorLetter::M,
                        format!("label {key} is defined more than once"),
                    );
                } else if pass == 2 && had && !was.same(&val) {
                    self.err(
                        ErrorLetter::P,
                        format!(
                            "label {key} moved between passes ({:06o} then {:06o})",
                            self.flatten(was),
                            self.flatten(val)
                        ),
                    );
                }
            }
            None => {
                self.syms.insert(
                    key.clone(),
                    Sym {
                        name: key,
                        val,
                        kind: SymKind::Label,
                        global,
                        multiple: false,
                        defined_pass: pass,
                        permanent_reg: false,
                        defined: true,
                    },
                );
            }
        }
        self.note_loc();
    }

    pub(crate) fn define_local(&mut self, n: u32) {
        let key = (self.local_block, n);
        let val = self.location();
        let pass = self.pass;
        match self.locals.get(&key).copied() {
            Some((_, p)) if p == pass => {
                self.err(
                    ErrorLetter::P,
                    format!("local symbol {n}$ is defined twice in one local symbol block"),
                );
            }
            Some((old, _)) => {
                if !old.same(&val) {
                    self.err(
                        ErrorLetter::P,
                        format!("local symbol {n}$ moved between passes"),
                    );
                }
                self.locals.insert(key, (val, pass));
            }
            None => {
                self.locals.insert(key, (val, pass));
            }
        }
        self.note_loc();
    }

    pub(crate) fn assign(&mut self, name: &str, val: Val, global: bool) {
        let key = sig(name);
        let pass = self.pass;
        match self.syms.get_mut(&key) {
            Some(s) if s.permanent_reg && self.reg_enabled => {
                self.err(
                    ErrorLetter::R,
                    format!("{key} is a standard register symbol (use .DSABL REG to redefine)"),
                );
            }
            Some(s) if s.kind == SymKind::Label && s.defined => {
                s.multiple = true;
                self.err(
                    ErrorLetter::M,
                    format!("{key} is a label and cannot be assigned"),
                );
            }
            Some(s) => {
                s.val = val;
                s.kind = SymKind::Assign;
                s.defined = !val.undef || s.defined;
                if !val.undef {
                    s.defined = true;
                }
                s.defined_pass = pass;
                s.global |= global;
                s.permanent_reg = false;
            }
            None => {
                if val.undef && pass == 1 {
                    return;
                }
                self.syms.insert(
                    key.clone(),
                    Sym {
                        name: key,
                        val,
                        kind: SymKind::Assign,
                        global,
                        multiple: false,
                        defined_pass: pass,
                        permanent_reg: false,
                        defined: true,
                    },
                );
            }
        }
    }

    pub(crate) fn new_local_block(&mut self) {
        self.local_block += 1;
    }

    // ---------------------------------------------------------------- conditionals

    /// The unfolded source text of `text[start..end]` of the statement being parsed.
    pub(crate) fn raw_slice(&self, start: usize, end: usize) -> Vec<u8> {
        let a = (self.raw_off + start).min(self.raw.len());
        let b = (self.raw_off + end).min(self.raw.len()).max(a);
        self.raw[a..b].to_vec()
    }

    pub(crate) fn cond_active(&self) -> bool {
        self.cond.last().is_none_or(|c| c.active())
    }

    pub(crate) fn push_cond(&mut self, test: bool) {
        let parent_active = self.cond_active();
        self.cond.push(Cond {
            parent_active,
            test,
            mode: CondMode::Plain,
        });
    }

    // ---------------------------------------------------------------- lines

    fn process(&mut self, raw: &[u8]) {
        let folded: Vec<u8>;
        let text: &[u8] = if self.lc {
            raw
        } else {
            folded = raw.iter().map(|b| b.to_ascii_uppercase()).collect();
            &folded
        };
        if raw.len() > 132 {
            self.err(
                ErrorLetter::L,
                format!("line is {} characters long; MACRO-11 allows 132", raw.len()),
            );
        }
        if self.collecting.is_some() {
            self.collect_line(text, raw);
            return;
        }
        self.raw = raw.to_vec();
        self.raw_off = 0;
        if !self.cond_active() {
            self.inactive_line(text);
            return;
        }
        self.statement(text);
    }

    /// The operator of a line (after its labels), upper-cased and cut to 6 characters.
    pub(crate) fn operator_of(text: &[u8]) -> Option<String> {
        let mut c = Cursor::new(text);
        loop {
            c.skip_ws();
            let save = c.pos;
            if c.peek().is_some_and(|b| b.is_ascii_digit()) {
                while c.peek().is_some_and(|b| b.is_ascii_digit()) {
                    c.pos += 1;
                }
                if c.peek() == Some(b'$') && c.peek_at(1) == Some(b':') {
                    c.pos += 2;
                    continue;
                }
                return None;
            }
            let s = c.symbol()?;
            c.skip_ws();
            if c.peek() == Some(b':') {
                c.pos += 1;
                if c.peek() == Some(b':') {
                    c.pos += 1;
                }
                continue;
            }
            let _ = save;
            return Some(sig(&s));
        }
    }

    fn inactive_line(&mut self, text: &[u8]) {
        let op = Self::operator_of(text).unwrap_or_default();
        match op.as_str() {
            ".IF" | ".IFEQ" | ".IFNE" | ".IFGT" | ".IFLT" | ".IFGE" | ".IFLE" | ".IFDF"
            | ".IFNDF" | ".IFZ" | ".IFNZ" | ".IFG" | ".IFL" => {
                self.cond.push(Cond {
                    parent_active: false,
                    test: false,
                    mode: CondMode::Plain,
                });
            }
            ".IFF" | ".IFT" | ".IFTF" | ".ENDC" => {
                let mut c = Cursor::new(text);
                self.skip_to_operator(&mut c);
                self.directive(&op, &mut c);
            }
            _ => {}
        }
        if !self.list.cnd {
            self.line.level_directive = true;
        }
    }

    fn skip_to_operator(&mut self, c: &mut Cursor) {
        loop {
            c.skip_ws();
            let save = c.pos;
            if c.peek().is_some_and(|b| b.is_ascii_digit()) {
                while c.peek().is_some_and(|b| b.is_ascii_digit()) {
                    c.pos += 1;
                }
                if c.peek() == Some(b'$') && c.peek_at(1) == Some(b':') {
                    c.pos += 2;
                    continue;
                }
                c.pos = save;
                return;
            }
            if c.symbol().is_none() {
                c.pos = save;
                return;
            }
            c.skip_ws();
            if c.peek() == Some(b':') {
                c.pos += 1;
                if c.peek() == Some(b':') {
                    c.pos += 1;
                }
                continue;
            }
            c.pos = save;
            return;
        }
    }

    fn collect_line(&mut self, text: &[u8], raw: &[u8]) {
        let op = Self::operator_of(text).unwrap_or_default();
        let Some(col) = self.collecting.as_mut() else {
            return;
        };
        match op.as_str() {
            ".MACRO" | ".IRP" | ".IRPC" | ".REPT" => col.depth += 1,
            ".ENDM" | ".ENDR" => col.depth -= 1,
            _ => {}
        }
        if col.depth > 0 {
            col.lines.push(raw.to_vec());
            if !self.list.md {
                self.line.level_directive = true;
            }
            return;
        }
        if let Some(col) = self.collecting.take() {
            self.end_collect(col);
        }
    }

    /// Runs one statement.
    pub(crate) fn statement(&mut self, text: &[u8]) {
        let mut c = Cursor::new(text);
        loop {
            c.skip_ws();
            let save = c.pos;
            match c.peek() {
                None | Some(b';') => return,
                Some(b) if b.is_ascii_digit() => {
                    let start = c.pos;
                    while c.peek().is_some_and(|b| b.is_ascii_digit()) {
                        c.pos += 1;
                    }
                    if c.peek() == Some(b'$') && c.peek_at(1) == Some(b':') {
                        let n: u32 = std::str::from_utf8(&text[start..c.pos])
                            .ok()
                            .and_then(|s| s.parse().ok())
                            .unwrap_or(0);
                        c.pos += 2;
                        if n == 0 || n > 65535 {
                            self.err(ErrorLetter::Q, "a local label is 1$ to 65535$");
                        } else {
                            self.define_local(n);
                        }
                        continue;
                    }
                    c.pos = save;
                    self.data_words(&mut c);
                    return;
                }
                Some(b) if crate::lexer::is_sym_start(b) => {
                    let name = c.symbol().unwrap_or_default();
                    let after_name = c.pos;
                    c.skip_ws();
                    if c.peek() == Some(b':') {
                        c.pos += 1;
                        let global = c.peek() == Some(b':');
                        if global {
                            c.pos += 1;
                        }
                        if name == "." {
                            self.err(ErrorLetter::Q, "'.' cannot be a label");
                        } else {
                            self.define_label(&name, global);
                        }
                        continue;
                    }
                    if c.peek() == Some(b'=') {
                        c.pos += 1;
                        let global = c.peek() == Some(b'=');
                        if global {
                            c.pos += 1;
                        }
                        if c.peek() == Some(b':') {
                            c.pos += 1;
                        }
                        self.assignment(&name, global, &mut c);
                        return;
                    }
                    self.operator(&name, save, after_name, &mut c);
                    return;
                }
                Some(_) => {
                    self.data_words(&mut c);
                    return;
                }
            }
        }
    }

    fn assignment(&mut self, name: &str, global: bool, c: &mut Cursor) {
        let v = self.expr(c);
        self.expect_end(c);
        if name == "." {
            self.note_loc();
            if v.undef {
                self.err_pass1(
                    ErrorLetter::U,
                    "'.' set from an expression with a forward reference",
                );
                return;
            }
            let cur = self.cur_sec;
            match v.kind {
                Kind::Rel(s) if s == cur => self.set_loc(v.v),
                Kind::Abs if self.sections[cur].abs => self.set_loc(v.v),
                _ => self.err(
                    ErrorLetter::A,
                    "'.' can only be set to an address in the current section",
                ),
            }
            self.line.loc = Some(self.cur_abs());
            return;
        }
        self.line.value = Some(self.flatten(v));
        if v.undef && self.pass == 2 {
            // the U error is already recorded by the expression
        }
        self.assign(name, v, global);
    }

    fn operator(&mut self, name: &str, start: usize, after_name: usize, c: &mut Cursor) {
        let key = sig(name);
        if let Some(m) = self.macros.get(&key).cloned() {
            self.note_loc();
            self.call_macro(&m, c);
            return;
        }
        if key.starts_with('.') && self.directive(&key, c) {
            return;
        }
        if let Some(&(op, form)) = self.opcodes.get(key.as_str()) {
            let next = c.s.get(after_name).copied();
            if form == Form::NoOperand
                && matches!(next, Some(b'!' | b'+' | b'&' | b'-' | b'*' | b'/'))
            {
                c.pos = start;
                self.data_words(c);
                return;
            }
            self.instruction(&key, op, form, c);
            self.expect_end(c);
            return;
        }
        c.pos = start;
        self.data_words(c);
    }

    /// A statement with no operator: a list of words (`.WORD` implied).
    pub(crate) fn data_words(&mut self, c: &mut Cursor) {
        loop {
            let v = self.expr_opt(c);
            let w = v.map_or(0, |v| self.flatten(v));
            self.emit_word(w);
            if !c.eat(b',') {
                break;
            }
        }
        self.expect_end(c);
    }

    pub(crate) fn expect_end(&mut self, c: &mut Cursor) {
        if !c.at_end() {
            let at = c.clone();
            let rest = display_text(c.rest_of_statement());
            self.bad_syntax(
                &at,
                format!("unexpected text '{rest}' at the end of the statement"),
            );
        }
    }

    // ---------------------------------------------------------------- sections

    pub(crate) fn switch_section(&mut self, name: &str, abs: bool) {
        let idx = match self.sections.iter().position(|s| s.name == name) {
            Some(i) => i,
            None => {
                self.sections.push(Section {
                    name: name.to_string(),
                    abs,
                    base: 0,
                    loc: 0,
                    size: 0,
                });
                self.sections.len() - 1
            }
        };
        if !self.section_order.contains(&idx) {
            self.section_order.push(idx);
        }
        self.cur_sec = idx;
        if !self.lsb {
            self.new_local_block();
        }
        self.note_loc();
    }

    fn fill_limits(&mut self) {
        let lo = self.mem.keys().next().copied().unwrap_or(0);
        let hi = self
            .mem
            .keys()
            .next_back()
            .map_or(0, |&h| ((h as u32 + 2) & !1) as u16);
        for &a in &self.limits.clone() {
            self.mem.insert(a, lo as u8);
            self.mem.insert(a.wrapping_add(1), (lo >> 8) as u8);
            self.mem.insert(a.wrapping_add(2), hi as u8);
            self.mem.insert(a.wrapping_add(3), (hi >> 8) as u8);
        }
    }

    // ---------------------------------------------------------------- includes

    pub(crate) fn include(&mut self, name: &str) {
        if self.frames.len() >= MAX_DEPTH {
            self.err(ErrorLetter::O, "includes nested too deep");
            return;
        }
        let mut candidates: Vec<PathBuf> = Vec::new();
        let here = self.frames.iter().rev().find_map(|f| match &f.kind {
            FrameKind::File { path } => Some(path.clone()),
            _ => None,
        });
        if let Some(Some(p)) = here
            && let Some(dir) = p.parent()
        {
            candidates.push(dir.join(name));
        }
        for d in &self.opts.include_dirs {
            candidates.push(d.join(name));
        }
        if candidates.is_empty() {
            candidates.push(PathBuf::from(name));
        }
        let found = candidates.iter().find(|p| p.is_file()).cloned();
        let Some(path) = found else {
            let tried: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
            self.err(
                ErrorLetter::A,
                format!(
                    ".INCLUDE file {name} not found (tried {})",
                    tried.join(", ")
                ),
            );
            return;
        };
        let lines = match self.include_cache.get(&path) {
            Some(l) => l.clone(),
            None => match std::fs::read(&path) {
                Ok(b) => {
                    let l = Rc::new(split_lines(&b));
                    self.include_cache.insert(path.clone(), l.clone());
                    l
                }
                Err(e) => {
                    self.err(
                        ErrorLetter::A,
                        format!(".INCLUDE file {} cannot be read: {e}", path.display()),
                    );
                    return;
                }
            },
        };
        self.frames.push(Frame {
            kind: FrameKind::File {
                path: Some(path.clone()),
            },
            lines,
            next: 0,
            file: Rc::from(path.display().to_string().as_str()),
            origin_line: 0,
        });
    }

    pub(crate) fn push_expansion(&mut self, name: String, lines: Vec<Vec<u8>>, narg: Option<u16>) {
        if lines.len() as u64 > MAX_LINES {
            self.err(
                ErrorLetter::O,
                format!(
                    "{name} would expand to {} lines; at most {MAX_LINES} are allowed",
                    lines.len()
                ),
            );
            return;
        }
        if self.frames.len() >= MAX_DEPTH {
            self.err(
                ErrorLetter::O,
                format!(
                    "macro and repeat blocks nested deeper than {MAX_DEPTH} (recursive {name}?)"
                ),
            );
            return;
        }
        self.frames.push(Frame {
            kind: FrameKind::Expansion {
                cond_depth: self.cond.len(),
                name,
                narg,
            },
            lines: Rc::new(lines),
            next: 0,
            file: self.cur_file.clone(),
            origin_line: self.cur_line_no,
        });
    }

    /// `.MEXIT`: leaves the innermost macro or repeat expansion.
    pub(crate) fn mexit(&mut self) {
        let last = self
            .frames
            .iter()
            .rposition(|f| matches!(f.kind, FrameKind::Expansion { .. }));
        let Some(i) = last else {
            self.err(ErrorLetter::O, ".MEXIT outside a macro or repeat block");
            return;
        };
        if let FrameKind::Expansion { cond_depth, .. } = self.frames[i].kind {
            self.cond.truncate(cond_depth.min(self.cond.len()));
        }
        self.frames.truncate(i);
    }

    /// Positional-argument count of the innermost macro call, if inside one.
    pub(crate) fn current_narg(&self) -> Option<u16> {
        self.frames.iter().rev().find_map(|f| match f.kind {
            FrameKind::Expansion { narg, .. } => narg,
            _ => None,
        })
    }

    // ---------------------------------------------------------------- results

    pub(crate) fn symbol_list(&self) -> Vec<Symbol> {
        let mut v: Vec<Symbol> = self
            .syms
            .values()
            .filter(|s| !s.permanent_reg)
            .map(|s| Symbol {
                name: s.name.clone(),
                value: self.flatten(s.val),
                kind: if !s.defined {
                    SymbolKind::Undefined
                } else if s.val.kind == Kind::Reg {
                    SymbolKind::Register
                } else if s.kind == SymKind::Label {
                    SymbolKind::Label
                } else {
                    SymbolKind::Assigned
                },
                global: s.global,
                section: match s.val.kind {
                    Kind::Rel(i) => Some(self.sections[i].name.clone()),
                    _ => None,
                },
            })
            .collect();
        v.sort_by(|a, b| a.name.cmp(&b.name));
        v
    }
}
