use super::*;
use crate::{COORD_MAX, COORD_MIN, line_dots};
use proptest::prelude::*;
use std::collections::BTreeSet;

fn lit(k: &Kernel) -> BTreeSet<(i16, i16)> {
    let mut s = BTreeSet::new();
    for j in 0..HEIGHT {
        for i in 0..WIDTH {
            if k.frame().dot(i, j) {
                s.insert((i, j));
            }
        }
    }
    s
}

fn noise(seed: u64) -> Frame {
    let mut x = seed | 1;
    let bytes: Vec<u8> = (0..crate::VRAM_SIZE)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect();
    Frame::from_bytes(&bytes).unwrap()
}

#[test]
fn new_kernel_is_dark_in_set_mode() {
    let k = Kernel::new();
    assert_eq!(k.mode(), Mode::Set);
    assert_eq!(k.frame(), &Frame::new());
}

#[test]
fn clear_ignores_the_mode() {
    let mut k = Kernel::with_frame(noise(7));
    k.setmod(2).unwrap();
    k.clear();
    assert_eq!(k.frame(), &Frame::new());
}

#[test]
fn setmod_rejects_unknown_modes_and_keeps_the_old_one() {
    let mut k = Kernel::new();
    k.setmod(2).unwrap();
    assert_eq!(k.setmod(3), Err(GkError::BadMode { mode: 3 }));
    assert_eq!(k.setmod(-1), Err(GkError::BadMode { mode: -1 }));
    assert_eq!(k.mode(), Mode::Xor);
    k.setmod(0).unwrap();
    assert_eq!(k.mode(), Mode::Clear);
}

#[test]
fn point_and_tpoint_in_every_mode() {
    let mut k = Kernel::new();
    k.point(5, 6);
    assert_eq!(k.tpoint(5, 6), 1);
    assert_eq!(k.tpoint(6, 5), 0);
    k.setmod(2).unwrap();
    k.point(5, 6);
    assert_eq!(k.tpoint(5, 6), 0);
    k.point(5, 6);
    k.setmod(0).unwrap();
    k.point(5, 6);
    assert_eq!(k.tpoint(5, 6), 0);
    assert_eq!(k.frame(), &Frame::new());
    k.setmod(1).unwrap();
    k.point(-1, 0);
    k.point(400, 285);
    assert_eq!(k.frame(), &Frame::new());
    assert_eq!(k.tpoint(-1, 0), 0);
    assert_eq!(k.tpoint(i16::MIN, i16::MAX), 0);
}

#[test]
fn line_draws_its_dots_and_rejects_huge_coordinates() {
    let mut k = Kernel::new();
    k.line(10, 10, 15, 12).unwrap();
    let want: BTreeSet<_> = line_dots(10, 10, 15, 12).unwrap().into_iter().collect();
    assert_eq!(lit(&k), want);
    let err = k.line(0, 0, 0, -9000).unwrap_err();
    assert_eq!(
        err,
        GkError::OutOfRange {
            routine: "LINE",
            arg: "Y1",
            value: -9000,
            min: COORD_MIN,
            max: COORD_MAX
        }
    );
    assert!(err.to_string().starts_with("LINE: argument Y1 = -9000"));
    assert_eq!(lit(&k), want, "a rejected LINE draws nothing");
}

#[test]
fn line_clear_mode_erases_exactly_its_dots() {
    let mut k = Kernel::new();
    k.frect(0, 0, 399, 285);
    k.setmod(0).unwrap();
    k.line(-50, 300, 450, -20).unwrap();
    let gone: BTreeSet<_> = line_dots(-50, 300, 450, -20)
        .unwrap()
        .into_iter()
        .filter(|&(i, j)| crate::dot_address(i, j).is_some())
        .collect();
    assert!(!gone.is_empty());
    assert_eq!(k.frame().lit_dots() as usize, 400 * 286 - gone.len());
    for (i, j) in gone {
        assert_eq!(k.tpoint(i, j), 0);
    }
}

#[test]
fn hspan_clips_and_takes_ends_in_any_order() {
    let mut k = Kernel::new();
    k.hspan(395, -3, 0);
    assert_eq!(lit(&k), (0..=395).map(|i| (i, 0)).collect());
    k.clear();
    k.hspan(i16::MIN, i16::MAX, 285);
    assert_eq!(k.frame().lit_dots(), 400);
    k.hspan(0, 10, 286);
    k.hspan(0, 10, -1);
    k.hspan(-10, -1, 5);
    k.hspan(400, 500, 5);
    assert_eq!(k.frame().lit_dots(), 400);
}

