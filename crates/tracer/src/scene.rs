//! Pure hierarchical scenes: octrees and bintrees over a cube of `N = 2^L` voxels a side.
//!
//! Kuzmin's article traces "pure" trees, where a leaf is only full or empty, so the whole
//! leaf test is a fullness check (seed README, first article). Two shapes are kept:
//!
//! * **octree**: a node splits its cube into 8 children at the three mid-planes. The child
//!   index is `x | y << 1 | z << 2`, each bit being 1 for the upper half of that axis in
//!   the scene's own (unmirrored) coordinates. A node at depth `d` has cubes of `N >> d`
//!   voxels; children at depth `L` are voxels and can only be empty or full.
//! * **bintree**: a node splits along one axis, cycling x, y, z by depth (depth `d` splits
//!   axis `d mod 3`), as Tamminen and Samet describe bintrees (tracer-research.md 3.1).
//!   Child 0 is the lower half, child 1 the upper half. Depth `3L` is the voxel level.
//!
//! Nodes are stored in one array and refer to children by index, so a node may be shared by
//! several parents (a DAG). That is what lets self-similar 1024^3 scenes fit in the guest's
//! memory (tracer-research.md 3.2, "DAG"). A shared node means the same shape wherever it is
//! used, and a node may even be shared between depths; the only rule is that no path from
//! the root reaches past the voxel level, which [`Scene::from_parts`] checks.
//!
//! The x, y, z axes are the world axes of the camera module: y is up for the default views.

use std::collections::HashMap;

use thiserror::Error;

/// Largest `L` the integer scheme is laid out for: with `N = 2^10`, `N * delta_max` stays
/// within 2^30 for both cameras, so that sums of two T values fit in 32 bits
/// (tracer-research.md 2.2).
pub const MAX_LEVELS: u32 = 10;

/// A reference to a child: empty, full, or an interior node (by index).
///
/// Packed into one `u32` (0 = empty, 1 = full, `i + 2` = node `i`) so that the traversal
/// reads one word per child, as the guest does.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Cell(u32);

/// The three kinds of [`Cell`], for matching.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum CellKind {
    /// No voxel inside is set.
    Empty,
    /// Every voxel inside is set.
    Full,
    /// An interior node, by index into the scene's node array.
    Node(u32),
}

impl Cell {
    /// The empty cell.
    pub const EMPTY: Cell = Cell(0);
    /// The full cell.
    pub const FULL: Cell = Cell(1);

    /// A reference to node `index`.
    #[must_use]
    pub fn node(index: u32) -> Cell {
        Cell(index.saturating_add(2))
    }

    /// Which kind of cell this is.
    #[must_use]
    pub fn kind(self) -> CellKind {
        match self.0 {
            0 => CellKind::Empty,
            1 => CellKind::Full,
            n => CellKind::Node(n - 2),
        }
    }

    /// Empty or full, as a plain bool (`None` for an interior node).
    #[must_use]
    pub fn leaf(self) -> Option<bool> {
        match self.0 {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }
}

/// Octree or bintree.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum TreeKind {
    /// 8 children per node, all three axes halved per level.
    Octree,
    /// 2 children per node, axes halved in turn x, y, z.
    Bintree,
}

impl TreeKind {
    /// Children per node.
    #[must_use]
    pub fn arity(self) -> usize {
        match self {
            TreeKind::Octree => 8,
            TreeKind::Bintree => 2,
        }
    }

    /// Tree depth of the voxel level for a scene of `2^levels` voxels a side.
    #[must_use]
    pub fn voxel_depth(self, levels: u32) -> u32 {
        match self {
            TreeKind::Octree => levels,
            TreeKind::Bintree => 3 * levels,
        }
    }

    /// The kind named `octree` or `bintree` (as the command line spells it).
    #[must_use]
    pub fn from_name(name: &str) -> Option<TreeKind> {
        match name {
            "octree" => Some(TreeKind::Octree),
            "bintree" => Some(TreeKind::Bintree),
            _ => None,
        }
    }

    /// Lower-case name (`octree`, `bintree`), as the command line spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            TreeKind::Octree => "octree",
            TreeKind::Bintree => "bintree",
        }
    }
}

