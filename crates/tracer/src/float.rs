//! Float baseline: Revelles, Ureña and Lastra's parametric octree traversal (WSCG 2000) in
//! `f64`, for validation and for the benchmark's comparison (tracer-research.md 1.1).
//!
//! It follows the published algorithm: mirror negative directions (`o' = N - o`,
//! `d' = -d`, child `c ^ a`), `first_node` from the entry plane (argmax of t0, ties
//! preferring z, then y), `new_node` to the child of the smallest exit (ties preferring z,
//! then y), skip a node whose exit lies before the ray start, and `t_m = +-inf` on an axis
//! with a zero direction component, depending on the side of the mid-plane the origin lies
//! (the paper's section 3.3). It visits zero-length children, so at an exact edge or corner
//! contact it may report a voxel that the integer tracer, which needs `enter < exit`,
//! skips; and its rounded `t` values may order exactly tied planes either way. These are
//! the documented ties; everywhere else it finds the same voxel as the integer tracer on
//! the same ray ([`FloatRay::from_ray`] gives that ray exactly).
//!
//! Only octree scenes are traced here; a bintree is traced after [`Scene::to_octree`].
//! A full leaf larger than a voxel is resolved to its entry voxel by locating the entry
//! point, clamped into the leaf.

use crate::camera::{CameraBlock, NEG, Projection, Ray};
use crate::scene::{Cell, CellKind, Scene, TreeKind};
use crate::trace::{Face, Stats};

/// A ray in scene coordinates.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct FloatRay {
    /// Origin.
    pub origin: [f64; 3],
    /// Direction (need not be normalised).
    pub dir: [f64; 3],
    /// Points before this parameter are not on the ray (`-inf` for a whole line).
    pub t_min: f64,
}

/// The first voxel the float traversal reports.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct FloatHit {
    /// Voxel, scene coordinates.
    pub voxel: [u32; 3],
    /// Entry face by the float argmax (ties to the lowest axis).
    pub face: Face,
    /// Entry parameter.
    pub t: f64,
}

impl FloatRay {
    /// The geometric ray that an integer ray stands for, with `t` in the same T units:
    /// on a non-parallel axis the mirrored coordinate is `(t - t0_a) / delta_a`, on a
    /// parallel axis the ray runs through the middle of its column.
    #[must_use]
    pub fn from_ray(ray: &Ray, levels: u32) -> FloatRay {
        let n = f64::from(1u32 << levels);
        let mut origin = [0.0; 3];
        let mut dir = [0.0; 3];
        for a in 0..3 {
            if ray.parallel >> a & 1 == 1 {
                origin[a] = f64::from(ray.col[a]) + 0.5;
            } else {
                let delta =
                    f64::from(((i64::from(ray.t1[a]) - i64::from(ray.t0[a])) >> levels) as i32);
                let om = -f64::from(ray.t0[a]) / delta;
                if ray.mirror >> a & 1 == 1 {
                    origin[a] = n - om;
                    dir[a] = -1.0 / delta;
                } else {
                    origin[a] = om;
                    dir[a] = 1.0 / delta;
                }
            }
        }
        let t_min = if ray.start == NEG {
            f64::NEG_INFINITY
        } else {
            f64::from(ray.start)
        };
        FloatRay { origin, dir, t_min }
    }
}

struct Ctx<'a> {
    scene: &'a Scene,
    o: [f64; 3],
    d: [f64; 3],
    mirror: usize,
    t_min: f64,
    n: f64,
    stats: &'a mut Stats,
}

fn first_node(t0: &[f64; 3], tm: &[f64; 3]) -> usize {
    let mut answer = 0;
    if t0[0] > t0[1] {
        if t0[0] > t0[2] {
            if tm[1] < t0[0] {
                answer |= 2;
            }
            if tm[2] < t0[0] {
                answer |= 4;
            }
            return answer;
        }
    } else if t0[1] > t0[2] {
        if tm[0] < t0[1] {
            answer |= 1;
        }
        if tm[2] < t0[1] {
            answer |= 4;
        }
        return answer;
    }
    if tm[0] < t0[2] {
        answer |= 1;
    }
    if tm[1] < t0[2] {
        answer |= 2;
    }
    answer
}

fn new_node(ex: f64, nx: usize, ey: f64, ny: usize, ez: f64, nz: usize) -> usize {
    if ex < ey {
        if ex < ez {
            return nx;
        }
    } else if ey < ez {
        return ny;
    }
    nz
}

