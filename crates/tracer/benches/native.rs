//! Native benchmark (issue deliverable 5): 1024x1024 orthographic rays into a 1024^3
//! sphere on one thread, the integer tracer against the float baseline in the same run.
//!
//! `cargo bench -p tracer --bench native`. Arguments, all optional: `--res N`,
//! `--levels L`, `--repeats K`.

use std::process::ExitCode;

use tracer::{BenchConfig, bench_native};

fn parse(args: &[String]) -> Result<BenchConfig, String> {
    let mut config = BenchConfig::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value")).cloned();
        match a.as_str() {
            "--res" => {
                config.resolution = value("--res")?.parse().map_err(|e| format!("--res: {e}"))?
            }
            "--levels" => {
                config.levels = value("--levels")?
                    .parse()
                    .map_err(|e| format!("--levels: {e}"))?
            }
            "--repeats" => {
                config.repeats = value("--repeats")?
                    .parse()
                    .map_err(|e| format!("--repeats: {e}"))?
            }
            // cargo bench passes --bench to every bench target.
            "--bench" => {}
            other => {
                return Err(format!(
                    "unknown argument {other:?}; expected --res N, --levels L, --repeats K"
                ));
            }
        }
    }
    Ok(config)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let config = match parse(&args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("native bench: {e}");
            return ExitCode::FAILURE;
        }
    };
    match bench_native(&config) {
        Ok(f) => {
            let n = 1u32 << config.levels;
            println!(
                "scene: sphere {n}^3 (built in {:.2} s), orthographic {}x{}, direction {:?}, one thread",
                f.build_seconds, config.resolution, config.resolution, config.dir
            );
            println!(
                "integer tracer (coherent): {:.3} s  {:.2} Mrays/s  {:.2} nodes/ray  {:.2} child tests/ray  {:.2} leaf steps/ray",
                f.int_seconds,
                f.int_mrays(),
                f.int_stats.nodes_per_ray(),
                f.int_stats.tests as f64 / f.rays as f64,
                f.int_stats.leaf_steps as f64 / f.rays as f64
            );
            println!(
                "integer tracer without coherence: {:.3} s  {:.2} Mrays/s",
                f.int_plain_seconds,
                f.int_plain_mrays()
            );
            println!(
                "object-order renderer (same picture): {:.3} s  {:.2} M dots/s",
                f.splat_seconds,
                f.splat_mdots()
            );
            println!(
                "float baseline: {:.3} s  {:.2} Mrays/s  {:.2} nodes/ray",
                f.float_seconds,
                f.float_mrays(),
                f.float_stats.nodes_per_ray()
            );
            println!(
                "integer / float speed: {:.2}x (hits: integer {}, float {})",
                f.speedup(),
                f.int_stats.hits,
                f.float_stats.hits
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("native bench: {e}");
            ExitCode::FAILURE
        }
    }
}
