use super::*;
use crate::{Frame, Mode, line_dots};
use proptest::prelude::*;
use std::collections::BTreeSet;

fn lit(k: &Kernel) -> BTreeSet<(i16, i16)> {
    (0..HEIGHT)
        .flat_map(|j| (0..WIDTH).map(move |i| (i, j)))
        .filter(|&(i, j)| k.frame().dot(i, j))
        .collect()
}

fn on_screen(dots: Vec<(i16, i16)>) -> impl Iterator<Item = (i16, i16)> {
    dots.into_iter()
        .filter(|&(i, j)| crate::dot_address(i, j).is_some())
}

#[test]
fn round_div_rounds_half_away_from_zero() {
    let cases = [
        (5, 2, 3),
        (-5, 2, -3),
        (5, -2, -3),
        (-5, -2, 3),
        (7, 3, 2),
        (8, 3, 3),
        (-8, 3, -3),
        (1, 3, 0),
        (1, 2, 1),
        (0, 7, 0),
        (3, 4, 1),
        (-3, 4, -1),
    ];
    for (n, d, q) in cases {
        assert_eq!(round_div(n, d), q, "{n}/{d}");
    }
}

#[test]
fn default_mapping_is_the_identity() {
    let k = Kernel::new();
    for v in [0, 1, 57, 285, 399] {
        assert_eq!(k.mapx(v), Ok(v));
        assert_eq!(k.mapy(v), Ok(v));
    }
}

#[test]
fn window_to_viewport_mapping() {
    let mut k = Kernel::new();
    k.window(0, 0, 100, 10).unwrap();
    k.viewpt(50, 20, 250, 220).unwrap();
    assert_eq!(k.mapx(0), Ok(50));
    assert_eq!(k.mapx(100), Ok(250));
    assert_eq!(k.mapx(50), Ok(150));
    assert_eq!(k.mapx(1), Ok(52));
    assert_eq!(k.mapx(-1), Ok(48));
    assert_eq!(k.mapy(5), Ok(120));
    k.window(100, 10, 0, 0).unwrap();
    assert_eq!(k.mapx(100), Ok(50));
    assert_eq!(k.mapx(0), Ok(250));
    assert_eq!(k.mapy(10), Ok(20));
}

#[test]
fn mapping_ties_round_away_from_zero() {
    let mut k = Kernel::new();
    k.window(0, 0, 4, 4).unwrap();
    k.viewpt(0, 0, 2, -2).unwrap();
    assert_eq!(k.mapx(1), Ok(1));
    assert_eq!(k.mapx(3), Ok(2));
    assert_eq!(k.mapx(-1), Ok(-1));
    assert_eq!(k.mapy(1), Ok(-1));
    assert_eq!(k.mapy(3), Ok(-2));
}

#[test]
fn far_points_saturate() {
    let mut k = Kernel::new();
    k.window(0, 0, 1, 1).unwrap();
    k.viewpt(0, 0, 399, 285).unwrap();
    assert_eq!(k.mapx(WORLD_MAX), Ok(COORD_MAX));
    assert_eq!(k.mapx(WORLD_MIN), Ok(COORD_MIN));
    assert_eq!(k.mapy(20), Ok(5700));
}

#[test]
fn bad_windows_and_viewports_are_rejected_and_change_nothing() {
    let mut k = Kernel::new();
    assert_eq!(
        k.window(3, 0, 3, 10),
        Err(GkError::ZeroExtent {
            routine: "WINDOW",
            what: "X1-X0"
        })
    );
    assert!(matches!(
        k.window(0, 7, 10, 7),
        Err(GkError::ZeroExtent { what: "Y1-Y0", .. })
    ));
    assert!(matches!(
        k.window(0, 0, 16384, 10),
        Err(GkError::OutOfRange {
            routine: "WINDOW",
            arg: "X1",
            ..
        })
    ));
    assert!(matches!(
        k.viewpt(0, -8193, 10, 10),
        Err(GkError::OutOfRange {
            routine: "VIEWPT",
            arg: "J0",
            ..
        })
    ));
    assert!(k.mapx(-16385).is_err());
    assert_eq!(k.mapx(399), Ok(399));
    assert_eq!(k.mapy(285), Ok(285));
}

