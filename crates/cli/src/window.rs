//! The desktop window (minifb): the MS 6105 picture, the MS 7004 keyboard, real-time pacing.
//!
//! The window is a thin client of `Machine`: it runs one 50 Hz frame of emulated time
//! (`Machine::run_frame`: 160,000 cycles at 8 MHz, scaled by the speed setting, then the
//! console output moved to the terminal), and redraws the lines that changed. Each picture line is shown twice so that
//! 800 x 286 keeps the monitor's proportions (800 x 572 at --scale 1).
//!
//! Host keys: characters come through the window's text input (so the host layout works),
//! special keys are mapped to the KSM's: Enter, Backspace (rubout), Tab, Esc, arrows, F1-F4
//! = PF1-PF4, keypad, F5 = РУС/ЛАТ. Emulator keys: F9 pause, F10 screenshot (PNG and
//! the screen text), F12 turbo (unthrottled while toggled on), Shift+Insert pastes the host clipboard's text
//! as keystrokes, paced like typing (line ends become CR, Cyrillic gets SO/SI shifts).
//! F8 pauses the machine and opens the debugger's `dvk>` prompt in the terminal the
//! emulator was started from (the window keeps redrawing; `continue` resumes); a
//! breakpoint opens it too. F6 saves a machine snapshot as dvk-NNN.snap.

use anyhow::{Result, anyhow};
use dvk::Machine;
use dvk::board::CPU_HZ;
use dvk::screen::{LINES, Screen, WIDTH};
use ksm::{Key as KsmKey, KeypadKey};
use minifb::{InputCallback, Key, KeyRepeat, Scale, ScaleMode, Window, WindowOptions};
use std::cell::RefCell;
use std::io::IsTerminal;
use std::rc::Rc;
use std::time::{Duration, Instant};

/// Emulation speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// Real time, scaled by a percentage.
    Percent(u32),
    /// As fast as the host allows.
    Max,
}

/// Phosphor colours of the monitor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum Phosphor {
    /// White (the MS 6105).
    #[default]
    White,
    /// Green.
    Green,
    /// Amber.
    Amber,
}

impl Phosphor {
    fn rgb(self) -> u32 {
        match self {
            Phosphor::White => 0x00e8_e8e8,
            Phosphor::Green => 0x0033_ff66,
            Phosphor::Amber => 0x00ff_b000,
        }
    }
}

/// Window settings.
#[derive(Debug, Clone)]
pub struct WindowOpts {
    /// Speed.
    pub speed: Speed,
    /// Integer scale (1 = 800 x 572).
    pub scale: usize,
    /// Colour of lit dots.
    pub phosphor: Phosphor,
}

/// What the window's input callback saw between two frames: the text input's characters,
/// and every key that went down, with Shift and Ctrl as they were then. The window's key
/// state is read once a frame, so a key pressed and released within one frame (a fast
/// tap, a key sent by a tool such as xdotool) is found only here.
#[derive(Debug, Default)]
struct Inputs {
    downs: Vec<Press>,
    /// The text characters and the key downs in the order they came, for putting a
    /// frame's presses and characters back in that order ([`in_order`]).
    log: Vec<Logged>,
    /// Left Shift, right Shift, left Ctrl, right Ctrl.
    held: [bool; 4],
}

/// A key press with the modifiers of its moment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Press {
    key: Key,
    shift: bool,
    ctrl: bool,
}

struct TextInput(Rc<RefCell<Inputs>>);

impl InputCallback for TextInput {
    fn add_char(&mut self, uni_char: u32) {
        if let Some(c) = char::from_u32(uni_char)
            && !c.is_control()
        {
            self.0.borrow_mut().log.push(Logged::Char(c));
        }
    }

    fn set_key_state(&mut self, key: Key, down: bool) {
        let mut i = self.0.borrow_mut();
        match key {
            Key::LeftShift => i.held[0] = down,
            Key::RightShift => i.held[1] = down,
            Key::LeftCtrl => i.held[2] = down,
            Key::RightCtrl => i.held[3] = down,
            _ if down => {
                let (shift, ctrl) = (i.held[0] || i.held[1], i.held[2] || i.held[3]);
                i.downs.push(Press { key, shift, ctrl });
                i.log.push(Logged::Down(key));
            }
            _ => {}
        }
    }
}

