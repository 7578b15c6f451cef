//! Scene builders: empty, full, single voxel, sphere, terrain height field, boxes, and a
//! self-similar fractal, all as octrees (convert with [`Scene::to_bintree`]).
//!
//! Every builder describes its voxels by a region that classifies aligned boxes as empty,
//! full or mixed, so the tree is built top-down without visiting a dense grid (a 1024^3
//! grid has 2^30 voxels). Identical subtrees are merged by hash-consing, giving the DAG
//! encoding of tracer-research.md 3.2; a region may also name a mixed box's shape with a
//! key, so that a self-similar scene is built once per distinct shape rather than once per
//! node (the fractal at 1024^3 has about 9.7 M mixed nodes but only a few dozen shapes).
//!
//! Only integers decide which voxel is set, so a scene is the same on every host.

use std::collections::HashMap;

use thiserror::Error;

use crate::scene::{Cell, Consing, MAX_LEVELS, Scene, TreeKind};

/// A builder argument that cannot make a scene.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum BuildError {
    /// `levels` outside 1..=10.
    #[error("scene levels {0} is outside 1..={MAX_LEVELS}")]
    Levels(u32),
    /// The single voxel lies outside the cube.
    #[error("voxel ({x}, {y}, {z}) is outside the {n}^3 cube")]
    VoxelOutside {
        /// x
        x: u32,
        /// y
        y: u32,
        /// z
        z: u32,
        /// voxels a side
        n: u32,
    },
    /// The height field does not have N*N entries.
    #[error("terrain height field has {got} entries, a {n}x{n} field needs {want}")]
    HeightCount {
        /// entries given
        got: usize,
        /// entries needed
        want: usize,
        /// voxels a side
        n: u32,
    },
    /// No builder has this name.
    #[error(
        "unknown scene {0:?}: expected one of empty, full, voxel, sphere, terrain, boxes, fractal"
    )]
    UnknownName(String),
}

/// The names [`named`] accepts.
pub const SCENE_NAMES: [&str; 7] = [
    "empty", "full", "voxel", "sphere", "terrain", "boxes", "fractal",
];

/// An axis-aligned box of voxels, `lo` inclusive and `hi` exclusive.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct VoxelBox {
    /// Lowest voxel corner.
    pub lo: [u32; 3],
    /// One past the highest voxel corner.
    pub hi: [u32; 3],
}

enum Class {
    Empty,
    Full,
    Mixed,
    /// Mixed, and every box with the same key and size has the same contents.
    Shared(u64),
}

trait Region {
    /// Classifies the box `lo .. lo + 2^log` (aligned). At `log == 0` it must say Empty or Full.
    fn classify(&self, lo: [u32; 3], log: u32) -> Class;
}

fn check_levels(levels: u32) -> Result<(), BuildError> {
    if levels == 0 || levels > MAX_LEVELS {
        Err(BuildError::Levels(levels))
    } else {
        Ok(())
    }
}

fn build(region: &dyn Region, levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    let mut store = Consing::new(8);
    let mut shared: HashMap<(u32, u64), Cell> = HashMap::new();
    let root = build_cell(region, [0; 3], levels, &mut store, &mut shared);
    Ok(store.finish(TreeKind::Octree, levels, root))
}

fn build_cell(
    region: &dyn Region,
    lo: [u32; 3],
    log: u32,
    store: &mut Consing,
    shared: &mut HashMap<(u32, u64), Cell>,
) -> Cell {
    let key = match region.classify(lo, log) {
        Class::Empty => return Cell::EMPTY,
        Class::Full => return Cell::FULL,
        // A voxel cannot be mixed; a region that says so has a bug, and the voxel is left empty.
        _ if log == 0 => return Cell::EMPTY,
        Class::Mixed => None,
        Class::Shared(k) => Some(k),
    };
    if let Some(k) = key {
        if let Some(&c) = shared.get(&(log, k)) {
            return c;
        }
    }
    let half = 1 << (log - 1);
    let mut kids = [Cell::EMPTY; 8];
    for (r, kid) in kids.iter_mut().enumerate() {
        let child_lo = [
            lo[0] + half * (r as u32 & 1),
            lo[1] + half * ((r as u32 >> 1) & 1),
            lo[2] + half * ((r as u32 >> 2) & 1),
        ];
        *kid = build_cell(region, child_lo, log - 1, store, shared);
    }
    let c = store.make(&kids);
    if let Some(k) = key {
        shared.insert((log, k), c);
    }
    c
}

/// The empty scene.
pub fn empty(levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    Ok(Consing::new(8).finish(TreeKind::Octree, levels, Cell::EMPTY))
}

/// The full cube.
pub fn full(levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    Ok(Consing::new(8).finish(TreeKind::Octree, levels, Cell::FULL))
}

