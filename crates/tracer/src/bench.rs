//! The native benchmark of the issue: 1024x1024 orthographic rays into a 1024^3 sphere on
//! one thread, the integer tracer against the float baseline in the same run.
//!
//! Both sides trace the same block's rays. The integer side renders shaded dots with ray
//! coherence ([`crate::coherent`]), and is also timed without it ([`mod@crate::render`])
//! and in object order ([`crate::splat`], the same dots with the work shared); the
//! float side steps its origins by float
//! additions and runs the Revelles traversal ([`crate::float`]). Scene building is not
//! timed. Each side is timed over whole frames, the best of `repeats` runs.

use std::time::Instant;

use crate::build::{self, BuildError};
use crate::camera::{CameraBlock, CameraError, View};
use crate::coherent::render_coherent;
use crate::float::{FloatRay, ortho_float_rays, trace_float};
use crate::render::{RenderError, render};
use crate::splat::render_splat;
use crate::trace::Stats;

/// What to measure.
#[derive(Clone, PartialEq, Debug)]
pub struct BenchConfig {
    /// Scene levels (10 for the 1024^3).
    pub levels: u32,
    /// Frame side in rays (1024 for the issue).
    pub resolution: u16,
    /// Look direction.
    pub dir: [i32; 3],
    /// Timed runs per side; the best is reported.
    pub repeats: u32,
}

impl Default for BenchConfig {
    fn default() -> BenchConfig {
        BenchConfig {
            levels: 10,
            resolution: 1024,
            dir: [57, -42, 71],
            repeats: 3,
        }
    }
}

/// Measured figures.
#[derive(Clone, PartialEq, Debug)]
pub struct BenchFigures {
    /// Rays per frame.
    pub rays: u64,
    /// Best integer frame time with ray coherence, seconds.
    pub int_seconds: f64,
    /// Best integer frame time without ray coherence (every ray from the root), seconds.
    pub int_plain_seconds: f64,
    /// Best frame time of the object-order renderer ([`crate::render_splat`]), seconds:
    /// the same picture, the work shared between rays.
    pub splat_seconds: f64,
    /// Best float frame time, seconds.
    pub float_seconds: f64,
    /// Integer counters of one frame.
    pub int_stats: Stats,
    /// Float counters of one frame.
    pub float_stats: Stats,
    /// Seconds spent building the scene (not part of the rates).
    pub build_seconds: f64,
}

impl BenchFigures {
    /// Integer tracer without ray coherence, million rays per second.
    #[must_use]
    pub fn int_plain_mrays(&self) -> f64 {
        self.per_second(self.int_plain_seconds)
    }

    /// Integer tracer, million rays per second.
    #[must_use]
    pub fn int_mrays(&self) -> f64 {
        self.per_second(self.int_seconds)
    }

    /// Object-order renderer, million dots (ray results) per second.
    #[must_use]
    pub fn splat_mdots(&self) -> f64 {
        self.per_second(self.splat_seconds)
    }

    /// Float baseline, million rays per second.
    #[must_use]
    pub fn float_mrays(&self) -> f64 {
        self.per_second(self.float_seconds)
    }

    /// Millions of rays (or dots) a second for a frame that took `seconds`.
    fn per_second(&self, seconds: f64) -> f64 {
        self.rays as f64 / seconds / 1e6
    }

    /// How many times faster the integer tracer is.
    #[must_use]
    pub fn speedup(&self) -> f64 {
        self.float_seconds / self.int_seconds
    }
}

/// A benchmark that could not run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BenchError {
    /// Scene.
    #[error("benchmark scene: {0}")]
    Build(#[from] BuildError),
    /// Camera.
    #[error("benchmark camera: {0}")]
    Camera(#[from] CameraError),
    /// Render.
    #[error("benchmark render: {0}")]
    Render(#[from] RenderError),
}

/// Runs the benchmark: the standard sphere, an orthographic view, integer then float.
pub fn bench_native(config: &BenchConfig) -> Result<BenchFigures, BenchError> {
    let t = Instant::now();
    let scene = build::default_sphere(config.levels)?;
    let build_seconds = t.elapsed().as_secs_f64();
    let block = CameraBlock::orthographic(
        config.levels,
        &View::new(config.dir, config.resolution, config.resolution),
    )?;
    let repeats = config.repeats.max(1);
    let mut int_seconds = f64::INFINITY;
    let mut int_plain_seconds = f64::INFINITY;
    let mut splat_seconds = f64::INFINITY;
    let mut int_stats = Stats::default();
    for _ in 0..repeats {
        let t = Instant::now();
        std::hint::black_box(render_splat(&scene, &block)?);
        splat_seconds = splat_seconds.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let r = render_coherent(&scene, &block)?;
        int_seconds = int_seconds.min(t.elapsed().as_secs_f64());
        int_stats = r.stats;
        let t = Instant::now();
        std::hint::black_box(render(&scene, &block)?);
        int_plain_seconds = int_plain_seconds.min(t.elapsed().as_secs_f64());
    }
    let mut float_seconds = f64::INFINITY;
    let mut float_stats = Stats::default();
    let (dir, terms) = ortho_float_rays(&block).ok_or(CameraError::Field {
        field: "projection",
        why: "benchmark needs an orthographic block",
    })?;
    for _ in 0..repeats {
        let t = Instant::now();
        let mut stats = Stats::default();
        let mut row = terms[0];
        for _y in 0..block.height {
            let mut o = row;
            for _x in 0..block.width {
                let ray = FloatRay {
                    origin: o,
                    dir,
                    t_min: f64::NEG_INFINITY,
                };
                std::hint::black_box(trace_float(&scene, &ray, &mut stats));
                for a in 0..3 {
                    o[a] += terms[1][a];
                }
            }
            for a in 0..3 {
                row[a] += terms[2][a];
            }
        }
        float_seconds = float_seconds.min(t.elapsed().as_secs_f64());
        float_stats = stats;
    }
    let rays = u64::from(block.width) * u64::from(block.height);
    Ok(BenchFigures {
        rays,
        int_seconds,
        int_plain_seconds,
        splat_seconds,
        float_seconds,
        int_stats,
        float_stats,
        build_seconds,
    })
}
