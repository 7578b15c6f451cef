//! Runs a raw image on the core as the K1801VM2 gate-level model's `run.sh` runs it on the
//! model (../shared/vm2-model), and prints what the model prints, so that
//! `tools/vm2-diff.py` can compare the two outputs line by line:
//!
//!     cargo run -p pdp11 --example vm2_run -- IMAGE.bin [START [PS]]
//!
//! The image is loaded at 0 (at most 16 KB); words 0 and 2 become START and PS (octal,
//! default 1000 and 340). Output: `tty cyc=N: VALUE` per console write, `MARK VALUE cyc=N`
//! per write to 177714, and at the end `Access to halt vector cyc=N` (HALT) or `Access to
//! shadow register cyc=N` (a write to 177676). `cyc` is in the model's `clk_f1` cycles:
//! the core's cycles divided by `timing::CLC_PER_F1`, with zero wait states.

#[path = "../tests/common/model_bus.rs"]
#[allow(dead_code)]
mod model_bus;

use model_bus::ModelBus;
use pdp11::{Cpu, HaltPolicy, timing};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() {
        eprintln!("usage: vm2_run IMAGE.bin [START [PS]]");
        std::process::exit(2);
    }
    let octal = |i: usize, default: u16| -> u16 {
        args.get(i).map_or(default, |s| {
            u16::from_str_radix(s, 8).unwrap_or_else(|e| {
                eprintln!("vm2_run: argument {s:?}: not octal ({e})");
                std::process::exit(1)
            })
        })
    };
    let (start, ps) = (octal(1, 0o1000), octal(2, 0o340));
    let img = std::fs::read(&args[0]).unwrap_or_else(|e| {
        eprintln!("vm2_run: {}: {e}", args[0]);
        std::process::exit(1)
    });
    if img.len() > 0o40000 {
        eprintln!(
            "vm2_run: {}: {} bytes; the model's RAM holds 16384",
            args[0],
            img.len()
        );
        std::process::exit(1);
    }
    let mut bus = ModelBus::new();
    bus.ram[..img.len()].copy_from_slice(&img);
    let mut cpu = Cpu::new();
    cpu.halt_policy = HaltPolicy::Stop;
    cpu.start_user(start, ps);
    let f1 = |c: u64| c / timing::CLC_PER_F1 as u64;
    let mut shown = 0;
    let mut steps = 0u64;
    // VM2_TRACE set: an `I CYC PC TEXT` line before each step (tools/vm2-diff.py analyse
    // places the intervals that differ from the model on the instructions they ran).
    let trace = std::env::var_os("VM2_TRACE").is_some();
    while cpu.stop.is_none() && !bus.finished && steps < 50_000_000 {
        if trace {
            let pc = cpu.pc();
            let words: Vec<u16> = (0..3u16)
                .map(|i| {
                    let a = pc.wrapping_add(2 * i) as usize;
                    if a + 1 < bus.ram.len() {
                        u16::from_le_bytes([bus.ram[a], bus.ram[a + 1]])
                    } else {
                        0
                    }
                })
                .collect();
            let d = pdp11::disasm::disassemble(&words, pc);
            println!("I {} {pc:06o} {}", f1(cpu.cycles), d.text);
        }
        model_bus::step(&mut cpu, &mut bus);
        steps += 1;
        for w in &bus.log[shown..] {
            match w.addr {
                0o177566 => println!("tty cyc={}: {:06o}", f1(w.cycle), w.value),
                0o177714 => println!("MARK {:06o} cyc={}", w.value, f1(w.cycle)),
                _ => {}
            }
        }
        shown = bus.log.len();
    }
    if bus.finished {
        println!("Access to shadow register cyc={}", f1(cpu.cycles));
    } else if cpu.stop.is_some() {
        println!("Access to halt vector cyc={}", f1(cpu.cycles));
    } else {
        println!("no HALT after {steps} instructions");
    }
}
