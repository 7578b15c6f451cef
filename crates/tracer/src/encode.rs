//! The scene's memory encoding: 16-bit little-endian words, as the guest reads them.
//!
//! The layout follows format A of tracer-research.md 3.2 (a mask word plus pointers to mixed
//! children, 4 B a mixed node) turned into a DAG (shared subtrees, Kämpe et al. 2013): a
//! node is stored once and every parent points at it. All offsets are byte offsets from
//! the first byte of the blob, so the guest adds its load address once; they are even, so
//! a word fetch through them never needs alignment fixing.
//!
//! ```text
//! word 0   magic 052113 (0x544B, bytes 'K' 'T')
//! word 1   kind in the low byte (0 = octree, 1 = bintree), format version 1 in the high byte
//! word 2   L (1..=10): the scene is 2^L voxels a side
//! word 3   root reference
//! word 4   length of the whole blob in bytes (even, at most 65534)
//! word 5.. nodes, the root node first, then depth-first pre-order
//!
//! reference  0 = empty, 1 = full, otherwise the byte offset of a node (even, >= 10)
//!
//! octree node   word: full mask in the low byte, mixed mask in the high byte; bit r is
//!               child r = x | y<<1 | z<<2 (1 = upper half), masks disjoint.
//!               Then one word per mixed child, in increasing r: the child's offset.
//!               A child in neither mask is empty. Size 2 + 2 * popcount(mixed) bytes.
//!               The guest finds the slot of child r as popcount(mixed & ((1 << r) - 1)).
//! bintree node  two words: the references of the lower and the upper half along the
//!               node's split axis (x, y, z in turn by depth). Size 4 bytes.
//! ```
//!
//! Offsets are 16 bits, so a blob is at most 65534 bytes; [`encode`] reports a scene that
//! does not fit. The guest has 56 KB of RAM for program, scene and stack, so the scenes it
//! traces are well below that.
//!
//! [`decode`] checks every word it relies on and reports the first problem with its byte
//! offset; it never panics, whatever the input.

use std::collections::HashMap;

use thiserror::Error;

use crate::scene::{Cell, CellKind, MAX_LEVELS, Scene, SceneError, TreeKind};

/// Word 0 of every encoded scene.
pub const MAGIC: u16 = 0x544B;
/// Format version in the high byte of word 1.
pub const VERSION: u8 = 1;
/// Bytes of header before the first node.
pub const HEADER_BYTES: usize = 10;
/// Largest encoded scene: offsets are 16-bit and even.
pub const MAX_BYTES: usize = 65534;

/// A scene that does not fit the 16-bit encoding.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum EncodeError {
    /// The blob would be longer than 16-bit offsets can address.
    #[error(
        "encoded {kind} would take {bytes} bytes ({nodes} nodes); 16-bit offsets address at most {MAX_BYTES} bytes: use fewer levels or a scene with more shared subtrees"
    )]
    TooBig {
        /// Tree kind.
        kind: &'static str,
        /// Bytes needed.
        bytes: usize,
        /// Reachable nodes.
        nodes: usize,
    },
}

/// An encoded scene that cannot be read.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum DecodeError {
    /// Fewer bytes than the header.
    #[error("encoded scene has {0} bytes, shorter than the {HEADER_BYTES}-byte header")]
    Short(usize),
    /// Odd byte count.
    #[error("encoded scene has an odd length of {0} bytes; it is a sequence of 16-bit words")]
    OddLength(usize),
    /// Wrong magic word.
    #[error("word 0 is {0:#06x}, not the scene magic {MAGIC:#06x}: not an encoded scene")]
    Magic(u16),
    /// Unknown kind or version.
    #[error(
        "word 1 is {0:#06x}: kind must be 0 (octree) or 1 (bintree) with version {VERSION} in the high byte"
    )]
    Kind(u16),
    /// Header length word disagrees with the data.
    #[error("header says {header} bytes but {actual} were given")]
    Length {
        /// Word 4.
        header: usize,
        /// Bytes present.
        actual: usize,
    },
    /// A reference is odd, inside the header or past the end.
    #[error(
        "reference {value:#06x} at byte {at}: a node offset must be even, at least {HEADER_BYTES} and inside the {len}-byte blob"
    )]
    BadReference {
        /// Byte offset of the word holding the reference (6 for the root).
        at: usize,
        /// The reference.
        value: u16,
        /// Blob length.
        len: usize,
    },
    /// An octree child pointer is 0 or 1 (leaves go in the masks, not in pointers).
    #[error(
        "octree node at byte {node} has mixed child {slot} pointing to {value}; a mixed child must point to a node"
    )]
    LeafPointer {
        /// Node offset.
        node: usize,
        /// Child slot.
        slot: usize,
        /// The pointer.
        value: u16,
    },
    /// Full and mixed masks overlap.
    #[error(
        "octree node at byte {node} has full mask {full:#05o} and mixed mask {mixed:#05o} sharing bits"
    )]
    MaskOverlap {
        /// Node offset.
        node: usize,
        /// Full mask.
        full: u8,
        /// Mixed mask.
        mixed: u8,
    },
    /// A node's words run past the end.
    #[error("node at byte {node} needs {need} bytes but the blob ends at byte {len}")]
    Truncated {
        /// Node offset.
        node: usize,
        /// Bytes the node needs.
        need: usize,
        /// Blob length.
        len: usize,
    },
    /// The tree breaks a scene rule (depth, levels).
    #[error("encoded scene is not a valid tree: {0}")]
    Scene(#[from] SceneError),
}