#[test]
fn rect_outline_visits_each_dot_once() {
    let mut k = Kernel::new();
    k.setmod(2).unwrap();
    k.rect(12, 7, 2, 3);
    let mut want = BTreeSet::new();
    for i in 2..=12 {
        want.insert((i, 3));
        want.insert((i, 7));
    }
    for j in 3..=7 {
        want.insert((2, j));
        want.insert((12, j));
    }
    assert_eq!(lit(&k), want);
}

#[test]
fn degenerate_rects_are_single_spans() {
    let mut k = Kernel::new();
    k.setmod(2).unwrap();
    k.rect(5, 5, 5, 5);
    assert_eq!(lit(&k), BTreeSet::from([(5, 5)]));
    k.rect(5, 5, 5, 5);
    k.rect(3, 9, 3, 4);
    assert_eq!(lit(&k), (4..=9).map(|j| (3, j)).collect());
    k.clear();
    k.rect(8, 2, 1, 2);
    assert_eq!(lit(&k), (1..=8).map(|i| (i, 2)).collect());
    k.clear();
    k.rect(1, 1, 2, 2);
    assert_eq!(lit(&k), BTreeSet::from([(1, 1), (2, 1), (1, 2), (2, 2)]));
}

#[test]
fn frect_fills_and_clips() {
    let mut k = Kernel::new();
    k.frect(-5, -5, 4, 2);
    assert_eq!(k.frame().lit_dots(), 5 * 3);
    k.clear();
    k.frect(i16::MAX, i16::MAX, i16::MIN, i16::MIN);
    assert_eq!(k.frame().lit_dots(), 400 * 286);
    assert!(
        k.frame().as_bytes()[crate::VISIBLE_BYTES..]
            .iter()
            .all(|&b| b == 0)
    );
}

#[test]
fn pline_shares_vertices_without_double_visits() {
    let mut k = Kernel::new();
    k.setmod(2).unwrap();
    let x = [0, 10, 10, 20];
    let y = [0, 0, 10, 3];
    k.pline(4, &x, &y).unwrap();
    let mut want = BTreeSet::new();
    for w in [(0, 0, 10, 0), (10, 0, 10, 10), (10, 10, 20, 3)] {
        want.extend(line_dots(w.0, w.1, w.2, w.3).unwrap());
    }
    assert_eq!(lit(&k), want, "in XOR every vertex stays lit");
}

#[test]
fn pline_counts_and_errors() {
    let mut k = Kernel::new();
    k.pline(0, &[], &[]).unwrap();
    k.pline(-3, &[1], &[1]).unwrap();
    assert_eq!(k.frame().lit_dots(), 0);
    k.pline(1, &[7, 8], &[9, 9]).unwrap();
    assert_eq!(lit(&k), BTreeSet::from([(7, 9)]));
    assert_eq!(
        k.pline(3, &[1, 2, 3], &[1, 2]),
        Err(GkError::ArrayTooShort {
            routine: "PLINE",
            array: "Y",
            count: 3,
            len: 2
        })
    );
    assert!(matches!(
        k.pline(2, &[1, 9000], &[1, 2]),
        Err(GkError::OutOfRange {
            routine: "PLINE",
            value: 9000,
            ..
        })
    ));
    assert_eq!(lit(&k), BTreeSet::from([(7, 9)]));
}

#[test]
fn text_draws_glyph_dots_at_the_cell_rows_1_to_7() {
    let mut k = Kernel::new();
    k.text(100, 50, 2, b"LT").unwrap();
    let mut want = BTreeSet::new();
    for j in 51..=57 {
        want.insert((100, j));
    }
    for i in 101..=104 {
        want.insert((i, 51));
    }
    for i in 106..=110 {
        want.insert((i, 57));
    }
    for j in 51..=56 {
        want.insert((108, j));
    }
    assert_eq!(lit(&k), want);
}

#[test]
fn text_leaves_background_and_skips_unknown_codes() {
    let mut k = Kernel::new();
    k.frect(0, 0, 20, 10);
    let before = k.frame().lit_dots();
    k.text(0, 0, 3, &[0o1, 0o177, 0o240]).unwrap();
    assert_eq!(k.frame().lit_dots(), before);
    k.clear();
    k.text(0, 0, 2, &[0o7, b'I']).unwrap();
    assert!(k.tpoint(8, 1) == 1 && k.tpoint(2, 1) == 0);
}

#[test]
fn text_stops_right_of_the_screen_and_checks_arguments() {
    let mut k = Kernel::new();
    k.text(396, 0, 3, b"III").unwrap();
    // Only the first 'I' reaches the screen: 3 + 3 dots of its bars, 5 of its stem.
    assert_eq!(lit(&k).len(), 11);
    assert!(lit(&k).iter().all(|d| d.0 >= 397));
    assert_eq!(
        k.text(0, 0, 4, b"abc"),
        Err(GkError::ArrayTooShort {
            routine: "TEXT",
            array: "S",
            count: 4,
            len: 3
        })
    );
    assert!(k.text(0, 9000, 1, b"a").is_err());
    k.text(0, 0, -1, b"").unwrap();
    k.text(COORD_MIN, COORD_MIN, 32, &[b'#'; 32]).unwrap();
}