struct OneVoxel([u32; 3]);

impl Region for OneVoxel {
    fn classify(&self, lo: [u32; 3], log: u32) -> Class {
        let inside = (0..3).all(|a| self.0[a] >> log == lo[a] >> log);
        match (inside, log) {
            (false, _) => Class::Empty,
            (true, 0) => Class::Full,
            (true, _) => Class::Mixed,
        }
    }
}

/// One set voxel at `p`: a path of `L` nodes.
pub fn single_voxel(levels: u32, p: [u32; 3]) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    let n = 1 << levels;
    if p.iter().any(|&c| c >= n) {
        return Err(BuildError::VoxelOutside {
            x: p[0],
            y: p[1],
            z: p[2],
            n,
        });
    }
    build(&OneVoxel(p), levels)
}

struct Ball {
    c2: [i64; 3],
    r2sq: i64,
}

/// Least and greatest of `(2x + 1 - c2)^2` over integers `x` in `lo..=hi`.
fn axis_range(lo: i64, hi: i64, c2: i64) -> (i64, i64) {
    let f = |x: i64| (2 * x + 1 - c2) * (2 * x + 1 - c2);
    // The parabola has its vertex at x = (c2 - 1) / 2; the nearest integers in range bracket it.
    let v = (c2 - 1).div_euclid(2);
    let a = v.clamp(lo, hi);
    let b = (v + 1).clamp(lo, hi);
    (f(a).min(f(b)), f(lo).max(f(hi)))
}

impl Region for Ball {
    fn classify(&self, lo: [u32; 3], log: u32) -> Class {
        let mut near = 0;
        let mut far = 0;
        for a in 0..3 {
            let l = i64::from(lo[a]);
            let (mn, mx) = axis_range(l, l + (1 << log) - 1, self.c2[a]);
            near += mn;
            far += mx;
        }
        if near > self.r2sq {
            Class::Empty
        } else if far <= self.r2sq {
            Class::Full
        } else {
            Class::Mixed
        }
    }
}

/// A ball: voxel (x, y, z) is set iff its centre lies within the radius. `center2` and
/// `radius2` are in half-voxel units (twice the coordinate), so that centres on voxel
/// corners and voxel centres are both exact: voxel set iff
/// `sum (2p + 1 - center2)^2 <= radius2^2`.
pub fn sphere(levels: u32, center2: [i64; 3], radius2: i64) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    build(
        &Ball {
            c2: center2,
            r2sq: radius2 * radius2,
        },
        levels,
    )
}

/// The standard ball: centred in the cube, radius 0.47 N (tracer-research.md 2.8).
pub fn default_sphere(levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    let n = 1i64 << levels;
    sphere(levels, [n; 3], (2 * n * 47) / 100)
}

struct HeightField {
    levels: u32,
    /// Per pyramid level k: (min, max) of the heights over aligned 2^k x 2^k blocks,
    /// row-major with z as the row.
    pyramid: Vec<Vec<(u32, u32)>>,
}

impl Region for HeightField {
    fn classify(&self, lo: [u32; 3], log: u32) -> Class {
        let side = (1u32 << self.levels) >> log;
        let idx = (lo[2] >> log) * side + (lo[0] >> log);
        let (mn, mx) = self.pyramid[log as usize][idx as usize];
        let y0 = lo[1];
        let y1 = lo[1] + (1 << log);
        if y1 <= mn {
            Class::Full
        } else if y0 >= mx {
            Class::Empty
        } else {
            Class::Mixed
        }
    }
}

/// A height field: voxel (x, y, z) is set iff `y < heights[z * N + x]`.
pub fn terrain(levels: u32, heights: &[u32]) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    let n = 1u32 << levels;
    let want = (n * n) as usize;
    if heights.len() != want {
        return Err(BuildError::HeightCount {
            got: heights.len(),
            want,
            n,
        });
    }
    let mut pyramid = vec![heights.iter().map(|&h| (h, h)).collect::<Vec<_>>()];
    for k in 1..=levels {
        let side = (n >> k) as usize;
        let prev = &pyramid[k as usize - 1];
        let ps = side * 2;
        let mut cur = Vec::with_capacity(side * side);
        for z in 0..side {
            for x in 0..side {
                let q = [
                    prev[2 * z * ps + 2 * x],
                    prev[2 * z * ps + 2 * x + 1],
                    prev[(2 * z + 1) * ps + 2 * x],
                    prev[(2 * z + 1) * ps + 2 * x + 1],
                ];
                cur.push((
                    q.iter().map(|p| p.0).min().unwrap_or(0),
                    q.iter().map(|p| p.1).max().unwrap_or(0),
                ));
            }
        }
        pyramid.push(cur);
    }
    build(&HeightField { levels, pyramid }, levels)
}