/// A scene that does not satisfy the tree rules.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum SceneError {
    /// `levels` outside 1..=10.
    #[error(
        "scene levels {levels} is outside 1..={max}: the integer scheme is laid out for N up to 2^{max}"
    )]
    Levels {
        /// The levels asked for.
        levels: u32,
        /// [`MAX_LEVELS`].
        max: u32,
    },
    /// The child array is not a whole number of nodes.
    #[error("{kind} child array has {len} cells, not a multiple of {arity}")]
    Ragged {
        /// Tree kind.
        kind: &'static str,
        /// Cells given.
        len: usize,
        /// Children per node.
        arity: usize,
    },
    /// A child refers to a node that does not exist.
    #[error("node {from} child {slot} refers to node {to}, but the scene has only {count} nodes")]
    Dangling {
        /// Parent node (`u32::MAX` for the root).
        from: u32,
        /// Child slot.
        slot: usize,
        /// Missing node index.
        to: u32,
        /// Node count.
        count: usize,
    },
    /// A path through an interior node reaches past the voxel depth (this also catches cycles).
    #[error(
        "node {node}, reached at depth {depth}, leads past depth {voxel_depth}, the voxel level where only empty or full cells may stand (too deep or cyclic)"
    )]
    TooDeep {
        /// Node index.
        node: u32,
        /// Depth where it was reached.
        depth: u32,
        /// Voxel depth of the scene.
        voxel_depth: u32,
    },
}

/// A pure octree or bintree scene over `2^levels` voxels a side.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Scene {
    kind: TreeKind,
    levels: u32,
    root: Cell,
    children: Vec<Cell>,
    /// Octree only: per node, full mask (low byte) and non-empty mask (high byte).
    masks: Vec<u16>,
}

impl Scene {
    /// Builds a scene from its parts and checks it: levels in 1..=10, every child index
    /// valid, no interior node at or below the voxel level (which also rules out cycles).
    ///
    /// `children` holds `arity` cells per node, node `i` at `i * arity ..`.
    pub fn from_parts(
        kind: TreeKind,
        levels: u32,
        root: Cell,
        children: Vec<Cell>,
    ) -> Result<Scene, SceneError> {
        if levels == 0 || levels > MAX_LEVELS {
            return Err(SceneError::Levels {
                levels,
                max: MAX_LEVELS,
            });
        }
        let arity = kind.arity();
        if children.len() % arity != 0 {
            return Err(SceneError::Ragged {
                kind: kind.name(),
                len: children.len(),
                arity,
            });
        }
        let count = children.len() / arity;
        let voxel_depth = kind.voxel_depth(levels);
        // height[i] = 0 unknown, else 1 + the number of node levels below i (a node whose
        // children are all leaves has height 1). A node of height h at depth d is legal iff
        // d + h <= voxel_depth.
        let mut height = vec![0u32; count];
        check_height(
            root,
            u32::MAX,
            0,
            0,
            voxel_depth,
            &children,
            arity,
            &mut height,
        )?;
        let masks = if kind == TreeKind::Octree {
            (0..count)
                .map(|i| {
                    let mut full = 0u16;
                    let mut nonempty = 0u16;
                    for (r, c) in children[i * 8..i * 8 + 8].iter().enumerate() {
                        if *c != Cell::EMPTY {
                            nonempty |= 1 << r;
                        }
                        if *c == Cell::FULL {
                            full |= 1 << r;
                        }
                    }
                    full | nonempty << 8
                })
                .collect()
        } else {
            Vec::new()
        };
        Ok(Scene {
            kind,
            levels,
            root,
            children,
            masks,
        })
    }

    /// Octree or bintree.
    #[must_use]
    pub fn kind(&self) -> TreeKind {
        self.kind
    }

    /// `L`: the scene is `2^L` voxels a side.
    #[must_use]
    pub fn levels(&self) -> u32 {
        self.levels
    }

    /// Voxels per side, `2^L`.
    #[must_use]
    pub fn size(&self) -> u32 {
        1 << self.levels
    }

    /// The root cell.
    #[must_use]
    pub fn root(&self) -> Cell {
        self.root
    }