#[test]
fn wline_and_graph_draw_the_mapped_figures() {
    let mut k = Kernel::new();
    k.window(-100, -100, 100, 100).unwrap();
    k.viewpt(0, 0, 399, 285).unwrap();
    k.wline(-100, -100, 100, 50).unwrap();
    let (i0, j0, i1, j1) = (
        k.mapx(-100).unwrap(),
        k.mapy(-100).unwrap(),
        k.mapx(100).unwrap(),
        k.mapy(50).unwrap(),
    );
    let mut r = Kernel::new();
    r.line(i0, j0, i1, j1).unwrap();
    assert_eq!(k.frame(), r.frame());

    let xs = [-90, -30, 0, 40, 90];
    let ys = [10, -70, 80, 80, -5];
    k.clear();
    k.setmod(2).unwrap();
    k.graph(5, &xs, &ys).unwrap();
    let mi: Vec<_> = xs.iter().map(|&x| k.mapx(x).unwrap()).collect();
    let mj: Vec<_> = ys.iter().map(|&y| k.mapy(y).unwrap()).collect();
    let mut r = Kernel::new();
    r.setmod(2).unwrap();
    r.pline(5, &mi, &mj).unwrap();
    assert_eq!(k.frame(), r.frame());
    assert!(k.graph(6, &xs, &ys).is_err());
    assert!(matches!(
        k.graph(1, &[20000], &[0]),
        Err(GkError::OutOfRange {
            routine: "GRAPH",
            arg: "X",
            value: 20000,
            ..
        })
    ));
    k.clear();
    k.window(0, 0, 10000, 100).unwrap();
    k.viewpt(0, 0, 100, 100).unwrap();
    k.graph(2, &[10000, 16383], &[50, 50]).unwrap();
    assert_eq!(lit(&k), (100..=164).map(|i| (i, 50)).collect());
    assert!(k.wline(0, 0, 0, -20000).is_err());
}

#[test]
fn tick_values() {
    let t = |o, s, lo, hi| ticks(o, s, lo, hi).collect::<Vec<_>>();
    assert_eq!(t(0, 5, -10, 10), vec![-10, -5, 0, 5, 10]);
    assert_eq!(t(3, 5, -10, 10), vec![-7, -2, 3, 8]);
    assert_eq!(t(100, 7, 0, 20), vec![2, 9, 16]);
    assert_eq!(t(-50, 7, 0, 20), vec![6, 13, 20]);
    assert_eq!(t(0, 0, -10, 10), Vec::<i16>::new());
    assert_eq!(t(0, -3, -10, 10), Vec::<i16>::new());
    assert_eq!(
        t(WORLD_MIN, i16::MAX, WORLD_MIN, WORLD_MAX),
        vec![WORLD_MIN, WORLD_MAX]
    );
}

#[test]
fn axes_without_ticks_are_two_lines() {
    let mut k = Kernel::new();
    k.axes(0, 0, 0, 0).unwrap();
    let mut want: BTreeSet<_> = (0..WIDTH).map(|i| (i, 0)).collect();
    want.extend((0..HEIGHT).map(|j| (0, j)));
    assert_eq!(lit(&k), want);
}

#[test]
fn axes_ticks_and_labels_sit_where_the_rule_says() {
    let mut k = Kernel::new();
    k.window(-10, -10, 10, 10).unwrap();
    k.viewpt(100, 50, 300, 250).unwrap();
    k.axes(0, 0, 5, 10).unwrap();
    let mut r = Kernel::new();
    r.line(100, 150, 300, 150).unwrap();
    r.line(200, 50, 200, 250).unwrap();
    for (v, i) in [(-10, 100), (-5, 150), (0, 200), (5, 250), (10, 300)] {
        r.line(i, 147, i, 149).unwrap();
        let s = v.to_string();
        r.text(i - 3 * s.len() as i16, 138, s.len() as i16, s.as_bytes())
            .unwrap();
    }
    for (v, j) in [(-10, 50), (0, 150), (10, 250)] {
        r.line(197, j, 199, j).unwrap();
        let s = v.to_string();
        r.text(
            196 - 6 * s.len() as i16,
            j - 4,
            s.len() as i16,
            s.as_bytes(),
        )
        .unwrap();
    }
    assert_eq!(k.frame(), r.frame());
    assert!(k.axes(0, 16384, 1, 1).is_err());
}