fn lattice_hash(seed: u32, i: u32, j: u32) -> u32 {
    let mut h = seed ^ i.wrapping_mul(0x9E37_79B9) ^ j.wrapping_mul(0x85EB_CA6B);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7FEB_352D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846C_A68B);
    h ^= h >> 16;
    h & 0xFFFF
}

/// Integer value noise: four octaves of bilinearly interpolated lattice hashes. The result
/// lies in `N/8 .. 3N/4`.
#[must_use]
pub fn default_heights(levels: u32, seed: u32) -> Vec<u32> {
    let n = 1u32 << levels.min(MAX_LEVELS);
    let mut out = Vec::with_capacity((n * n) as usize);
    for z in 0..n {
        for x in 0..n {
            let mut sum: u64 = 0;
            let mut weight_sum: u64 = 0;
            for (octave, weight) in [(2u32, 8u64), (3, 4), (4, 2), (5, 1)] {
                let cell = (n >> octave).max(2);
                let (i, fx) = (x / cell, u64::from(x % cell));
                let (j, fz) = (z / cell, u64::from(z % cell));
                let c = u64::from(cell);
                let s = seed.wrapping_add(octave);
                let a = u64::from(lattice_hash(s, i, j));
                let b = u64::from(lattice_hash(s, i + 1, j));
                let cc = u64::from(lattice_hash(s, i, j + 1));
                let d = u64::from(lattice_hash(s, i + 1, j + 1));
                let top = a * (c - fx) + b * fx;
                let bottom = cc * (c - fx) + d * fx;
                sum += weight * (top * (c - fz) + bottom * fz) / (c * c);
                weight_sum += weight;
            }
            let nn = u64::from(n);
            let h = nn / 8 + sum * (nn * 5 / 8) / (weight_sum * 0xFFFF);
            out.push(h as u32);
        }
    }
    out
}

/// The standard terrain: [`default_heights`] with seed 1990.
pub fn default_terrain(levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    terrain(levels, &default_heights(levels, 1990))
}

struct BoxUnion(Vec<VoxelBox>);

impl Region for BoxUnion {
    fn classify(&self, lo: [u32; 3], log: u32) -> Class {
        let hi = lo.map(|c| c + (1 << log));
        let mut touched = false;
        for b in &self.0 {
            let meets = (0..3).all(|a| lo[a] < b.hi[a] && b.lo[a] < hi[a]);
            if !meets {
                continue;
            }
            if (0..3).all(|a| b.lo[a] <= lo[a] && hi[a] <= b.hi[a]) {
                return Class::Full;
            }
            touched = true;
        }
        if touched { Class::Mixed } else { Class::Empty }
    }
}

/// The union of boxes (each clipped to the cube).
pub fn boxes(levels: u32, list: &[VoxelBox]) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    build(&BoxUnion(list.to_vec()), levels)
}

/// The standard boxes: a floor slab, four pillars at odd coordinates, a lintel and a cube
/// floating off-centre, so that the faces fall at many different tree depths.
pub fn default_boxes(levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    let n = 1u32 << levels;
    let s = |f: u32| f * n / 64;
    let mut list = vec![
        VoxelBox {
            lo: [0, 0, 0],
            hi: [n, s(5).max(1), n],
        },
        VoxelBox {
            lo: [s(20) + 1, s(20), s(22)],
            hi: [s(44) + 1, s(26), s(46)],
        },
    ];
    for (x, z) in [(9, 9), (49, 9), (9, 49), (49, 49)] {
        list.push(VoxelBox {
            lo: [s(x) + 1, s(5), s(z) + 1],
            hi: [s(x + 6) + 1, s(40), s(z + 6) + 1],
        });
    }
    list.push(VoxelBox {
        lo: [s(9) + 1, s(40), s(9) + 1],
        hi: [s(55) + 1, s(46), s(15) + 1],
    });
    list.push(VoxelBox {
        lo: [s(27), s(38), s(30) + 3],
        hi: [s(37), s(48), s(40) + 3],
    });
    boxes(levels, &list)
}

struct Fractal4 {
    levels: u32,
}

fn digit_removed(x: u32, y: u32, z: u32, p: u32) -> bool {
    let mid = |c: u32| matches!((c >> (2 * p)) & 3, 1 | 2);
    u32::from(mid(x)) + u32::from(mid(y)) + u32::from(mid(z)) >= 2
}