fn push_word(out: &mut Vec<u8>, w: u16) {
    out.extend_from_slice(&w.to_le_bytes());
}

fn node_bytes(scene: &Scene, i: u32) -> usize {
    match scene.kind() {
        TreeKind::Octree => {
            let (full, nonempty) = scene.masks(i);
            2 + 2 * (nonempty & !full).count_ones() as usize
        }
        TreeKind::Bintree => 4,
    }
}

/// Encodes the scene in the layout of the module docs. Only nodes reachable from the root
/// are written, each once.
pub fn encode(scene: &Scene) -> Result<Vec<u8>, EncodeError> {
    let s = scene.compacted();
    let count = s.node_count();
    let mut offsets = Vec::with_capacity(count);
    let mut at = HEADER_BYTES;
    for i in 0..count as u32 {
        offsets.push(at);
        at += node_bytes(&s, i);
    }
    if at > MAX_BYTES {
        return Err(EncodeError::TooBig {
            kind: s.kind().name(),
            bytes: at,
            nodes: count,
        });
    }
    let reference = |c: Cell| -> u16 {
        match c.kind() {
            CellKind::Empty => 0,
            CellKind::Full => 1,
            CellKind::Node(i) => offsets[i as usize] as u16,
        }
    };
    let mut out = Vec::with_capacity(at);
    push_word(&mut out, MAGIC);
    let kind = match s.kind() {
        TreeKind::Octree => 0,
        TreeKind::Bintree => 1,
    };
    push_word(&mut out, kind | u16::from(VERSION) << 8);
    push_word(&mut out, s.levels() as u16);
    push_word(&mut out, reference(s.root()));
    push_word(&mut out, at as u16);
    for i in 0..count as u32 {
        match s.kind() {
            TreeKind::Octree => {
                let (full, nonempty) = s.masks(i);
                let mixed = nonempty & !full;
                push_word(&mut out, u16::from(full) | u16::from(mixed) << 8);
                for r in 0..8 {
                    if mixed >> r & 1 == 1 {
                        push_word(&mut out, reference(s.child(i, r)));
                    }
                }
            }
            TreeKind::Bintree => {
                push_word(&mut out, reference(s.child(i, 0)));
                push_word(&mut out, reference(s.child(i, 1)));
            }
        }
    }
    Ok(out)
}

struct Reader<'a> {
    bytes: &'a [u8],
    kind: TreeKind,
    index: HashMap<usize, u32>,
    children: Vec<Cell>,
    pending: Vec<usize>,
}

impl Reader<'_> {
    fn word(&self, at: usize) -> u16 {
        u16::from_le_bytes([self.bytes[at], self.bytes[at + 1]])
    }

    /// Turns a reference word into a cell, queueing a node offset not seen before.
    fn reference(&mut self, at: usize, value: u16) -> Result<Cell, DecodeError> {
        let len = self.bytes.len();
        match value {
            0 => Ok(Cell::EMPTY),
            1 => Ok(Cell::FULL),
            v => {
                let off = usize::from(v);
                if off % 2 == 1 || off < HEADER_BYTES || off + 2 > len {
                    return Err(DecodeError::BadReference { at, value: v, len });
                }
                let next = self.index.len() as u32;
                let i = *self.index.entry(off).or_insert_with(|| {
                    self.pending.push(off);
                    next
                });
                Ok(Cell::node(i))
            }
        }
    }

    fn node(&mut self, off: usize) -> Result<(), DecodeError> {
        let len = self.bytes.len();
        match self.kind {
            TreeKind::Octree => {
                let m = self.word(off);
                let (full, mixed) = (m as u8, (m >> 8) as u8);
                if full & mixed != 0 {
                    return Err(DecodeError::MaskOverlap {
                        node: off,
                        full,
                        mixed,
                    });
                }
                let need = 2 + 2 * mixed.count_ones() as usize;
                if off + need > len {
                    return Err(DecodeError::Truncated {
                        node: off,
                        need,
                        len,
                    });
                }
                let mut kids = [Cell::EMPTY; 8];
                let mut at = off + 2;
                for (r, kid) in kids.iter_mut().enumerate() {
                    if full >> r & 1 == 1 {
                        *kid = Cell::FULL;
                    } else if mixed >> r & 1 == 1 {
                        let v = self.word(at);
                        if v < 2 {
                            return Err(DecodeError::LeafPointer {
                                node: off,
                                slot: r,
                                value: v,
                            });
                        }
                        *kid = self.reference(at, v)?;
                        at += 2;
                    }
                }
                self.children.extend_from_slice(&kids);
            }
            TreeKind::Bintree => {
                if off + 4 > len {
                    return Err(DecodeError::Truncated {
                        node: off,
                        need: 4,
                        len,
                    });
                }
                let lo = self.reference(off, self.word(off))?;
                let hi = self.reference(off + 2, self.word(off + 2))?;
                self.children.extend_from_slice(&[lo, hi]);
            }
        }
        Ok(())
    }
}