/// One event of the input callback, in [`Inputs::log`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Logged {
    Char(char),
    Down(Key),
}

/// What a frame hands the terminal: a key press or a character of the text input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Input {
    Press(Press),
    Char(char),
}

/// A frame's presses ([`Taps::frame`]) and text characters in the order they came: a
/// press whose key went down in this frame's `log` goes where that down is, among the
/// characters; the others (keys down since an earlier frame, the window's auto-repeats)
/// go first. On a slow frame (a busy host) the last letter of a line and its Return can
/// come in one frame, and Return must not overtake the letter.
fn in_order(presses: Vec<Press>, log: &[Logged]) -> Vec<Input> {
    let mut left: Vec<Option<Press>> = presses.into_iter().map(Some).collect();
    let placed: Vec<Input> = log
        .iter()
        .filter_map(|l| match *l {
            Logged::Char(c) => Some(Input::Char(c)),
            Logged::Down(k) => left
                .iter_mut()
                .find(|p| p.is_some_and(|p| p.key == k))
                .and_then(Option::take)
                .map(Input::Press),
        })
        .collect();
    left.into_iter()
        .flatten()
        .map(Input::Press)
        .chain(placed)
        .collect()
}

/// Key presses the window's key state may miss. The state is read once a frame, and a
/// key shows as pressed only from the frame after the one its press arrived in; a key
/// released before then (a fast tap, a key sent by a tool such as xdotool) is never
/// reported. Each frame, the presses the callback saw are kept until the window reports
/// the key (then they were not missed) or the key is up again (then they are delivered).
#[derive(Debug, Default)]
struct Taps {
    /// Seen by the callback, neither reported nor released yet; one per key.
    pending: Vec<Press>,
    /// Reported by the window and still down: their auto-repeats are the window's.
    reported: Vec<Key>,
}

impl Taps {
    /// The presses of one frame: those the window reports (`pressed`, with the Shift and
    /// Ctrl they went down with when the callback saw that, else the frame's), then the
    /// taps it missed, with the modifiers of their moment.
    fn frame(
        &mut self,
        pressed: &[Key],
        shift: bool,
        ctrl: bool,
        downs: &[Press],
        is_down: impl Fn(Key) -> bool,
    ) -> Vec<Press> {
        self.reported.retain(|&k| is_down(k));
        for &k in pressed {
            if !self.reported.contains(&k) {
                self.reported.push(k);
            }
        }
        for d in downs {
            if !self.reported.contains(&d.key) && !self.pending.iter().any(|p| p.key == d.key) {
                self.pending.push(*d);
            }
        }
        // A key the window reports for the first time takes the modifiers the callback
        // saw it go down with: by this frame Ctrl or Shift may be up already (a chord
        // sent by a tool, a slow frame), and ^C would arrive as a plain C. Repeats take
        // the frame's.
        let mut out: Vec<Press> = pressed
            .iter()
            .map(|&key| {
                self.pending
                    .iter()
                    .find(|p| p.key == key)
                    .copied()
                    .unwrap_or(Press { key, shift, ctrl })
            })
            .collect();
        self.pending.retain(|p| {
            if pressed.contains(&p.key) {
                false
            } else if !is_down(p.key) {
                out.push(*p);
                false
            } else {
                true
            }
        });
        out
    }
}