impl Region for Fractal4 {
    fn classify(&self, lo: [u32; 3], log: u32) -> Class {
        let digits = self.levels.div_ceil(2);
        for p in log.div_ceil(2)..digits {
            if digit_removed(lo[0], lo[1], lo[2], p) {
                return Class::Empty;
            }
        }
        if log == 0 {
            return Class::Full;
        }
        // The shape below depends only on the size and, when the size splits a base-4 digit,
        // on the fixed high bit of that digit on each axis.
        let key = if log % 2 == 0 {
            0
        } else {
            1 | u64::from((lo[0] >> log) & 1) << 1
                | u64::from((lo[1] >> log) & 1) << 2
                | u64::from((lo[2] >> log) & 1) << 3
        };
        Class::Shared(key)
    }
}

/// A power-of-4 Menger-like fractal: at every base-4 digit position, the 4^3 sub-blocks with
/// at least two coordinates' digits in {1, 2} are removed (tracer-research.md 2.8). At 1024^3
/// it is the rich scene that still fits the guest as a DAG.
pub fn fractal(levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    build(&Fractal4 { levels }, levels)
}

/// A standard scene by name: `empty`, `full`, `voxel` (one voxel at odd coordinates near the
/// centre), `sphere`, `terrain`, `boxes`, `fractal`.
pub fn named(name: &str, levels: u32) -> Result<Scene, BuildError> {
    check_levels(levels)?;
    let n = 1u32 << levels;
    match name {
        "empty" => empty(levels),
        "full" => full(levels),
        "voxel" => single_voxel(
            levels,
            [
                (n / 2 + n / 7) | 1,
                (n / 2 - n / 9) | 1,
                (n / 2 + n / 5) | 1,
            ]
            .map(|c| c.min(n - 1)),
        ),
        "sphere" => default_sphere(levels),
        "terrain" => default_terrain(levels),
        "boxes" => default_boxes(levels),
        "fractal" => fractal(levels),
        other => Err(BuildError::UnknownName(other.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_check(s: &Scene, want: impl Fn(u32, u32, u32) -> bool) {
        let n = s.size();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    assert_eq!(s.voxel(x, y, z), want(x, y, z), "voxel ({x}, {y}, {z})");
                }
            }
        }
    }

    #[test]
    fn sphere_matches_dense_definition() {
        let s = sphere(4, [15, 16, 17], 13).unwrap();
        dense_check(&s, |x, y, z| {
            let d = |p: u32, c: i64| (2 * i64::from(p) + 1 - c).pow(2);
            d(x, 15) + d(y, 16) + d(z, 17) <= 169
        });
    }

    #[test]
    fn terrain_matches_heights() {
        let h = default_heights(4, 7);
        let s = terrain(4, &h).unwrap();
        dense_check(&s, |x, y, z| y < h[(z * 16 + x) as usize]);
        assert!(h.iter().all(|&v| (2..=12).contains(&v)));
        assert!(matches!(
            terrain(4, &h[1..]),
            Err(BuildError::HeightCount { .. })
        ));
    }

    #[test]
    fn boxes_match_union() {
        let list = [
            VoxelBox {
                lo: [1, 2, 3],
                hi: [7, 5, 16],
            },
            VoxelBox {
                lo: [9, 0, 0],
                hi: [10, 16, 1],
            },
        ];
        let s = boxes(4, &list).unwrap();
        dense_check(&s, |x, y, z| {
            list.iter()
                .any(|b| (0..3).all(|a| b.lo[a] <= [x, y, z][a] && [x, y, z][a] < b.hi[a]))
        });
    }

    #[test]
    fn fractal_matches_digits_and_shares() {
        let s = fractal(4).unwrap();
        dense_check(&s, |x, y, z| !(0..2).any(|p| digit_removed(x, y, z, p)));
        let big = fractal(10).unwrap();
        assert!(
            big.node_count() < 100,
            "fractal 1024^3 has {} nodes",
            big.node_count()
        );
        // Each digit level keeps 64 - 32 = 32 of 4^3 sub-blocks.
        assert_eq!(big.voxel_count(), 32u64.pow(5));
    }

    #[test]
    fn single_voxel_path() {
        let s = single_voxel(10, [0o1001, 3, 0o777]).unwrap();
        assert_eq!(s.node_count(), 10);
        assert!(s.voxel(0o1001, 3, 0o777));
        assert_eq!(s.voxel_count(), 1);
        assert!(matches!(
            single_voxel(3, [8, 0, 0]),
            Err(BuildError::VoxelOutside { .. })
        ));
    }

    #[test]
    fn names_and_levels() {
        for name in SCENE_NAMES {
            assert!(named(name, 5).is_ok(), "{name}");
        }
        assert!(matches!(
            named("teapot", 5),
            Err(BuildError::UnknownName(_))
        ));
        assert_eq!(named("sphere", 11), Err(BuildError::Levels(11)));
        assert_eq!(full(3).unwrap().voxel_count(), 512);
        assert_eq!(empty(3).unwrap().voxel_count(), 0);
    }
}
