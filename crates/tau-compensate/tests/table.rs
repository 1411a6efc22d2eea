//! Volumetric tables: trilinear interpolation against closed forms, the measured error
//! against the closed-form trilinear error of a quadratic field, and the chosen spacing
//! against the map at random points.

use crate::common::SplitMix;
use tau_compensate::{Grid, Probes, SpacingOptions, Table, TableError, choose_spacing};

const MIN: [f64; 3] = [0.2, -0.5, 0.3];
const MAX: [f64; 3] = [1.4, 0.6, 1.3];

/// `command = p + d(p)` for a correction field `d`.
fn with(d: impl Fn([f64; 3]) -> [f64; 3]) -> impl FnMut([f64; 3]) -> Result<[f64; 3], String> {
    move |p| {
        let e = d(p);
        Ok([p[0] + e[0], p[1] + e[1], p[2] + e[2]])
    }
}

fn random_point(r: &mut SplitMix, min: [f64; 3], max: [f64; 3]) -> [f64; 3] {
    [
        r.uniform(min[0], max[0]),
        r.uniform(min[1], max[1]),
        r.uniform(min[2], max[2]),
    ]
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// An affine field `A p + b`, millimetre-sized over the box.
fn affine(p: [f64; 3]) -> [f64; 3] {
    let a = [
        [1.2e-3, -0.4e-3, 0.7e-3],
        [0.3e-3, 0.9e-3, -1.1e-3],
        [-0.8e-3, 0.2e-3, 0.5e-3],
    ];
    let b = [0.4e-3, -0.25e-3, 0.1e-3];
    let mut d = b;
    for i in 0..3 {
        for j in 0..3 {
            d[i] += a[i][j] * p[j];
        }
    }
    d
}

#[test]
fn an_affine_field_is_interpolated_exactly() {
    let grid = Grid::covering(MIN, MAX, 0.15).unwrap();
    let table = Table::build(grid, "machine", "none", with(affine)).unwrap();
    let mut r = SplitMix(7);
    for _ in 0..10_000 {
        let p = random_point(&mut r, MIN, MAX);
        let d = table.correction(p).unwrap();
        let want = affine(p);
        // The corrections are differences `command - node` of numbers near 1 m, exact to
        // about 1e-16 m.
        for a in 0..3 {
            assert!((d[a] - want[a]).abs() < 1e-15, "{p:?}: {d:?} {want:?}");
        }
        let c = table.command(p).unwrap();
        assert!((c[0] - (p[0] + want[0])).abs() < 1e-15);
    }
    // The trilinear terms xy, xz, yz and xyz are reproduced exactly too.
    let trilinear = |p: [f64; 3]| [1e-3 * p[0] * p[1] * p[2], 2e-3 * p[0] * p[2], 0.0];
    let table = Table::build(
        Grid::covering(MIN, MAX, 0.2).unwrap(),
        "machine",
        "none",
        with(trilinear),
    )
    .unwrap();
    for _ in 0..1000 {
        let p = random_point(&mut r, MIN, MAX);
        let (d, want) = (table.correction(p).unwrap(), trilinear(p));
        assert!((d[0] - want[0]).abs() < 1e-15 && (d[1] - want[1]).abs() < 1e-15);
    }
}

#[test]
fn points_outside_the_grid_have_no_correction() {
    let grid = Grid::covering(MIN, MAX, 0.5).unwrap();
    let table = Table::build(grid, "machine", "none", with(affine)).unwrap();
    assert!(table.correction([0.19, 0.0, 0.5]).is_none());
    assert!(table.correction([0.5, 0.0, 1.31]).is_none());
    assert!(table.correction([f64::NAN, 0.0, 0.5]).is_none());
    // The boundary is inside: the far corner's correction is its node's.
    let end = table.grid().end();
    let d = table.correction(end).unwrap();
    assert_eq!(d, *table.corrections().last().unwrap());
}

#[test]
fn covering_grids_have_the_fewest_nodes_within_the_spacing() {
    let g = Grid::covering([0.0; 3], [1.0, 0.3, 0.7], 0.25).unwrap();
    assert_eq!(g.counts(), [5, 3, 4]);
    assert_eq!(g.spacing()[0], 0.25);
    assert_eq!(g.spacing()[1], 0.15);
    assert!((g.spacing()[2] - 0.7 / 3.0).abs() < 1e-16);
    // 0.3 / 0.1 is 2.9999999999999996 in doubles, 0.4 - 0.1 is 0.30000000000000004: neither
    // gains an interval.
    let g = Grid::covering([0.1, 0.0, 0.0], [0.4, 0.3, 0.3], 0.1).unwrap();
    assert_eq!(g.counts(), [4, 4, 4]);
    assert_eq!(g.nodes(), 64);
    assert_eq!(g.cells(), 27);
    assert!(Grid::covering([0.0; 3], [1.0, 0.0, 1.0], 0.1).is_err());
    assert!(Grid::new([0.0; 3], [0.1, 0.0, 0.1], [2, 2, 2]).is_err());
    assert!(Grid::new([0.0; 3], [0.1; 3], [2, 1, 2]).is_err());
}

/// Curvatures of the quadratic field: `d_f = sum_a c[f][a] (p_a - p0_a)^2` plus a bilinear
/// term, which trilinear interpolation reproduces.
const C: [[f64; 3]; 3] = [
    [1.5e-3, 0.8e-3, 0.0],  // d_x: both curvatures positive
    [-0.9e-3, 0.0, 1.2e-3], // d_y: opposite signs
    [0.0, 0.0, 0.0],        // d_z: x y only
];
const P0: [f64; 3] = [0.7, 0.1, 0.6];

fn quadratic(p: [f64; 3]) -> [f64; 3] {
    let q = [p[0] - P0[0], p[1] - P0[1], p[2] - P0[2]];
    let mut d = [0.0; 3];
    for f in 0..3 {
        for a in 0..3 {
            d[f] += C[f][a] * q[a] * q[a];
        }
    }
    d[2] += 0.6e-3 * q[0] * q[1];
    d
}

/// The closed-form error of trilinear interpolation of `quadratic` at a point of the
/// half-spacing lattice whose fractional cell position is 1/2 on the axes in `half` and 0 on
/// the others: `e_f = sum_{a in half} c_fa h_a^2 t (1 - t)` with `t = 1/2`.
fn closed_form_error(h: [f64; 3], half: [bool; 3]) -> [f64; 3] {
    let mut e = [0.0; 3];
    for f in 0..3 {
        for a in 0..3 {
            if half[a] {
                e[f] += C[f][a] * h[a] * h[a] / 4.0;
            }
        }
    }
    e
}

#[test]
fn a_quadratic_fields_measured_error_is_the_closed_form() {
    let grid = Grid::covering(MIN, MAX, 0.1).unwrap();
    let (h, n) = (grid.spacing(), grid.counts());
    let table = Table::build(grid, "machine", "none", with(quadratic)).unwrap();

    // Cell centres: every cell has the same error.
    let centres = table
        .interpolation_error(Probes::CellCentres, with(quadratic))
        .unwrap();
    let e = norm(closed_form_error(h, [true; 3])) * 1e6;
    assert_eq!(centres.points, (n[0] - 1) * (n[1] - 1) * (n[2] - 1));
    assert!((centres.max_um - e).abs() < 1e-6 * e, "{centres:?} {e}");
    assert!((centres.rms_um - e).abs() < 1e-6 * e, "{centres:?} {e}");

    // The half lattice: 7 kinds of point, each with its count and its error.
    let (mut count, mut sum2, mut max) = (0usize, 0.0, 0.0f64);
    for kind in 1..8 {
        let half = [kind & 1 != 0, kind & 2 != 0, kind & 4 != 0];
        let points: usize = (0..3)
            .map(|a| if half[a] { n[a] - 1 } else { n[a] })
            .product();
        let e = norm(closed_form_error(h, half)) * 1e6;
        count += points;
        sum2 += points as f64 * e * e;
        max = max.max(e);
    }
    let rms = (sum2 / count as f64).sqrt();
    let lattice = table
        .interpolation_error(Probes::HalfLattice, with(quadratic))
        .unwrap();
    assert_eq!(lattice.points, count);
    assert!(
        (lattice.max_um - max).abs() < 1e-6 * max,
        "{lattice:?} {max}"
    );
    assert!(
        (lattice.rms_um - rms).abs() < 1e-6 * rms,
        "{lattice:?} {rms}"
    );
    // d_y's curvatures of opposite sign cancel at the centre: the half lattice sees more.
    assert!(lattice.max_um > centres.max_um);
}

#[test]
fn same_sign_curvature_meets_the_trilinear_error_bound_at_the_cell_centre() {
    // The bound for a C2 field: |e| <= sum_a h_a^2 / 8 max |d2f/dx_a^2|; a quadratic whose
    // curvatures share a sign reaches it at every cell centre.
    let f2 = [3.0e-3, 1.6e-3, 2.2e-3];
    let field = move |p: [f64; 3]| {
        let q = [p[0] - P0[0], p[1] - P0[1], p[2] - P0[2]];
        [
            (f2[0] * q[0] * q[0] + f2[1] * q[1] * q[1] + f2[2] * q[2] * q[2]) / 2.0,
            0.0,
            0.0,
        ]
    };
    let grid = Grid::covering(MIN, MAX, 0.08).unwrap();
    let h = grid.spacing();
    let bound_um = (0..3).map(|a| h[a] * h[a] / 8.0 * f2[a]).sum::<f64>() * 1e6;
    let table = Table::build(grid, "machine", "none", with(field)).unwrap();
    for probes in [Probes::CellCentres, Probes::HalfLattice] {
        let e = table.interpolation_error(probes, with(field)).unwrap();
        assert!(
            (e.max_um - bound_um).abs() < 1e-6 * bound_um,
            "{e:?} {bound_um}"
        );
    }
    // And opposite signs of equal size cancel at the centre, but not on the faces.
    let saddle = |p: [f64; 3]| [1e-3 * (p[0] * p[0] - p[1] * p[1]), 0.0, 0.0];
    let grid = Grid::new([0.0; 3], [0.1; 3], [6, 6, 6]).unwrap();
    let table = Table::build(grid, "machine", "none", with(saddle)).unwrap();
    let centres = table
        .interpolation_error(Probes::CellCentres, with(saddle))
        .unwrap();
    let lattice = table
        .interpolation_error(Probes::HalfLattice, with(saddle))
        .unwrap();
    assert!(centres.max_um < 1e-6, "{centres:?}");
    assert!(
        (lattice.max_um - 1e-3 * 0.01 / 4.0 * 1e6).abs() < 1e-6,
        "{lattice:?}"
    );
}

/// A smooth field with curvature of both signs and higher-order terms, a few millimetres over
/// the box: the kind of correction a geometry error gives.
fn smooth(p: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = p;
    [
        2e-3 * (2.0 * x).sin() * y.cos(),
        1e-3 * (x * x - y * y) / 2.0 + 0.5e-3 * z * z * x,
        1.5e-3 * (1.5 * z).sin() * x - 0.7e-3 * (x * y).cos(),
    ]
}

#[test]
fn the_chosen_spacing_meets_the_bound_at_random_points() {
    let bound_um = 2.0;
    let choice =
        choose_spacing(MIN, MAX, bound_um, &SpacingOptions::default(), with(smooth)).unwrap();
    assert!(choice.error.max_um <= bound_um, "{:?}", choice.error);
    let table = choice.clone().into_table("machine", "test").unwrap();
    let mut r = SplitMix(11);
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        let p = random_point(&mut r, MIN, MAX);
        let d = table.correction(p).unwrap();
        let want = smooth(p);
        worst = worst.max(norm([d[0] - want[0], d[1] - want[1], d[2] - want[2]]) * 1e6);
    }
    assert!(worst <= bound_um, "{worst} um at random points");
    // The search: halving until the bound is met, then bisection; the grid one interval
    // coarser than the one chosen was measured and missed the bound.
    let chosen = choice
        .trials
        .iter()
        .find(|t| t.spacing == choice.grid.spacing())
        .unwrap();
    let coarser = choice
        .trials
        .iter()
        .find(|t| t.intervals + 1 == chosen.intervals)
        .unwrap();
    assert!(coarser.error.max_um > bound_um, "{coarser:?}");
    let first: Vec<usize> = choice.trials.iter().map(|t| t.intervals).take(4).collect();
    assert_eq!(first, [1, 2, 4, 8]);
    eprintln!(
        "choose_spacing: {} intervals, spacing {:?} m, {} nodes, measured max {:.3} um, random max {worst:.3} um, {} trials",
        chosen.intervals,
        choice.grid.spacing(),
        choice.grid.nodes(),
        choice.error.max_um,
        choice.trials.len()
    );
}