    /// Number of stored interior nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.children.len() / self.kind.arity()
    }

    /// The children of node `index` (`arity` cells), or `None` if there is no such node.
    #[must_use]
    pub fn node(&self, index: u32) -> Option<&[Cell]> {
        let a = self.kind.arity();
        let start = (index as usize).checked_mul(a)?;
        self.children.get(start..start + a)
    }

    /// All child cells, `arity` per node.
    pub(crate) fn cells(&self) -> &[Cell] {
        &self.children
    }

    pub(crate) fn child(&self, node: u32, slot: usize) -> Cell {
        self.children[node as usize * self.kind.arity() + slot]
    }

    /// Octree: (full mask, non-empty mask) of node `node`, bit `r` for child `r`.
    pub(crate) fn masks(&self, node: u32) -> (u8, u8) {
        let m = self.masks[node as usize];
        (m as u8, (m >> 8) as u8)
    }

    /// Whether voxel (x, y, z) is set; coordinates outside the cube are empty.
    #[must_use]
    pub fn voxel(&self, x: u32, y: u32, z: u32) -> bool {
        let n = self.size();
        if x >= n || y >= n || z >= n {
            return false;
        }
        let p = [x, y, z];
        let mut cell = self.root;
        let mut depth = 0u32;
        loop {
            match cell.kind() {
                CellKind::Empty => return false,
                CellKind::Full => return true,
                CellKind::Node(i) => {
                    let slot = match self.kind {
                        TreeKind::Octree => {
                            let s = self.levels - 1 - depth;
                            ((x >> s) & 1 | ((y >> s) & 1) << 1 | ((z >> s) & 1) << 2) as usize
                        }
                        TreeKind::Bintree => {
                            let s = self.levels - 1 - depth / 3;
                            ((p[(depth % 3) as usize] >> s) & 1) as usize
                        }
                    };
                    cell = self.child(i, slot);
                    depth += 1;
                }
            }
        }
    }

    /// Number of set voxels (as `u64`: a full 1024^3 cube has 2^30).
    #[must_use]
    pub fn voxel_count(&self) -> u64 {
        let mut memo: HashMap<(u32, u32), u64> = HashMap::new();
        count_cell(self, self.root, 0, &mut memo)
    }

    /// Renumbers the nodes reachable from the root in depth-first pre-order (children in
    /// slot order) and drops the rest. Builders and [`crate::decode`] return compacted
    /// scenes, so `decode(encode(s)) == s` for them.
    #[must_use]
    pub fn compacted(&self) -> Scene {
        let arity = self.kind.arity();
        let mut order: Vec<u32> = Vec::new();
        let mut new_index: HashMap<u32, u32> = HashMap::new();
        let mut stack: Vec<u32> = Vec::new();
        if let CellKind::Node(i) = self.root.kind() {
            stack.push(i);
        }
        while let Some(i) = stack.pop() {
            if new_index.contains_key(&i) {
                continue;
            }
            new_index.insert(i, order.len() as u32);
            order.push(i);
            for slot in (0..arity).rev() {
                if let CellKind::Node(c) = self.child(i, slot).kind() {
                    if !new_index.contains_key(&c) {
                        stack.push(c);
                    }
                }
            }
        }
        let map = |c: Cell| match c.kind() {
            CellKind::Node(i) => Cell::node(new_index[&i]),
            _ => c,
        };
        let mut children = Vec::with_capacity(order.len() * arity);
        for &i in &order {
            for slot in 0..arity {
                children.push(map(self.child(i, slot)));
            }
        }
        let masks = order
            .iter()
            .filter_map(|&i| self.masks.get(i as usize).copied())
            .collect();
        Scene {
            kind: self.kind,
            levels: self.levels,
            root: map(self.root),
            children,
            masks,
        }
    }

    /// The same voxels as a bintree (x, y, z split in turn). An octree node becomes three
    /// bintree levels; halves that come out all empty or all full collapse into a leaf.
    #[must_use]
    pub fn to_bintree(&self) -> Scene {
        if self.kind == TreeKind::Bintree {
            return self.clone();
        }
        let mut b = Consing::new(2);
        let mut memo: HashMap<u32, Cell> = HashMap::new();
        let root = oct_to_bin(self, self.root, &mut b, &mut memo);
        b.finish(TreeKind::Bintree, self.levels, root)
    }

    /// The same voxels as an octree. Every third bintree level (x splits) starts an octree
    /// node; the eight cells three levels down are its children.
    #[must_use]
    pub fn to_octree(&self) -> Scene {
        if self.kind == TreeKind::Octree {
            return self.clone();
        }
        let mut b = Consing::new(8);
        let mut memo: HashMap<u32, Cell> = HashMap::new();
        let root = bin_to_oct(self, self.root, &mut b, &mut memo);
        b.finish(TreeKind::Octree, self.levels, root)
    }
}