fn heights(nx: usize, ny: usize, f: impl Fn(usize, usize) -> i16) -> Vec<i16> {
    (0..ny)
        .flat_map(|iy| (0..nx).map(move |ix| (ix, iy)))
        .map(|(ix, iy)| f(ix, iy))
        .collect()
}

#[test]
fn flat_tilted_grid_hides_nothing() {
    let mut k = Kernel::new();
    let z = heights(3, 2, |_, _| 0);
    k.surf(3, 2, &z, 10, 10, 10, 5, 5, 1, 1).unwrap();
    let mut want = BTreeSet::new();
    for (a, b, c, d) in [
        (10, 10, 30, 10),
        (15, 15, 35, 15),
        (10, 10, 15, 15),
        (20, 10, 25, 15),
        (30, 10, 35, 15),
    ] {
        want.extend(line_dots(a, b, c, d).unwrap());
    }
    assert_eq!(lit(&k), want);
}

#[test]
fn a_high_front_row_hides_a_lower_back_row() {
    let mut k = Kernel::new();
    let z = heights(3, 3, |_, iy| [0, 100, 50][iy]);
    k.surf(3, 3, &z, 100, 10, 20, 0, 5, 1, 1).unwrap();
    // Row 0 at j = 10, row 1 at 115, row 2 at 70: row 2 and its links lie inside the horizon.
    let mut want = BTreeSet::new();
    want.extend(line_dots(100, 10, 140, 10).unwrap());
    want.extend(line_dots(100, 115, 140, 115).unwrap());
    for i in [100, 120, 140] {
        want.extend(line_dots(i, 10, i, 115).unwrap());
    }
    assert_eq!(lit(&k), want);
}

#[test]
fn surf_scales_heights_with_rounding_and_clips() {
    let mut k = Kernel::new();
    // h = round(3 * 1 / 2) = 2 and round(-3 / 2) = -2: both rows flat, 4 rows apart.
    let z = [3, 3, -3, -3];
    k.surf(2, 2, &z, 390, 100, 20, 0, 0, 1, 2).unwrap();
    let mut want = BTreeSet::new();
    want.extend(on_screen(line_dots(390, 102, 410, 102).unwrap()));
    want.extend(on_screen(line_dots(390, 98, 410, 98).unwrap()));
    want.extend(on_screen(line_dots(390, 98, 390, 102).unwrap()));
    assert_eq!(lit(&k), want);
}