fn coord() -> impl Strategy<Value = i16> {
    prop_oneof![3 => -40i16..440, 1 => COORD_MIN..=COORD_MAX]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn xor_line_twice_restores_the_frame(seed in any::<u64>(), x0 in coord(), y0 in coord(),
                                         x1 in coord(), y1 in coord()) {
        let start = noise(seed);
        let mut k = Kernel::with_frame(start.clone());
        k.setmod(2).unwrap();
        k.line(x0, y0, x1, y1).unwrap();
        k.line(x1, y1, x0, y0).unwrap();
        prop_assert_eq!(k.frame(), &start);
    }

    #[test]
    fn swapped_ends_draw_the_same_frame(mode in 0i16..3, seed in any::<u64>(), x0 in coord(),
                                        y0 in coord(), x1 in coord(), y1 in coord()) {
        let mut a = Kernel::with_frame(noise(seed));
        let mut b = a.clone();
        a.setmod(mode).unwrap();
        b.setmod(mode).unwrap();
        a.line(x0, y0, x1, y1).unwrap();
        b.line(x1, y1, x0, y0).unwrap();
        prop_assert_eq!(a.frame(), b.frame());
    }

    #[test]
    fn xor_line_lights_exactly_its_visible_dots(x0 in coord(), y0 in coord(),
                                                x1 in coord(), y1 in coord()) {
        let mut k = Kernel::new();
        k.setmod(2).unwrap();
        k.line(x0, y0, x1, y1).unwrap();
        let want: BTreeSet<_> = line_dots(x0, y0, x1, y1).unwrap().into_iter()
            .filter(|&(i, j)| crate::dot_address(i, j).is_some()).collect();
        prop_assert_eq!(lit(&k), want);
    }

    #[test]
    fn xor_figures_twice_restore_the_frame(seed in any::<u64>(), x0 in coord(), y0 in coord(),
                                           x1 in coord(), y1 in coord(),
                                           xs in prop::collection::vec(coord(), 1..8),
                                           ys in prop::collection::vec(coord(), 8),
                                           s in prop::collection::vec(any::<u8>(), 0..12)) {
        let start = noise(seed);
        let mut k = Kernel::with_frame(start.clone());
        k.setmod(2).unwrap();
        let n = xs.len() as i16;
        for _ in 0..2 {
            k.hspan(x0, x1, y0);
            k.rect(x0, y0, x1, y1);
            k.frect(x0 / 16, y0 / 16, x1 / 16, y1 / 16);
            k.pline(n, &xs, &ys).unwrap();
            k.text(x0, y1, s.len() as i16, &s).unwrap();
        }
        prop_assert_eq!(k.frame(), &start);
    }

    #[test]
    fn rect_is_xor_exact(x0 in -20i16..420, y0 in -20i16..300, x1 in -20i16..420, y1 in -20i16..300) {
        let mut k = Kernel::new();
        k.setmod(2).unwrap();
        k.rect(x0, y0, x1, y1);
        let (xl, xr, yb, yt) = (x0.min(x1), x0.max(x1), y0.min(y1), y0.max(y1));
        let want: BTreeSet<_> = (xl..=xr).flat_map(|i| (yb..=yt).map(move |j| (i, j)))
            .filter(|&(i, j)| i == xl || i == xr || j == yb || j == yt)
            .filter(|&(i, j)| crate::dot_address(i, j).is_some())
            .collect();
        prop_assert_eq!(lit(&k), want);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    #[test]
    fn any_arguments_are_handled_without_panic(a in any::<i16>(), b in any::<i16>(),
                                               c in any::<i16>(), d in any::<i16>(),
                                               m in any::<i16>(),
                                               s in prop::collection::vec(any::<u8>(), 0..8)) {
        let mut k = Kernel::new();
        let ok_mode = k.setmod(m).is_ok();
        prop_assert_eq!(ok_mode, (0..3).contains(&m));
        k.point(a, b);
        let _ = k.tpoint(c, d);
        let in_range = [a, b, c, d].iter().all(|v| (COORD_MIN..=COORD_MAX).contains(v));
        prop_assert_eq!(k.line(a, b, c, d).is_ok(), in_range);
        k.hspan(a, b, c);
        k.rect(a, b, c, d);
        k.frect(a, b, c, d);
        let _ = k.pline(m, &[a, b, c], &[d, c, b]);
        let _ = k.text(a, b, m, &s);
    }
}