impl Ctx<'_> {
    fn leaf(&self, t0: [f64; 3], lo: [f64; 3], size: f64) -> FloatHit {
        let te = t0[0].max(t0[1]).max(t0[2]).max(self.t_min);
        let mut vm = [0f64; 3];
        for a in 0..3 {
            let p = if self.d[a] == 0.0 {
                self.o[a]
            } else {
                self.o[a] + te * self.d[a]
            };
            vm[a] = p.floor().clamp(lo[a], lo[a] + size - 1.0);
        }
        let mut vt0 = [f64::NEG_INFINITY; 3];
        for a in 0..3 {
            if self.d[a] != 0.0 {
                vt0[a] = (vm[a] - self.o[a]) / self.d[a];
            }
        }
        let mut axis = 0;
        for a in 1..3 {
            if vt0[a] > vt0[axis] {
                axis = a;
            }
        }
        let voxel = [0, 1, 2].map(|a| {
            if self.mirror >> a & 1 == 1 {
                (self.n - 1.0 - vm[a]) as u32
            } else {
                vm[a] as u32
            }
        });
        if self.t_min > vt0[axis] {
            FloatHit {
                voxel,
                face: Face::Inside,
                t: self.t_min,
            }
        } else {
            let face = [Face::X, Face::Y, Face::Z][axis];
            FloatHit {
                voxel,
                face,
                t: vt0[axis],
            }
        }
    }

    fn proc_subtree(
        &mut self,
        t0: [f64; 3],
        t1: [f64; 3],
        cell: Cell,
        lo: [f64; 3],
        size: f64,
    ) -> Option<FloatHit> {
        if t1[0] < self.t_min || t1[1] < self.t_min || t1[2] < self.t_min {
            return None;
        }
        let node = match cell.kind() {
            CellKind::Empty => return None,
            CellKind::Full => return Some(self.leaf(t0, lo, size)),
            CellKind::Node(i) => i,
        };
        self.stats.nodes += 1;
        let half = size / 2.0;
        let mut tm = [0f64; 3];
        for a in 0..3 {
            tm[a] = if self.d[a] == 0.0 {
                if self.o[a] < lo[a] + half {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                }
            } else {
                0.5 * (t0[a] + t1[a])
            };
        }
        let mut current = first_node(&t0, &tm);
        loop {
            self.stats.tests += 1;
            let mut c0 = [0f64; 3];
            let mut c1 = [0f64; 3];
            let mut clo = lo;
            for a in 0..3 {
                if current >> a & 1 == 1 {
                    c0[a] = tm[a];
                    c1[a] = t1[a];
                    clo[a] += half;
                } else {
                    c0[a] = t0[a];
                    c1[a] = tm[a];
                }
            }
            let child = self.scene.child(node, current ^ self.mirror);
            if child != Cell::EMPTY {
                if let Some(h) = self.proc_subtree(c0, c1, child, clo, half) {
                    return Some(h);
                }
            }
            let next = |a: usize| {
                if current >> a & 1 == 1 {
                    8
                } else {
                    current | 1 << a
                }
            };
            current = new_node(c1[0], next(0), c1[1], next(1), c1[2], next(2));
            if current == 8 {
                return None;
            }
        }
    }
}

/// Traces a float ray through an octree scene (a bintree is converted first, which costs a
/// full conversion per call: convert once with [`Scene::to_octree`] when tracing many rays).
pub fn trace_float(scene: &Scene, ray: &FloatRay, stats: &mut Stats) -> Option<FloatHit> {
    if scene.kind() == TreeKind::Bintree {
        return trace_float(&scene.to_octree(), ray, stats);
    }
    stats.rays += 1;
    let n = f64::from(scene.size());
    let mut o = ray.origin;
    let mut d = ray.dir;
    let mut mirror = 0;
    let mut t0 = [0f64; 3];
    let mut t1 = [0f64; 3];
    for a in 0..3 {
        if d[a] < 0.0 {
            o[a] = n - o[a];
            d[a] = -d[a];
            mirror |= 1 << a;
        }
        if d[a] == 0.0 {
            if o[a] < 0.0 || o[a] >= n {
                return None;
            }
            t0[a] = f64::NEG_INFINITY;
            t1[a] = f64::INFINITY;
        } else {
            t0[a] = -o[a] / d[a];
            t1[a] = (n - o[a]) / d[a];
        }
    }
    if t0[0].max(t0[1]).max(t0[2]) >= t1[0].min(t1[1]).min(t1[2]) {
        return None;
    }
    let mut ctx = Ctx {
        scene,
        o,
        d,
        mirror,
        t_min: ray.t_min,
        n,
        stats,
    };
    let hit = ctx.proc_subtree(t0, t1, scene.root(), [0.0; 3], n);
    if hit.is_some() {
        ctx.stats.hits += 1;
    }
    hit
}

/// Float rays for every pixel of an orthographic block, stepped by float additions the way
/// the integer path steps its offsets: `origin(x, y) = o00 + x * ou + y * ov`. Returns the
/// rays' common direction and the three affine terms, or `None` for perspective blocks.
#[must_use]
pub fn ortho_float_rays(block: &CameraBlock) -> Option<([f64; 3], [[f64; 3]; 3])> {
    if block.projection != Projection::Orthographic {
        return None;
    }
    let n = f64::from(block.size());
    let mut dir = [0.0; 3];
    let mut terms = [[0.0; 3]; 3];
    for a in 0..3 {
        let ax = &block.axes[a];
        if block.parallel >> a & 1 == 1 {
            let f = 65536.0;
            terms[0][a] = f64::from(ax.base) / f;
            terms[1][a] = f64::from(ax.du) / f;
            terms[2][a] = f64::from(ax.dv) / f;
        } else {
            let delta = f64::from(ax.delta);
            let m = block.mirror >> a & 1 == 1;
            let sign = if m { -1.0 } else { 1.0 };
            // Mirrored origin -C / delta, turned back into scene coordinates.
            terms[0][a] = if m {
                n + f64::from(ax.base) / delta
            } else {
                -f64::from(ax.base) / delta
            };
            terms[1][a] = -sign * f64::from(ax.du) / delta;
            terms[2][a] = -sign * f64::from(ax.dv) / delta;
            dir[a] = sign / delta;
        }
    }
    Some((dir, terms))
}