/// Reads an encoded scene back, checking every rule of the layout and of the tree.
pub fn decode(bytes: &[u8]) -> Result<Scene, DecodeError> {
    if bytes.len() < HEADER_BYTES {
        return Err(DecodeError::Short(bytes.len()));
    }
    if bytes.len() % 2 == 1 {
        return Err(DecodeError::OddLength(bytes.len()));
    }
    let w = |i: usize| u16::from_le_bytes([bytes[2 * i], bytes[2 * i + 1]]);
    if w(0) != MAGIC {
        return Err(DecodeError::Magic(w(0)));
    }
    let kind = match w(1) {
        k if k == u16::from(VERSION) << 8 => TreeKind::Octree,
        k if k == 1 | u16::from(VERSION) << 8 => TreeKind::Bintree,
        k => return Err(DecodeError::Kind(k)),
    };
    let levels = u32::from(w(2));
    if levels == 0 || levels > MAX_LEVELS {
        return Err(SceneError::Levels {
            levels,
            max: MAX_LEVELS,
        }
        .into());
    }
    if usize::from(w(4)) != bytes.len() {
        return Err(DecodeError::Length {
            header: usize::from(w(4)),
            actual: bytes.len(),
        });
    }
    let mut r = Reader {
        bytes,
        kind,
        index: HashMap::new(),
        children: Vec::new(),
        pending: Vec::new(),
    };
    let root = r.reference(6, w(3))?;
    // Nodes get indices in the order first seen, which is breadth-first; any order is fine
    // here, because the result is compacted into pre-order below. A cyclic or over-deep
    // blob is caught by `from_parts` (each node is read once, so reading terminates).
    let mut next = 0;
    while next < r.pending.len() {
        let off = r.pending[next];
        r.node(off)?;
        next += 1;
    }
    Ok(Scene::from_parts(kind, levels, root, r.children)?.compacted())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::build;

    #[test]
    fn header_and_octree_layout() {
        let s = build::single_voxel(2, [1, 2, 3]).unwrap();
        let b = encode(&s).unwrap();
        let words: Vec<u16> = b
            .chunks(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        // Root node at 10: mixed child r = 0|2|4 = 6 (x<2, y>=2, z>=2) at 14; that node has
        // local voxel (1, 0, 1), r = 5, full.
        assert_eq!(words, vec![MAGIC, 0o400, 2, 10, 16, 0o100 << 8, 14, 0o40]);
        assert_eq!(decode(&b).unwrap(), s);
    }

    #[test]
    fn bintree_layout() {
        let s = build::full(1).unwrap();
        let b = encode(&s.to_bintree()).unwrap();
        assert_eq!(b, [0x4B, 0x54, 1, 1, 1, 0, 1, 0, 10, 0]);
        let s = build::single_voxel(1, [1, 0, 0]).unwrap().to_bintree();
        let b = encode(&s).unwrap();
        let words: Vec<u16> = b
            .chunks(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        assert_eq!(words, vec![MAGIC, 0o401, 1, 10, 22, 0, 14, 18, 0, 1, 0]);
        assert_eq!(decode(&b).unwrap(), s);
    }

    #[test]
    fn too_big_is_an_error() {
        let s = build::default_sphere(8).unwrap();
        assert!(matches!(
            encode(&s.to_bintree()),
            Err(EncodeError::TooBig { .. })
        ));
    }

    #[test]
    fn malformed_inputs() {
        let good = encode(&build::default_sphere(4).unwrap()).unwrap();
        assert_eq!(decode(&good[..4]), Err(DecodeError::Short(4)));
        let mut bad = good.clone();
        bad[0] ^= 1;
        assert!(matches!(decode(&bad), Err(DecodeError::Magic(_))));
        let mut bad = good.clone();
        bad[6] = 3;
        bad[7] = 0;
        assert!(matches!(
            decode(&bad),
            Err(DecodeError::BadReference { at: 6, .. })
        ));
        let mut bad = good.clone();
        bad.truncate(good.len() - 2);
        assert!(matches!(decode(&bad), Err(DecodeError::Length { .. })));
        // A root that points at itself through its first mixed child.
        let mut bad = good.clone();
        let mixed = bad[11];
        assert_ne!(mixed, 0);
        bad[12] = 10;
        bad[13] = 0;
        assert!(matches!(
            decode(&bad),
            Err(DecodeError::Scene(SceneError::TooDeep { .. }))
        ));
    }
}
