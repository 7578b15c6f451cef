//! Random views through the guest tracer against the reference: scene, levels, direction,
//! frame size, window and zoom from a fixed sequence; prints each mismatch and a summary.
//! The diff tests (tests/tracer_diff.rs) hold a small fixed set of such views; this runs
//! many more, for probing after a change to roms/tracer.
//!
//! `cargo run --release -p dvk-tests --example tracer_fuzz -- [VIEWS [SEED]]`

use dvk::machine::Machine;
use tracer::build;
use tracer::camera::{CameraBlock, View};

/// The guest's header words (tracer.mac): STAT, MODE, and where the block and scene go.
const STAT: usize = 0o1002;
const MODE: usize = 0o1006;
const CAMA: u16 = 0o1012;
const SCNA: u16 = 0o1014;

/// Runs the guest; VRAM, STAT and MODE.
fn run(scene: &tracer::Scene, block: &CameraBlock) -> (Vec<u8>, u16, u16) {
    let p = dvk_roms::get("tracer").expect("roms/tracer");
    let cam = usize::from(p.word(CAMA).expect("CAMA"));
    let at = usize::from(p.word(SCNA).expect("SCNA"));
    let mut m = Machine::new();
    dvk::loader::load_image(&mut m.board.mem[..], p.image, p.base).expect("image");
    for (k, w) in block.to_words().iter().enumerate() {
        m.board.mem[cam + 2 * k..cam + 2 * k + 2].copy_from_slice(&w.to_le_bytes());
    }
    let bytes = scene.encode().expect("encoding");
    m.board.mem[at..at + bytes.len()].copy_from_slice(&bytes);
    m.cpu.halt_policy = pdp11::HaltPolicy::Stop;
    m.cpu.start_user(p.start.expect("start address"), 0o340);
    m.run_until(8_000_000_000);
    let word = |a: usize| u16::from_le_bytes([m.board.mem[a], m.board.mem[a + 1]]);
    (m.board.kgd.vram.to_vec(), word(STAT), word(MODE))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let views: u32 = args.next().and_then(|s| s.parse().ok()).unwrap_or(200);
    let mut seed: u32 = args.next().and_then(|s| s.parse().ok()).unwrap_or(7);
    let mut next = |n: u32| {
        seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
        (seed >> 8) % n
    };
    let names = ["boxes", "fractal", "sphere", "terrain", "voxel", "full"];
    let (mut tried, mut bad, mut object_order) = (0, 0, 0);
    while tried < views {
        let name = names[next(6) as usize];
        let levels = 3 + next(6);
        let scene = build::named(name, levels).expect("scene");
        if scene.encode().map_or(usize::MAX, |b| b.len()) > 30_000 {
            continue;
        }
        let dir = [0, 1, 2].map(|_| next(61) as i32 - 30);
        let (w, h) = (1 + next(200) as u16, 1 + next(150) as u16);
        let zoom = [0.3, 0.8, 1.0, 1.3, 2.0, 5.0, 17.0, 90.0][next(8) as usize];
        let view = View {
            zoom,
            window_left: next(u32::from(401 - w)) as u16,
            window_top: next(u32::from(287 - h)) as u16,
            ..View::new(dir, w, h)
        };
        let Ok(block) = CameraBlock::orthographic(levels, &view) else {
            continue;
        };
        tried += 1;
        let want = tracer::render_kgd(&scene, &block).expect("reference");
        let (got, stat, mode) = run(&scene, &block);
        object_order += u32::from(mode == 1);
        if stat != 1 || got != want {
            bad += 1;
            let bytes = (0..want.len()).filter(|&k| want[k] != got[k]).count();
            println!(
                "MISMATCH {name} L={levels} {dir:?} {w}x{h} zoom {zoom} window ({}, {}): STAT {stat}, MODE {mode}, {bytes} bytes differ",
                view.window_left, view.window_top
            );
        }
    }
    println!("{tried} views: {bad} mismatches, {object_order} drawn in object order");
}