fn special_key(k: Key) -> Option<KsmKey> {
    Some(match k {
        Key::Enter => KsmKey::Enter,
        Key::Backspace => KsmKey::Backspace,
        Key::Delete => KsmKey::Delete,
        Key::Tab => KsmKey::Tab,
        Key::Escape => KsmKey::Escape,
        Key::Up => KsmKey::Up,
        Key::Down => KsmKey::Down,
        Key::Left => KsmKey::Left,
        Key::Right => KsmKey::Right,
        Key::F1 => KsmKey::Pf1,
        Key::F2 => KsmKey::Pf2,
        Key::F3 => KsmKey::Pf3,
        Key::F4 => KsmKey::Pf4,
        Key::F5 => KsmKey::RusLat,
        Key::CapsLock => KsmKey::CapsLock,
        Key::NumPad0 => KsmKey::Keypad(KeypadKey::Digit(0)),
        Key::NumPad1 => KsmKey::Keypad(KeypadKey::Digit(1)),
        Key::NumPad2 => KsmKey::Keypad(KeypadKey::Digit(2)),
        Key::NumPad3 => KsmKey::Keypad(KeypadKey::Digit(3)),
        Key::NumPad4 => KsmKey::Keypad(KeypadKey::Digit(4)),
        Key::NumPad5 => KsmKey::Keypad(KeypadKey::Digit(5)),
        Key::NumPad6 => KsmKey::Keypad(KeypadKey::Digit(6)),
        Key::NumPad7 => KsmKey::Keypad(KeypadKey::Digit(7)),
        Key::NumPad8 => KsmKey::Keypad(KeypadKey::Digit(8)),
        Key::NumPad9 => KsmKey::Keypad(KeypadKey::Digit(9)),
        Key::NumPadDot => KsmKey::Keypad(KeypadKey::Period),
        Key::NumPadMinus => KsmKey::Keypad(KeypadKey::Minus),
        Key::NumPadPlus => KsmKey::Keypad(KeypadKey::Comma),
        Key::NumPadEnter => KsmKey::Keypad(KeypadKey::Enter),
        _ => return None,
    })
}

/// A letter key, for Ctrl combinations (the text input does not report them).
fn letter(k: Key) -> Option<char> {
    let idx = k as u32;
    let a = Key::A as u32;
    (a..=Key::Z as u32)
        .contains(&idx)
        .then(|| char::from(b'a' + (idx - a) as u8))
}

/// Copies the picture lines marked in `lines` into the window buffer, each line twice,
/// scaled.
fn blit(pixels: &[u8], lines: &[bool], buf: &mut [u32], scale: usize, lit: u32) {
    let w = WIDTH * scale;
    for y in (0..LINES).filter(|&y| lines[y]) {
        let src = &pixels[y * WIDTH..(y + 1) * WIDTH];
        let first = y * 2 * scale;
        let row = &mut buf[first * w..(first + 1) * w];
        for (x, &p) in src.iter().enumerate() {
            let c = if p != 0 { lit } else { 0 };
            row[x * scale..(x + 1) * scale].fill(c);
        }
        for k in 1..2 * scale {
            buf.copy_within(first * w..(first + 1) * w, (first + k) * w);
        }
    }
}

/// F10: writes the picture as `dvk-NNN.png` (as `--screenshot` writes it) and the
/// terminal's 24 text rows as `dvk-NNN.txt` (as `--screen-text` prints them) in `dir`;
/// returns the status line for the title.
fn save_shot(m: &Machine, dir: &std::path::Path, n: u32) -> String {
    let name = format!("dvk-{n:03}");
    let png = dir.join(format!("{name}.png"));
    let txt = dir.join(format!("{name}.txt"));
    let written = dvk::screen::write_screenshot(&png, &m.picture())
        .map_err(|e| format!("{}: {e}", png.display()))
        .and_then(|()| {
            std::fs::write(&txt, m.terminal.screen_text())
                .map_err(|e| format!("{}: {e}", txt.display()))
        });
    match written {
        Ok(()) => format!("saved {name}.png and {name}.txt"),
        Err(e) => e,
    }
}