#[test]
fn surf_argument_errors() {
    let mut k = Kernel::new();
    assert_eq!(
        k.surf(2, 2, &[0; 4], 0, 0, 1, 1, 1, 1, 0),
        Err(GkError::ZeroExtent {
            routine: "SURF",
            what: "ZD"
        })
    );
    assert_eq!(
        k.surf(3, 2, &[0; 5], 0, 0, 1, 1, 1, 1, 1),
        Err(GkError::ArrayTooShort {
            routine: "SURF",
            array: "Z",
            count: 6,
            len: 5
        })
    );
    k.surf(0, 5, &[], 0, 0, 1, 1, 1, 1, 1).unwrap();
    k.surf(1, 1, &[7], 0, 0, 1, 1, 1, 1, 1).unwrap();
    assert_eq!(k.frame(), &Frame::new());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]

    #[test]
    fn mapping_hits_the_viewport_corners(x0 in WORLD_MIN..=WORLD_MAX, x1 in WORLD_MIN..=WORLD_MAX,
                                         i0 in COORD_MIN..=COORD_MAX, i1 in COORD_MIN..=COORD_MAX,
                                         v in WORLD_MIN..=WORLD_MAX) {
        prop_assume!(x0 != x1);
        let mut k = Kernel::new();
        k.window(x0, 0, x1, 1).unwrap();
        k.viewpt(i0, 0, i1, 1).unwrap();
        prop_assert_eq!(k.mapx(x0), Ok(i0));
        prop_assert_eq!(k.mapx(x1), Ok(i1));
        let exact = (v as f64 - x0 as f64) * (i1 as f64 - i0 as f64) / (x1 as f64 - x0 as f64)
            + i0 as f64;
        let got = k.mapx(v).unwrap() as f64;
        if (COORD_MIN as f64..=COORD_MAX as f64).contains(&exact) {
            prop_assert!((got - exact).abs() <= 0.5, "{} vs {}", got, exact);
        } else {
            prop_assert_eq!(got, exact.clamp(COORD_MIN as f64, COORD_MAX as f64).round());
        }
    }

    #[test]
    fn surf_never_plots_a_dot_twice(nx in 1usize..7, ny in 1usize..7,
                                    zs in prop::collection::vec(-300i16..300, 36),
                                    i0 in -50i16..450, j0 in -50i16..300,
                                    di in -60i16..60, si in -30i16..30, dj in -30i16..30,
                                    zm in -5i16..5, zd in 1i16..8, seed in any::<u64>()) {
        let z = &zs[..nx * ny];
        let args = (nx as i16, ny as i16, i0, j0, di, si, dj, zm, zd);
        let run = |mode: Mode, frame: Frame| {
            let mut k = Kernel::with_frame(frame);
            k.setmod(mode.code()).unwrap();
            k.surf(args.0, args.1, z, args.2, args.3, args.4, args.5, args.6, args.7, args.8)
                .unwrap();
            k
        };
        let set = run(Mode::Set, Frame::new());
        let xor = run(Mode::Xor, Frame::new());
        prop_assert_eq!(set.frame(), xor.frame());
        let start = Frame::from_bytes(&[(seed as u8) | 1; crate::VRAM_SIZE]).unwrap();
        let once = run(Mode::Xor, start.clone());
        let twice = run(Mode::Xor, once.into_frame());
        prop_assert_eq!(twice.frame(), &start);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    #[test]
    fn smog_routines_take_any_arguments_without_panic(
        a in any::<i16>(), b in any::<i16>(), c in any::<i16>(), d in any::<i16>(),
        e in any::<i16>(), f in any::<i16>(), zs in prop::collection::vec(any::<i16>(), 9),
        nx in -1i16..4, ny in -1i16..4,
    ) {
        let mut k = Kernel::new();
        let _ = k.window(a, b, c, d);
        let _ = k.viewpt(c, d, e, f);
        let _ = k.mapx(e);
        let _ = k.mapy(f);
        let _ = k.wline(a, b, c, d);
        let _ = k.graph(3, &[a, c, e], &[b, d, f]);
        let _ = k.axes(a, b, e.max(100), f.max(100));
        let _ = k.surf(nx, ny, &zs, a, b, c, d, e, f, a);
        let _ = k.surf(3, 3, &zs, 200, 100, c, d, e, f, b);
    }

    #[test]
    fn graph_is_pline_of_the_mapped_points(
        w in (WORLD_MIN..0, 1..=WORLD_MAX, WORLD_MIN..0, 1..=WORLD_MAX),
        v in (-100i16..200, 200i16..500, -100i16..150, 150i16..400),
        pts in prop::collection::vec((WORLD_MIN..=WORLD_MAX, WORLD_MIN..=WORLD_MAX), 1..10),
        mode in 0i16..3,
    ) {
        let mut k = Kernel::new();
        k.setmod(mode).unwrap();
        k.window(w.0, w.2, w.1, w.3).unwrap();
        k.viewpt(v.0, v.2, v.1, v.3).unwrap();
        let xs: Vec<_> = pts.iter().map(|p| p.0).collect();
        let ys: Vec<_> = pts.iter().map(|p| p.1).collect();
        let mut r = k.clone();
        k.graph(xs.len() as i16, &xs, &ys).unwrap();
        let mi: Vec<_> = xs.iter().map(|&x| r.mapx(x).unwrap()).collect();
        let mj: Vec<_> = ys.iter().map(|&y| r.mapy(y).unwrap()).collect();
        r.pline(mi.len() as i16, &mi, &mj).unwrap();
        prop_assert_eq!(k.frame(), r.frame());
    }
}