#[test]
fn a_bound_no_grid_within_the_limit_meets_is_an_error() {
    let options = SpacingOptions {
        max_nodes: 200,
        ..SpacingOptions::default()
    };
    let e = choose_spacing(MIN, MAX, 0.01, &options, with(smooth)).unwrap_err();
    assert!(
        matches!(e, TableError::BoundNotMet { max_nodes: 200, .. }),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("no grid of at most 200 nodes interpolates within 0.01 um"),
        "{e}"
    );
    let options = SpacingOptions {
        max_nodes: 4,
        ..SpacingOptions::default()
    };
    assert!(matches!(
        choose_spacing(MIN, MAX, 1.0, &options, with(smooth)).unwrap_err(),
        TableError::Invalid(_)
    ));
    assert!(choose_spacing(MIN, MAX, 0.0, &SpacingOptions::default(), with(smooth)).is_err());
}

#[test]
fn a_node_the_map_refuses_is_named() {
    let grid = Grid::new([0.0; 3], [0.5; 3], [3, 3, 3]).unwrap();
    let e = Table::build(grid, "machine", "none", |p: [f64; 3]| {
        if p[0] > 0.9 {
            Err("outside the workspace".to_string())
        } else {
            Ok(p)
        }
    })
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "the command at (1.000000, 0.000000, 0.000000) m cannot be computed: outside the workspace"
    );
    let grid = Grid::new([0.0; 3], [0.5; 3], [2, 2, 2]).unwrap();
    assert!(Table::build(grid.clone(), "two\nlines", "", Ok).is_err());
    assert!(Table::from_corrections(grid, vec![[0.0; 3]; 7], "m", "").is_err());
}
