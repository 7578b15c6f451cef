//! Property tests: random scenes and views keep the octree and bintree pictures equal, the
//! coherent and object-order renderers equal to the plain one, the encoding reversible, and
//! malformed input an error rather than a panic.

use proptest::prelude::*;
use tracer::camera::{BLOCK_WORDS, CameraBlock, View};
use tracer::render::render;
use tracer::trace::{Stats, trace};
use tracer::{Scene, VoxelBox, build, decode, render_coherent, render_splat};

const LEVELS: u32 = 4;

fn scene_strategy() -> impl Strategy<Value = Scene> {
    let n = 1u32 << LEVELS;
    let boxes = prop::collection::vec(((0..n, 0..n, 0..n), (1..n, 1..n, 1..n)), 0..5);
    let voxels = prop::collection::vec((0..n, 0..n, 0..n), 0..12);
    (boxes, voxels).prop_map(move |(boxes, voxels)| {
        let mut list: Vec<VoxelBox> = boxes
            .into_iter()
            .map(|((x, y, z), (w, h, d))| VoxelBox {
                lo: [x, y, z],
                hi: [(x + w).min(n), (y + h).min(n), (z + d).min(n)],
            })
            .collect();
        list.extend(voxels.into_iter().map(|(x, y, z)| VoxelBox {
            lo: [x, y, z],
            hi: [x + 1, y + 1, z + 1],
        }));
        build::boxes(LEVELS, &list).unwrap()
    })
}

fn dir_strategy() -> impl Strategy<Value = [i32; 3]> {
    (-40i32..=40, -40i32..=40, -40i32..=40)
        .prop_filter("non-zero direction", |&(x, y, z)| (x, y, z) != (0, 0, 0))
        .prop_map(|(x, y, z)| [x, y, z])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn octree_equals_bintree(scene in scene_strategy(), dir in dir_strategy(), persp in any::<bool>()) {
        let view = View::new(dir, 24, 18);
        let block = if persp { CameraBlock::perspective(LEVELS, &view) } else { CameraBlock::orthographic(LEVELS, &view) }.unwrap();
        let bin = scene.to_bintree();
        let mut stats = Stats::default();
        for y in 0..18 {
            for x in 0..24 {
                if let Some(ray) = block.ray(x, y) {
                    prop_assert_eq!(trace(&scene, &ray, &mut stats), trace(&bin, &ray, &mut stats), "pixel ({}, {})", x, y);
                }
            }
        }
        prop_assert_eq!(render(&scene, &block).unwrap().frame, render(&bin, &block).unwrap().frame);
    }

    #[test]
    fn coherent_equals_plain(scene in scene_strategy(), dir in dir_strategy()) {
        let block = CameraBlock::orthographic(LEVELS, &View::new(dir, 40, 30)).unwrap();
        prop_assert_eq!(render_coherent(&scene, &block).unwrap().frame, render(&scene, &block).unwrap().frame);
    }

    #[test]
    fn object_order_equals_plain(scene in scene_strategy(), dir in dir_strategy(), zoom in 0.5f64..4.0, bintree in any::<bool>()) {
        let view = View { zoom, ..View::new(dir, 37, 29) };
        let block = CameraBlock::orthographic(LEVELS, &view).unwrap();
        let s = if bintree { scene.to_bintree() } else { scene };
        prop_assert_eq!(render_splat(&s, &block).unwrap().frame, render(&s, &block).unwrap().frame);
    }

    #[test]
    fn encoding_round_trips(scene in scene_strategy()) {
        let bytes = scene.encode().unwrap();
        prop_assert_eq!(&decode(&bytes).unwrap(), &scene);
        let bin = scene.to_bintree();
        let bytes = bin.encode().unwrap();
        prop_assert_eq!(&decode(&bytes).unwrap(), &bin);
        prop_assert_eq!(bin.to_octree(), scene);
    }

    #[test]
    fn mutated_encodings_never_panic(scene in scene_strategy(), bintree in any::<bool>(), edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6)) {
        let s = if bintree { scene.to_bintree() } else { scene };
        let mut bytes = s.encode().unwrap();
        for (at, value) in edits {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        if let Ok(back) = decode(&bytes) {
            // Whatever decodes is a valid scene that encodes and decodes to itself.
            let again = back.encode().unwrap();
            prop_assert_eq!(decode(&again).unwrap(), back);
        }
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200), magic in any::<bool>()) {
        let mut bytes = bytes;
        if magic && bytes.len() >= 10 {
            bytes[0] = 0x4B;
            bytes[1] = 0x54;
            let len = bytes.len() as u16;
            bytes[8..10].copy_from_slice(&len.to_le_bytes());
        }
        let _ = decode(&bytes);
    }

    #[test]
    fn arbitrary_camera_words_never_panic(words in prop::collection::vec(any::<u16>(), BLOCK_WORDS..=BLOCK_WORDS)) {
        let mut words = words;
        words[0] = tracer::camera::BLOCK_MAGIC;
        words[1] = 0x100 | (words[1] & 1);
        if let Ok(block) = CameraBlock::from_words(&words) {
            prop_assert_eq!(block.to_words(), words);
            let scene = build::full(block.levels).unwrap();
            if usize::from(block.width) * usize::from(block.height) <= 4096 {
                let _ = render(&scene, &block).unwrap();
            }
        }
    }
}