#[allow(clippy::too_many_arguments)]
fn check_height(
    cell: Cell,
    from: u32,
    slot: usize,
    depth: u32,
    voxel_depth: u32,
    children: &[Cell],
    arity: usize,
    height: &mut [u32],
) -> Result<u32, SceneError> {
    let CellKind::Node(i) = cell.kind() else {
        return Ok(0);
    };
    let count = height.len();
    if i as usize >= count {
        return Err(SceneError::Dangling {
            from,
            slot,
            to: i,
            count,
        });
    }
    if depth >= voxel_depth {
        return Err(SceneError::TooDeep {
            node: i,
            depth,
            voxel_depth,
        });
    }
    let known = height[i as usize];
    if known != 0 {
        if depth + known > voxel_depth {
            return Err(SceneError::TooDeep {
                node: i,
                depth,
                voxel_depth,
            });
        }
        return Ok(known);
    }
    let mut h = 0;
    for s in 0..arity {
        let c = children[i as usize * arity + s];
        h = h.max(check_height(
            c,
            i,
            s,
            depth + 1,
            voxel_depth,
            children,
            arity,
            height,
        )?);
    }
    height[i as usize] = h + 1;
    Ok(h + 1)
}

fn count_cell(scene: &Scene, cell: Cell, depth: u32, memo: &mut HashMap<(u32, u32), u64>) -> u64 {
    let vd = scene.kind.voxel_depth(scene.levels);
    match cell.kind() {
        CellKind::Empty => 0,
        CellKind::Full => {
            let bits = match scene.kind {
                TreeKind::Octree => 3 * (vd - depth),
                TreeKind::Bintree => vd - depth,
            };
            1u64 << bits
        }
        CellKind::Node(i) => {
            if let Some(&v) = memo.get(&(i, depth)) {
                return v;
            }
            let mut sum = 0;
            for s in 0..scene.kind.arity() {
                sum += count_cell(scene, scene.child(i, s), depth + 1, memo);
            }
            memo.insert((i, depth), sum);
            sum
        }
    }
}

/// Hash-consing node store: identical child lists become one node, and lists that are all
/// empty or all full become a leaf.
pub(crate) struct Consing {
    arity: usize,
    children: Vec<Cell>,
    table: HashMap<Vec<Cell>, Cell>,
}

impl Consing {
    pub(crate) fn new(arity: usize) -> Consing {
        Consing {
            arity,
            children: Vec::new(),
            table: HashMap::new(),
        }
    }

    pub(crate) fn make(&mut self, kids: &[Cell]) -> Cell {
        debug_assert_eq!(kids.len(), self.arity);
        if kids.iter().all(|&c| c == Cell::EMPTY) {
            return Cell::EMPTY;
        }
        if kids.iter().all(|&c| c == Cell::FULL) {
            return Cell::FULL;
        }
        if let Some(&c) = self.table.get(kids) {
            return c;
        }
        let c = Cell::node((self.children.len() / self.arity) as u32);
        self.children.extend_from_slice(kids);
        self.table.insert(kids.to_vec(), c);
        c
    }

    /// Wraps the store into a compacted scene. The store only ever holds nodes made from
    /// cells of bounded depth, so the checks of `from_parts` cannot fail for well-formed
    /// builder input; if they do, the empty scene is returned rather than a panic.
    pub(crate) fn finish(self, kind: TreeKind, levels: u32, root: Cell) -> Scene {
        match Scene::from_parts(kind, levels, root, self.children) {
            Ok(s) => s.compacted(),
            Err(_) => Scene {
                kind,
                levels: levels.clamp(1, MAX_LEVELS),
                root: Cell::EMPTY,
                children: Vec::new(),
                masks: Vec::new(),
            },
        }
    }
}

