//! Figures drawn as plain SVG (no plotting backend): the first screen's validation errors per
//! pose, and the workspace map of the predicted TCP error with the poses measured.

use crate::MapData;
use std::fmt::Write;

const BEFORE: &str = "#b2182b";
const AFTER: &str = "#2166ac";
const PREDICTED: &str = "#1b7837";
const FLOOR: &str = "#666666";

/// Viridis at five stops, for the colour scale of the workspace map.
const VIRIDIS: [(f64, [f64; 3]); 5] = [
    (0.0, [68.0, 1.0, 84.0]),
    (0.25, [59.0, 82.0, 139.0]),
    (0.5, [33.0, 145.0, 140.0]),
    (0.75, [94.0, 201.0, 98.0]),
    (1.0, [253.0, 231.0, 37.0]),
];

/// The colour of `t` in [0, 1] on the map's scale (viridis, linear between five stops).
pub fn scale_colour(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = VIRIDIS
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(VIRIDIS.len() - 2);
    let (t0, c0) = VIRIDIS[k];
    let (t1, c1) = VIRIDIS[k + 1];
    let f = (t - t0) / (t1 - t0);
    let c: Vec<u8> = (0..3)
        .map(|i| (c0[i] + (c1[i] - c0[i]) * f).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Decades from `lo` to `hi` (powers of ten), for a log axis.
fn decades(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (a..=b).map(|e| 10f64.powi(e)).collect()
}

fn tick(v: f64) -> String {
    if v >= 1.0 {
        format!("{v:.0}")
    } else {
        format!("{v}")
    }
}

/// Validation TCP errors per pose, nominal and calibrated (micrometres, log axis), with the
/// predicted RMS and the noise floor as lines where given.
pub fn validation_plot(
    before: &[f64],
    after: &[f64],
    predicted_um: Option<f64>,
    floor_um: Option<f64>,
) -> String {
    let (w, h) = (640.0, 350.0);
    // The legend has its own row under the title, so that a wide font cannot run them into
    // each other.
    let (left, right, top, bottom) = (64.0, 16.0, 54.0, 44.0);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w} {h}\" width=\"{w}\" height=\"{h}\" \
font-family=\"sans-serif\" font-size=\"13\" role=\"img\" aria-label=\"Validation TCP error per pose\">\n\
<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    );
    let values: Vec<f64> = before
        .iter()
        .chain(after)
        .chain(predicted_um.iter())
        .chain(floor_um.iter())
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let n = before.len().max(after.len());
    if values.is_empty() || n == 0 {
        let _ = write!(
            out,
            "<text x=\"40\" y=\"160\" font-size=\"18\">Validation TCP error: no validation set</text>\n</svg>"
        );
        return out;
    }
    let lo = 10f64.powf(
        values
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .log10()
            .floor(),
    );
    let hi = 10f64
        .powf(values.iter().copied().fold(0.0, f64::max).log10().ceil())
        .max(lo * 10.0);
    let px = |i: f64| left + (w - left - right) * (i + 0.5) / n as f64;
    let py = |v: f64| {
        let v = v.max(lo);
        top + (h - top - bottom) * (1.0 - (v / lo).log10() / (hi / lo).log10())
    };
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"20\" font-size=\"15\" font-weight=\"bold\">Validation TCP error per pose (µm, log scale)</text>",
        left
    );
    for d in decades(lo, hi) {
        let y = py(d);
        let _ = writeln!(
            out,
            "<line x1=\"{left}\" x2=\"{}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#e4e4e4\"/>\
<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            w - right,
            left - 6.0,
            y + 4.0,
            tick(d)
        );
    }
    let _ = writeln!(
        out,
        "<line x1=\"{left}\" x2=\"{left}\" y1=\"{top}\" y2=\"{}\" stroke=\"#444\"/>\
<line x1=\"{left}\" x2=\"{}\" y1=\"{}\" y2=\"{}\" stroke=\"#444\"/>\
<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">validation pose (1 to {n})</text>",
        h - bottom,
        w - right,
        h - bottom,
        h - bottom,
        (left + w - right) / 2.0,
        h - 12.0
    );
    for (label, value, colour) in [
        ("predicted RMS", predicted_um, PREDICTED),
        ("noise floor", floor_um, FLOOR),
    ] {
        if let Some(v) = value.filter(|v| v.is_finite() && *v > 0.0) {
            let y = py(v);
            let _ = writeln!(
                out,
                "<line class=\"ref\" x1=\"{left}\" x2=\"{}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"{colour}\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"/>",
                w - right
            );
            let _ = writeln!(
                out,
                "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\" fill=\"{colour}\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">{label} {} µm</text>",
                w - right - 4.0,
                if label == "noise floor" {
                    y + 15.0
                } else {
                    y - 5.0
                },
                crate::policy::um(v)
            );
        }
    }
    for (values, colour, class) in [(before, BEFORE, "before"), (after, AFTER, "after")] {
        for (i, &v) in values.iter().enumerate() {
            if v.is_finite() && v > 0.0 {
                let _ = writeln!(
                    out,
                    "<circle class=\"{class}\" cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"{colour}\"/>",
                    px(i as f64),
                    py(v)
                );
            }
        }
    }
    // Legend.
    let lx = left + 8.0;
    let _ = writeln!(
        out,
        "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{BEFORE}\"/><text x=\"{}\" y=\"{}\">nominal geometry</text>\
<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{AFTER}\"/><text x=\"{}\" y=\"{}\">calibrated</text>",
        lx,
        36,
        lx + 8.0,
        40,
        lx + 160.0,
        36,
        lx + 168.0,
        40
    );
    out.push_str("</svg>");
    out
}