/// Opens the window and runs the machine until the window is closed. Returns the exit
/// code (0).
pub fn run(mut m: Machine, opts: WindowOpts, debug: &crate::debug::DebugOpts) -> Result<i32> {
    let mut dbg = dvk_debug::Debugger::new(crate::debug::symbols(debug.symbols.as_ref())?);
    if let Some(p) = &debug.restore {
        dbg.restore(&mut m, p).map_err(anyhow::Error::msg)?;
    }
    let mut lines = crate::debug::Lines::new(crate::debug::stdin_bytes());
    let mut console = dvk_debug::script::Console::new(false);
    let mut at_prompt = debug.debug;
    let mut show_prompt = at_prompt;
    let mut snaps = 0u32;
    let (w, h) = (WIDTH * opts.scale, LINES * 2 * opts.scale);
    let mut window = Window::new(
        "DVK-3",
        w,
        h,
        WindowOptions {
            resize: true,
            scale: Scale::X1,
            scale_mode: ScaleMode::AspectRatioStretch,
            ..WindowOptions::default()
        },
    )
    .map_err(|e| {
        anyhow!("cannot open a window ({e}); use `dvk run --headless` to run without a display")
    })?;
    let inputs = Rc::new(RefCell::new(Inputs::default()));
    window.set_input_callback(Box::new(TextInput(inputs.clone())));
    let mut taps = Taps::default();
    let mut screen = Screen::new();
    let mut buf = vec![0u32; w * h];
    let frame = Duration::from_millis(20);
    let mut paused = false;
    let mut turbo = false;
    let mut frames = 0u64;
    let mut shots = 0u32;
    let mut next = Instant::now();
    let mut title_at = (Instant::now(), m.cpu.cycles);
    let mut status = String::new();
    while window.is_open() {
        let shift = window.is_key_down(Key::LeftShift) || window.is_key_down(Key::RightShift);
        let ctrl = window.is_key_down(Key::LeftCtrl) || window.is_key_down(Key::RightCtrl);
        let downs = std::mem::take(&mut inputs.borrow_mut().downs);
        let log = std::mem::take(&mut inputs.borrow_mut().log);
        let pressed = window.get_keys_pressed(KeyRepeat::Yes);
        let presses = taps.frame(&pressed, shift, ctrl, &downs, |k| window.is_key_down(k));
        let frame_ctrl = ctrl;
        for input in in_order(presses, &log) {
            let (k, shift, ctrl) = match input {
                Input::Press(p) => (p.key, p.shift, p.ctrl),
                Input::Char(c) => {
                    // Text typed with Ctrl held is the Ctrl key's (a press).
                    if !frame_ctrl {
                        let bytes = m.terminal.press(KsmKey::Char(c), false, false);
                        m.type_keys(&bytes);
                    }
                    continue;
                }
            };
            match k {
                Key::F9 => paused = !paused,
                Key::F8 if !at_prompt => {
                    at_prompt = true;
                    show_prompt = true;
                    // Lines typed in the terminal while the window had the keys are
                    // stale; commands piped in are kept for the prompt.
                    if std::io::stdin().is_terminal() {
                        lines.flush();
                    }
                    println!("\n{}", dbg.location(&m));
                }
                Key::F6 => {
                    snaps += 1;
                    let name = format!("dvk-{snaps:03}.snap");
                    status = match dbg.save(&m, std::path::Path::new(&name)) {
                        Ok(()) => format!("saved {name}"),
                        Err(e) => e.to_string(),
                    };
                }
                Key::Insert if shift => {
                    status = match arboard::Clipboard::new().and_then(|mut c| c.get_text()) {
                        Ok(text) => {
                            let bytes = m.terminal.paste(&text);
                            m.type_keys(&bytes);
                            format!("pasted {} characters", bytes.len())
                        }
                        Err(e) => format!("paste: {e}"),
                    };
                }
                Key::F12 => turbo = !turbo,
                Key::F10 => {
                    shots += 1;
                    status = save_shot(&m, std::path::Path::new("."), shots);
                }
                _ => {
                    let bytes = if let Some(key) = special_key(k) {
                        m.terminal.press(key, shift, ctrl)
                    } else if let (true, Some(c)) = (ctrl, letter(k)) {
                        m.terminal.press(KsmKey::Char(c), shift, true)
                    } else {
                        Vec::new()
                    };
                    if !bytes.is_empty() {
                        m.type_keys(&bytes);
                    }
                }
            }
        }
        if at_prompt {
            let mut out = std::io::stdout();
            if show_prompt {
                print!("dvk> ");
                let _ = std::io::Write::flush(&mut out);
                show_prompt = false;
            }
            match lines.line(false) {
                None => at_prompt = false,
                Some(None) => {}
                Some(Some(line)) => {
                    show_prompt = true;
                    match crate::debug::console_line(
                        &mut dbg,
                        &mut m,
                        &mut console,
                        &line,
                        &mut out,
                    ) {
                        dvk_debug::Flow::Stay => {}
                        dvk_debug::Flow::Resume => at_prompt = false,
                        dvk_debug::Flow::Quit => break,
                    }
                }
            }
        }
        if !paused && !at_prompt && m.cpu.stop.is_none() {
            let frame_cycles = |p: u32| dvk::machine::FRAME_CYCLES * u64::from(p) / 100;
            let mut event = None;
            match (turbo, opts.speed) {
                (false, Speed::Percent(p)) => {
                    let until = m.cpu.cycles + frame_cycles(p);
                    event = dbg.run_until(&mut m, until);
                }
                _ => {
                    let until = Instant::now() + Duration::from_millis(16);
                    while event.is_none() && Instant::now() < until && m.cpu.stop.is_none() {
                        let end = m.cpu.cycles + frame_cycles(100);
                        event = dbg.run_until(&mut m, end);
                    }
                }
            }
            // The window shows the terminal; the bytes only matter to scripts.
            dbg.output.clear();
            if let Some(ev) = event
                && !matches!(ev, dvk_debug::Event::Stopped(_))
            {
                println!("\n{}", dbg.describe_event(&m, &ev));
                at_prompt = true;
                show_prompt = true;
            }
            if let Some(stop) = m.cpu.stop {
                status = format!("stopped: {}", stop.describe());
                eprintln!("dvk: {status}");
            }
        }
        frames += 1;
        let blink = (frames / 25).is_multiple_of(2);
        if screen.update(&mut m.board.kgd, &mut m.terminal, blink) {
            blit(
                &screen.pixels,
                screen.changed_lines(),
                &mut buf,
                opts.scale,
                opts.phosphor.rgb(),
            );
            window.update_with_buffer(&buf, w, h)?;
        } else {
            window.update();
        }
        if frames.is_multiple_of(25) {
            let (t0, c0) = title_at;
            let secs = t0.elapsed().as_secs_f64();
            let pct = (m.cpu.cycles - c0) as f64 / secs / CPU_HZ as f64 * 100.0;
            let state = if paused {
                "paused".to_string()
            } else {
                format!("{pct:.0}%{}", if turbo { " turbo" } else { "" })
            };
            window.set_title(&format!("DVK-3 - {state} {status}"));
            title_at = (Instant::now(), m.cpu.cycles);
        }
        // A one-shot monitor-layer program ended: the window closes with its exit code.
        if let Some(code) = m.service.as_ref().and_then(|s| s.exit_code()) {
            finish(&mut m);
            return Ok(code);
        }
        let throttled = !turbo && opts.speed != Speed::Max;
        next += frame;
        let now = Instant::now();
        if throttled && next > now {
            std::thread::sleep(next - now);
        } else if now > next + frame * 5 {
            // Fell behind (or unthrottled): do not try to catch up in a burst.
            next = now;
        }
    }
    // The layer writes its volumes back, as at the end of a headless run.
    finish(&mut m);
    Ok(0)
}