fn oct_to_bin(s: &Scene, cell: Cell, b: &mut Consing, memo: &mut HashMap<u32, Cell>) -> Cell {
    let CellKind::Node(i) = cell.kind() else {
        return cell;
    };
    if let Some(&c) = memo.get(&i) {
        return c;
    }
    let mut kids = [Cell::EMPTY; 8];
    for (r, k) in kids.iter_mut().enumerate() {
        *k = oct_to_bin(s, s.child(i, r), b, memo);
    }
    // Octree slot r = x | y<<1 | z<<2; the x split is the top bintree level, z the bottom.
    let mut xs = [Cell::EMPTY; 2];
    for (x, xc) in xs.iter_mut().enumerate() {
        let mut ys = [Cell::EMPTY; 2];
        for (y, yc) in ys.iter_mut().enumerate() {
            let zs = [kids[x | y << 1], kids[x | y << 1 | 4]];
            *yc = b.make(&zs);
        }
        *xc = b.make(&ys);
    }
    let c = b.make(&xs);
    memo.insert(i, c);
    c
}

fn bin_child(s: &Scene, cell: Cell, slot: usize) -> Cell {
    match cell.kind() {
        CellKind::Node(i) => s.child(i, slot),
        _ => cell,
    }
}

fn bin_to_oct(s: &Scene, cell: Cell, b: &mut Consing, memo: &mut HashMap<u32, Cell>) -> Cell {
    let CellKind::Node(i) = cell.kind() else {
        return cell;
    };
    if let Some(&c) = memo.get(&i) {
        return c;
    }
    let mut kids = [Cell::EMPTY; 8];
    for (r, k) in kids.iter_mut().enumerate() {
        let xc = bin_child(s, cell, r & 1);
        let yc = bin_child(s, xc, (r >> 1) & 1);
        let zc = bin_child(s, yc, (r >> 2) & 1);
        *k = bin_to_oct(s, zc, b, memo);
    }
    let c = b.make(&kids);
    memo.insert(i, c);
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_packing() {
        assert_eq!(Cell::EMPTY.kind(), CellKind::Empty);
        assert_eq!(Cell::FULL.kind(), CellKind::Full);
        assert_eq!(Cell::node(0o17).kind(), CellKind::Node(0o17));
    }

    #[test]
    fn rejects_bad_parts() {
        assert!(matches!(
            Scene::from_parts(TreeKind::Octree, 0, Cell::EMPTY, vec![]),
            Err(SceneError::Levels { .. })
        ));
        assert!(matches!(
            Scene::from_parts(TreeKind::Octree, 2, Cell::node(0), vec![Cell::EMPTY; 7]),
            Err(SceneError::Ragged { .. })
        ));
        assert!(matches!(
            Scene::from_parts(TreeKind::Octree, 2, Cell::node(1), vec![Cell::EMPTY; 8]),
            Err(SceneError::Dangling { .. })
        ));
        // A node that refers to itself is an infinitely deep tree.
        let mut kids = vec![Cell::EMPTY; 8];
        kids[3] = Cell::node(0);
        assert!(matches!(
            Scene::from_parts(TreeKind::Octree, 3, Cell::node(0), kids),
            Err(SceneError::TooDeep { .. })
        ));
    }

    #[test]
    fn conversions_keep_voxels() {
        // One level-2 octree with a mixed child: voxel (1, 2, 3) and the whole x>=2,y<2,z<2 octant.
        let mut kids = vec![Cell::EMPTY; 16];
        kids[1] = Cell::FULL;
        kids[4 | 2] = Cell::node(1);
        kids[8 + (1 | 4)] = Cell::FULL;
        let s = Scene::from_parts(TreeKind::Octree, 2, Cell::node(0), kids).unwrap();
        let b = s.to_bintree();
        let o = b.to_octree();
        for x in 0..4 {
            for y in 0..4 {
                for z in 0..4 {
                    let want = (x >= 2 && y < 2 && z < 2) || (x, y, z) == (1, 2, 3);
                    assert_eq!(s.voxel(x, y, z), want, "octree {x} {y} {z}");
                    assert_eq!(b.voxel(x, y, z), want, "bintree {x} {y} {z}");
                    assert_eq!(o.voxel(x, y, z), want, "back {x} {y} {z}");
                }
            }
        }
        assert_eq!(s.voxel_count(), 9);
        assert_eq!(b.voxel_count(), 9);
        assert_eq!(o, s.compacted());
    }
}