/// The range of the map's values (micrometres): lowest and highest reached value.
pub fn map_range(map: &MapData) -> Option<(f64, f64)> {
    let vals: Vec<f64> = map
        .std_um
        .iter()
        .flatten()
        .flatten()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    if vals.is_empty() {
        return None;
    }
    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some((lo, if hi > lo { hi } else { lo + 1.0 }))
}

/// The index of the slice nearest `z`.
fn nearest(zs: &[f64], z: f64) -> usize {
    (0..zs.len())
        .min_by(|&a, &b| (zs[a] - z).abs().total_cmp(&(zs[b] - z).abs()))
        .unwrap_or(0)
}

/// The workspace map: one panel per slice (z), cells coloured by the predicted TCP error on
/// a linear scale with its legend in micrometres, grey where not reached; calibration poses
/// (circles) and validation poses (crosses) drawn on the slice nearest their height.
pub fn workspace_map(map: &MapData) -> String {
    let slices = map.z_m.len().max(1);
    let (nx, ny) = (map.x_m.len(), map.y_m.len());
    let panel_w = 380.0;
    let (x0, x1) = (
        map.x_m.first().copied().unwrap_or(0.0),
        map.x_m.last().copied().unwrap_or(1.0),
    );
    let (y0, y1) = (
        map.y_m.first().copied().unwrap_or(0.0),
        map.y_m.last().copied().unwrap_or(1.0),
    );
    let cell = panel_w / nx.max(1) as f64;
    let panel_h = cell * ny.max(1) as f64;
    let (left, top, gap) = (54.0, 40.0, 34.0);
    let legend_h = 80.0;
    let w = left + slices as f64 * (panel_w + gap);
    let h = top + panel_h + 40.0 + legend_h;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w:.0} {h:.0}\" width=\"{w:.0}\" height=\"{h:.0}\" \
font-family=\"sans-serif\" font-size=\"13\" role=\"img\" aria-label=\"Predicted TCP error over the workspace\">\n\
<rect width=\"{w:.0}\" height=\"{h:.0}\" fill=\"white\"/>\n"
    );
    let Some((lo, hi)) = map_range(map) else {
        out.push_str("<text x=\"40\" y=\"60\" font-size=\"18\">Workspace map: no point reached</text>\n</svg>");
        return out;
    };
    let t = |v: f64| (v - lo) / (hi - lo);
    let sx = |x: f64| {
        if x1 > x0 {
            (x - x0) / (x1 - x0) * (panel_w - cell) + cell / 2.0
        } else {
            panel_w / 2.0
        }
    };
    let sy = |y: f64| {
        if y1 > y0 {
            panel_h - ((y - y0) / (y1 - y0) * (panel_h - cell) + cell / 2.0)
        } else {
            panel_h / 2.0
        }
    };
    // A pose outside the map's box in x or y (by more than half a cell) is not drawn; the
    // legend counts them.
    let inside = |p: &[f64; 3]| {
        let (hx, hy) = (
            (x1 - x0) / (2.0 * nx.max(2) as f64 - 2.0),
            (y1 - y0) / (2.0 * ny.max(2) as f64 - 2.0),
        );
        p[0] >= x0 - hx && p[0] <= x1 + hx && p[1] >= y0 - hy && p[1] <= y1 + hy
    };
    let outside = |ps: &[[f64; 3]]| ps.iter().filter(|p| !inside(p)).count();
    let counted = |n: usize, out: usize| {
        if out > 0 {
            format!("{n}; {out} outside the map")
        } else {
            n.to_string()
        }
    };
    for (s, slice) in map.std_um.iter().enumerate() {
        let ox = left + s as f64 * (panel_w + gap);
        let _ = writeln!(
            out,
            "<g class=\"slice\" transform=\"translate({ox:.1},{top})\">\n\
<text x=\"0\" y=\"-10\" font-weight=\"bold\">z = {:.3} m</text>",
            map.z_m.get(s).copied().unwrap_or(0.0)
        );
        for (r, row) in slice.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                let fill = match v {
                    Some(v) => scale_colour(t(*v)),
                    None => "#e8e8e8".to_string(),
                };
                let title = match v {
                    Some(v) => format!("{} µm", crate::policy::um(*v)),
                    None => "not reached".to_string(),
                };
                let _ = writeln!(
                    out,
                    "<rect class=\"cell\" x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{fill}\"><title>x {:.3} m, y {:.3} m: {title}</title></rect>",
                    c as f64 * cell,
                    panel_h - (r + 1) as f64 * cell,
                    cell + 0.3,
                    cell + 0.3,
                    map.x_m[c],
                    map.y_m[r]
                );
            }
        }
        let _ = writeln!(
            out,
            "<rect width=\"{panel_w:.1}\" height=\"{panel_h:.1}\" fill=\"none\" stroke=\"#444\"/>"
        );
        for p in &map.calibration_m {
            if nearest(&map.z_m, p[2]) == s && inside(p) {
                let _ = writeln!(
                    out,
                    "<circle class=\"calibration\" cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"none\" stroke=\"white\" stroke-width=\"2.5\"/>\
<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"none\" stroke=\"black\" stroke-width=\"1.2\"/>",
                    sx(p[0]),
                    sy(p[1]),
                    sx(p[0]),
                    sy(p[1])
                );
            }
        }
        for p in &map.validation_m {
            if nearest(&map.z_m, p[2]) == s && inside(p) {
                let (x, y) = (sx(p[0]), sy(p[1]));
                let _ = writeln!(
                    out,
                    "<path class=\"validation\" d=\"M{:.1} {:.1}L{:.1} {:.1}M{:.1} {:.1}L{:.1} {:.1}\" stroke=\"#d6004d\" stroke-width=\"2\"/>",
                    x - 4.0,
                    y - 4.0,
                    x + 4.0,
                    y + 4.0,
                    x - 4.0,
                    y + 4.0,
                    x + 4.0,
                    y - 4.0
                );
            }
        }
        // Axes: x below, y on the first panel.
        let _ = writeln!(
            out,
            "<text x=\"0\" y=\"{:.1}\">{x0:.2}</text><text x=\"{panel_w:.1}\" y=\"{:.1}\" text-anchor=\"end\">{x1:.2}</text>\
<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">x (m)</text>",
            panel_h + 16.0,
            panel_h + 16.0,
            panel_w / 2.0,
            panel_h + 16.0
        );
        if s == 0 {
            let _ = writeln!(
                out,
                "<text x=\"-6\" y=\"{:.1}\" text-anchor=\"end\">{y0:.2}</text><text x=\"-6\" y=\"12\" text-anchor=\"end\">{y1:.2}</text>\
<text x=\"-6\" y=\"{:.1}\" text-anchor=\"end\">y (m)</text>",
                panel_h,
                panel_h / 2.0 + 4.0
            );
        }
        out.push_str("</g>\n");
    }
    // Legend: the colour bar with ticks, and the markers.
    let ly = top + panel_h + 36.0;
    let bar_w = 360.0;
    for k in 0..60 {
        let f = k as f64 / 59.0;
        let _ = writeln!(
            out,
            "<rect x=\"{:.1}\" y=\"{ly:.1}\" width=\"{:.1}\" height=\"14\" fill=\"{}\"/>",
            left + bar_w * k as f64 / 60.0,
            bar_w / 60.0 + 0.3,
            scale_colour(f)
        );
    }
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        let _ = writeln!(
            out,
            "<text class=\"legend\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{:.1}</text>",
            left + bar_w * f,
            ly + 30.0,
            lo + (hi - lo) * f
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\">predicted TCP error (µm, RMS of the 3-D error)</text>",
        left + bar_w + 14.0,
        ly + 12.0
    );
    let (mx, my) = (left, ly + 28.0);
    let _ = writeln!(
        out,
        "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"none\" stroke=\"black\" stroke-width=\"1.2\"/><text x=\"{:.1}\" y=\"{:.1}\">calibration pose ({})</text>\
<path d=\"M{:.1} {:.1}l8 8m0 -8l-8 8\" stroke=\"#d6004d\" stroke-width=\"2\"/><text x=\"{:.1}\" y=\"{:.1}\">validation pose ({}), on the nearest slice</text>\
<rect x=\"{:.1}\" y=\"{:.1}\" width=\"10\" height=\"10\" fill=\"#e8e8e8\" stroke=\"#999\"/><text x=\"{:.1}\" y=\"{:.1}\">not reached</text>",
        mx + 4.0,
        my + 26.0,
        mx + 10.0,
        my + 30.0,
        counted(map.calibration_m.len(), outside(&map.calibration_m)),
        mx + 180.0,
        my + 22.0,
        mx + 194.0,
        my + 30.0,
        counted(map.validation_m.len(), outside(&map.validation_m)),
        mx + 500.0,
        my + 21.0,
        mx + 514.0,
        my + 30.0
    );
    out.push_str("</svg>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_from_viridis_purple_to_yellow() {
        assert_eq!(scale_colour(0.0), "#440154");
        assert_eq!(scale_colour(1.0), "#fde725");
        assert_eq!(scale_colour(0.5), "#21918c");
        // Halfway between the stops at 0 and 0.25: (68+59)/2 = 63.5 -> 64 = 0x40.
        assert!(scale_colour(0.125).starts_with("#40"));
        assert_eq!(scale_colour(7.0), scale_colour(1.0));
    }

    fn map() -> MapData {
        MapData {
            x_m: vec![1.0, 2.0],
            y_m: vec![0.0, 1.0],
            z_m: vec![0.9, 1.4],
            std_um: vec![
                vec![vec![Some(2.0), Some(4.0)], vec![None, Some(6.0)]],
                vec![vec![Some(3.0), Some(5.0)], vec![Some(6.0), None]],
            ],
            calibration_m: vec![[1.0, 0.0, 0.95], [2.0, 1.0, 1.3], [1.5, 0.5, 1.4]],
            validation_m: vec![[1.2, 0.2, 1.0]],
        }
    }

    #[test]
    fn the_map_draws_every_cell_and_each_pose_once_on_its_nearest_slice() {
        let svg = workspace_map(&map());
        assert_eq!(svg.matches("class=\"cell\"").count(), 8);
        // The lowest (2 um) is the scale's bottom, the highest (6 um) its top.
        assert_eq!(map_range(&map()), Some((2.0, 6.0)));
        assert!(svg.contains(&format!(
            "fill=\"{}\"><title>x 1.000 m, y 0.000 m: 2.00 µm",
            scale_colour(0.0)
        )));
        assert!(svg.contains(&format!(
            "fill=\"{}\"><title>x 2.000 m, y 1.000 m: 6.00 µm",
            scale_colour(1.0)
        )));
        assert_eq!(svg.matches("not reached</title>").count(), 2);
        assert_eq!(svg.matches("class=\"calibration\"").count(), 3);
        assert_eq!(svg.matches("class=\"validation\"").count(), 1);
        // Pose 1 (z 0.95) on the first slice, poses 2 and 3 (z 1.3, 1.4) on the second.
        let second = svg.split("z = 1.400 m").nth(1).unwrap();
        assert_eq!(second.matches("class=\"calibration\"").count(), 2);
        assert!(svg.contains(">2.0</text>") && svg.contains(">6.0</text>"));
        assert!(svg.contains("calibration pose (3)") && svg.contains("validation pose (1)"));
    }

    /// A pose far outside the box (a tracker-frame coordinate, say) is not drawn off the
    /// panel; the legend counts it. Half a cell beyond the edge still is drawn.
    #[test]
    fn poses_outside_the_map_are_counted_not_drawn() {
        let mut m = map();
        m.calibration_m.push([-1.4, 3.0, 1.0]);
        m.calibration_m.push([2.4, 1.0, 1.0]);
        m.validation_m.push([0.6, 0.5, 1.0]);
        let svg = workspace_map(&m);
        assert_eq!(svg.matches("class=\"calibration\"").count(), 4);
        assert_eq!(svg.matches("class=\"validation\"").count(), 2);
        assert!(
            svg.contains("calibration pose (5; 1 outside the map)"),
            "{svg}"
        );
        assert!(svg.contains("validation pose (2), on"), "{svg}");
    }

    #[test]
    fn the_validation_plot_has_one_dot_per_value_and_the_reference_lines() {
        let svg = validation_plot(
            &[100.0, 200.0, 300.0],
            &[1.0, 2.0, 3.0],
            Some(2.2),
            Some(1.7),
        );
        assert_eq!(svg.matches("class=\"before\"").count(), 3);
        assert_eq!(svg.matches("class=\"after\"").count(), 3);
        assert_eq!(svg.matches("class=\"ref\"").count(), 2);
        assert!(svg.contains("predicted RMS 2.2") && svg.contains("noise floor 1.7"));
        let none = validation_plot(&[], &[], None, None);
        assert!(none.contains("no validation set"));
    }
}