/// The end of a window run: the monitor layer closes its files and syncs its images, and
/// what it has to tell the host is said.
fn finish(m: &mut dvk::Machine) {
    m.finish();
    for msg in crate::rafos::host_messages(m) {
        eprintln!("dvk: {msg}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blit_doubles_lines_and_scales() {
        let mut pixels = vec![0u8; WIDTH * LINES];
        pixels[WIDTH + 3] = 1;
        let mut buf = vec![0u32; WIDTH * 2 * LINES * 2 * 2];
        blit(&pixels, &[true; LINES], &mut buf, 2, 7);
        let w = WIDTH * 2;
        for y in 4..8 {
            assert_eq!(&buf[y * w + 6..y * w + 8], &[7, 7]);
            assert_eq!(buf[y * w + 5], 0);
        }
        assert_eq!(buf[3 * w + 6], 0);
    }

    /// F10's files: the picture `--screenshot` writes and the rows `--screen-text`
    /// prints, numbered; a folder that cannot be written gives a status, not a panic.
    #[test]
    fn f10_writes_the_picture_and_the_screen_text() {
        let cfg = dvk::run::RunConfig {
            start: Some(0o1000),
            ..dvk::run::RunConfig::default()
        };
        let mut m = dvk::run::prepare(&cfg).unwrap();
        m.terminal.feed_bytes(b"HELLO\r\nWORLD");
        let dir = std::env::temp_dir().join(format!("dvk-f10-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(save_shot(&m, &dir, 7), "saved dvk-007.png and dvk-007.txt");
        let text = std::fs::read_to_string(dir.join("dvk-007.txt")).unwrap();
        assert!(text.starts_with("HELLO\nWORLD\n"), "{text:?}");
        assert_eq!(text.lines().count(), 24);
        let png = std::fs::read(dir.join("dvk-007.png")).unwrap();
        let expected = dir.join("expected.png");
        dvk::screen::write_screenshot(&expected, &m.picture()).unwrap();
        assert_eq!(png, std::fs::read(&expected).unwrap());
        std::fs::remove_dir_all(&dir).ok();
        let status = save_shot(&m, &dir.join("no-such-folder"), 1);
        assert!(status.contains("dvk-001.png"), "{status}");
    }

    fn press(key: Key, ctrl: bool) -> Press {
        Press {
            key,
            shift: false,
            ctrl,
        }
    }

    /// A key pressed and released before the window reports it is still one press, with
    /// the modifiers of its moment, whether the release came in the same frame or the
    /// next; a key the window reports, and its auto-repeats, are not taken twice.
    #[test]
    fn a_tap_the_window_does_not_report_is_a_press() {
        let inputs = Rc::new(RefCell::new(Inputs::default()));
        let mut cb = TextInput(inputs.clone());
        cb.set_key_state(Key::LeftCtrl, true);
        cb.set_key_state(Key::C, true);
        cb.add_char(3);
        cb.set_key_state(Key::C, false);
        cb.set_key_state(Key::LeftCtrl, false);
        cb.set_key_state(Key::Enter, true);
        cb.set_key_state(Key::F10, true);
        cb.add_char('x' as u32);
        let downs = std::mem::take(&mut inputs.borrow_mut().downs);
        let chars: Vec<char> = inputs
            .borrow()
            .log
            .iter()
            .filter_map(|l| match *l {
                Logged::Char(c) => Some(c),
                Logged::Down(_) => None,
            })
            .collect();
        assert_eq!(chars, ['x'], "control characters are not text");
        let mut taps = Taps::default();
        // Frame 1: Enter and F10 still down, not reported yet (as the window does).
        let held = |k| k == Key::Enter || k == Key::F10;
        assert_eq!(
            taps.frame(&[], false, false, &downs, held),
            [press(Key::C, true)]
        );
        // Frame 2: F10 reported by the window; Enter released unreported.
        let f10 = |k| k == Key::F10;
        assert_eq!(
            taps.frame(&[Key::F10], false, false, &[], f10),
            [press(Key::F10, false), press(Key::Enter, false)]
        );
        // Frame 3: F10 held, its auto-repeat seen by the callback: the window's repeat
        // counts, not the callback's.
        assert_eq!(
            taps.frame(&[], false, false, &[press(Key::F10, false)], f10),
            []
        );
        // Frame 4: released: nothing more.
        assert_eq!(taps.frame(&[], false, false, &[], |_| false), []);
    }

    /// Ctrl+C sent by a tool on a slow frame: C is still down when the frame reads the
    /// key state, and by the next frame, where the window reports it, Ctrl is up. The
    /// press keeps the Ctrl of its moment, as the callback saw it (it was a ^C).
    #[test]
    fn a_key_reported_late_keeps_the_modifiers_it_went_down_with() {
        let mut taps = Taps::default();
        let c_down = |k| k == Key::C;
        assert_eq!(
            taps.frame(&[], false, true, &[press(Key::C, true)], c_down),
            []
        );
        assert_eq!(
            taps.frame(&[Key::C], false, false, &[], c_down),
            [press(Key::C, true)]
        );
        // Held on: the window's auto-repeats come with the frame's modifiers.
        assert_eq!(
            taps.frame(&[Key::C], false, false, &[], c_down),
            [press(Key::C, false)]
        );
    }

    /// The last letter of a line and its Return in one frame: Return (a press) comes
    /// after the letter (a character), as they were typed; a key held since an earlier
    /// frame comes first.
    #[test]
    fn a_frames_presses_and_characters_keep_their_order() {
        let held = press(Key::Up, false);
        let enter = press(Key::Enter, false);
        let log = [
            Logged::Char('I'),
            Logged::Down(Key::P),
            Logged::Char('P'),
            Logged::Down(Key::Enter),
        ];
        assert_eq!(
            in_order(vec![held, enter], &log),
            [
                Input::Press(held),
                Input::Char('I'),
                Input::Char('P'),
                Input::Press(enter)
            ]
        );
    }

    #[test]
    fn keys_map_to_the_ksm() {
        assert_eq!(special_key(Key::F5), Some(KsmKey::RusLat));
        assert_eq!(letter(Key::C), Some('c'));
        assert_eq!(letter(Key::F1), None);
    }
}
