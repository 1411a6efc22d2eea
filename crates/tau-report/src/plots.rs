//! The figures of a report, each drawn as an SVG string.

use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;

const SIZE: (u32, u32) = (720, 420);
const BEFORE: RGBColor = RGBColor(178, 24, 43);
const AFTER: RGBColor = RGBColor(33, 102, 172);

fn err<E: std::fmt::Display>(plot: &str) -> impl Fn(E) -> ReportError + '_ {
    move |e| ReportError::Plot {
        plot: plot.to_string(),
        message: e.to_string(),
    }
}

/// Draws into an SVG string with the closure, which gets the drawing area.
fn svg<F>(plot: &str, draw: F) -> Result<String, ReportError>
where
    F: FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), ReportError>,
{
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err(plot))?;
        draw(&root)?;
        root.present().map_err(err(plot))?;
    }
    Ok(out)
}

/// A figure with a caption and a "no data" note, for empty inputs.
fn no_data(plot: &str, caption: &str) -> Result<String, ReportError> {
    svg(plot, |root| {
        root.draw(&Text::new(
            format!("{caption}: no data"),
            (40, 200),
            ("sans-serif", 20).into_font(),
        ))
        .map_err(err(plot))
    })
}

/// The range of positive values for a log axis, widened to whole decades.
fn log_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if hi <= 0.0 {
        return None;
    }
    let lo = 10f64.powf(lo.log10().floor());
    let hi = 10f64.powf(hi.log10().ceil()).max(lo * 10.0);
    Some((lo, hi))
}

/// Solver convergence: the value evaluated and the best so far against the evaluation
/// number, log-log. Non-positive values are drawn at the bottom of the axis.
pub fn convergence(trace: &[f64], caption: &str) -> Result<String, ReportError> {
    let plot = "convergence";
    let Some((lo, hi)) = log_range(trace.iter().copied()) else {
        return no_data(plot, caption);
    };
    let mut best = f64::INFINITY;
    let best_so_far: Vec<(f64, f64)> = trace
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            best = best.min(v);
            ((i + 1) as f64, best.max(lo))
        })
        .collect();
    let n = trace.len().max(2) as f64;
    svg(plot, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((1f64..n).log_scale(), (lo..hi).log_scale())
            .map_err(err(plot))?;
        chart
            .configure_mesh()
            .x_desc("evaluation")
            .y_desc("objective")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err(plot))?;
        chart
            .draw_series(trace.iter().enumerate().map(|(i, &v)| {
                Circle::new(((i + 1) as f64, v.max(lo)), 1, BEFORE.mix(0.5).filled())
            }))
            .map_err(err(plot))?
            .label("evaluated")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, BEFORE.filled()));
        chart
            .draw_series(LineSeries::new(best_so_far, AFTER.stroke_width(2)))
            .map_err(err(plot))?
            .label("best so far")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], AFTER.stroke_width(2)));
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .draw()
            .map_err(err(plot))
    })
}

/// Singular values on a log scale, largest first, with the condition number in the caption.
pub fn singular_values(values: &[f64], condition: f64) -> Result<String, ReportError> {
    let plot = "singular values";
    let caption = format!("Singular values (condition number {condition:.3e})");
    let Some((lo, hi)) = log_range(values.iter().copied()) else {
        return no_data(plot, &caption);
    };
    let n = values.len();
    svg(plot, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&caption, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.5f64..(n as f64 + 0.5), (lo..hi).log_scale())
            .map_err(err(plot))?;
        chart
            .configure_mesh()
            .x_desc("index")
            .y_desc("singular value")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err(plot))?;
        let pts: Vec<(f64, f64)> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| ((i + 1) as f64, v.max(lo)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), AFTER.stroke_width(1)))
            .map_err(err(plot))?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, AFTER.filled())))
            .map_err(err(plot))?;
        Ok(())
    })
}

/// Per-pose values before and after as grouped bars (micrometres) on a log scale, so that a
/// calibration that shrinks the residuals a thousandfold still shows both.
pub fn before_after_bars(
    before: &[f64],
    after: &[f64],
    caption: &str,
    y_desc: &str,
) -> Result<String, ReportError> {
    let plot = "bars";
    let n = before.len().max(after.len());
    let Some((lo, hi)) = log_range(before.iter().chain(after).copied()) else {
        return no_data(plot, caption);
    };
    if n == 0 {
        return no_data(plot, caption);
    }
    svg(plot, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..n as f64, (lo..hi).log_scale())
            .map_err(err(plot))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("pose")
            .y_desc(y_desc)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err(plot))?;
        for (values, color, offset, label) in [
            (before, BEFORE, 0.05, "before"),
            (after, AFTER, 0.5, "after"),
        ] {
            chart
                .draw_series(
                    values
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| **v > lo)
                        .map(|(i, &v)| {
                            let x0 = i as f64 + offset;
                            Rectangle::new([(x0, lo), (x0 + 0.45, v)], color.filled())
                        }),
                )
                .map_err(err(plot))?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 10, y + 5)], color.filled())
                });
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .draw()
            .map_err(err(plot))
    })
}

/// Counts of `values` in `bins` bins of equal width in `log10` over `[lo, hi]` (values below
/// `lo` count in the first bin, above `hi` in the last; non-positive and non-finite values are
/// left out).
pub fn log_bin_counts(values: &[f64], bins: usize, lo: f64, hi: f64) -> Vec<usize> {
    let mut counts = vec![0usize; bins];
    if bins == 0 || lo <= 0.0 || hi <= lo {
        return counts;
    }
    let span = (hi / lo).log10();
    for &v in values.iter().filter(|v| v.is_finite() && **v > 0.0) {
        let k = ((v / lo).log10() / span * bins as f64).floor().max(0.0) as usize;
        counts[k.min(bins - 1)] += 1;
    }
    counts
}

/// Histograms of two sets of values (micrometres), before and after, on shared bins of equal
/// width on a log axis, so that errors a thousand times apart both show.
pub fn histogram(before: &[f64], after: &[f64], caption: &str) -> Result<String, ReportError> {
    let plot = "histogram";
    let Some((lo, hi)) = log_range(before.iter().chain(after).copied()) else {
        return no_data(plot, caption);
    };
    let bins = 40;
    let cb = log_bin_counts(before, bins, lo, hi);
    let ca = log_bin_counts(after, bins, lo, hi);
    let ymax = cb.iter().chain(&ca).copied().max().unwrap_or(1).max(1);
    let edge = |k: usize| lo * (hi / lo).powf(k as f64 / bins as f64);
    svg(plot, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d((lo..hi).log_scale(), 0f64..(ymax as f64 * 1.1))
            .map_err(err(plot))?;
        chart
            .configure_mesh()
            .x_desc("TCP error (µm)")
            .y_desc("poses")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(err(plot))?;
        for (counts, color, label) in [(&cb, BEFORE, "nominal"), (&ca, AFTER, "calibrated")] {
            chart
                .draw_series(
                    counts
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| **c > 0)
                        .map(|(k, &c)| {
                            Rectangle::new(
                                [(edge(k), 0.0), (edge(k + 1), c as f64)],
                                color.mix(0.6).filled(),
                            )
                        }),
                )
                .map_err(err(plot))?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 10, y + 5)], color.filled())
                });
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .draw()
            .map_err(err(plot))
    })
}

/// The colour of a correlation in [-1, 1]: blue for -1, white for 0, red for +1.
pub fn correlation_colour(c: f64) -> RGBColor {
    let c = if c.is_finite() {
        c.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let mix =
        |from: u8, to: u8, t: f64| (from as f64 + (to as f64 - from as f64) * t).round() as u8;
    if c >= 0.0 {
        RGBColor(255, mix(255, 40, c), mix(255, 40, c))
    } else {
        RGBColor(mix(255, 40, -c), mix(255, 40, -c), 255)
    }
}

/// The correlation matrix (row-major, `names.len()` square) as a heat map.
pub fn heatmap(names: &[String], matrix: &[f64]) -> Result<String, ReportError> {
    let plot = "correlation";
    let n = names.len();
    if n == 0 || matrix.len() != n * n {
        return no_data(plot, "Correlation of the estimates");
    }
    svg(plot, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Correlation of the estimates (blue -1, white 0, red +1)",
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..n as f64, 0f64..n as f64)
            .map_err(err(plot))?;
        // Row 0 is drawn at the top, so the y labels count down.
        let row_label = |v: &f64| format!("{:.0}", (n as f64 - v).max(0.0));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(n.min(12))
            .y_labels(n.min(12))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&row_label)
            .x_desc("parameter index")
            .y_desc("parameter index")
            .draw()
            .map_err(err(plot))?;
        chart
            .draw_series((0..n).flat_map(|i| {
                (0..n).map(move |j| {
                    let c = matrix[i * n + j];
                    let y = (n - 1 - i) as f64;
                    Rectangle::new(
                        [(j as f64, y), (j as f64 + 1.0, y + 1.0)],
                        correlation_colour(c).filled(),
                    )
                })
            }))
            .map_err(err(plot))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_bins_are_decades_apart_as_the_values() {
        // Two bins per decade over [1, 100]: 1.5 and 3 in bin 0, 5 in bin 1, 20 in bin 2,
        // 99 and 150 (above the top) in bin 3; 0 and -1 are left out.
        let c = log_bin_counts(
            &[1.5, 3.0, 5.0, 20.0, 99.0, 150.0, 0.0, -1.0],
            4,
            1.0,
            100.0,
        );
        assert_eq!(c, vec![2, 1, 1, 2]);
    }

    #[test]
    fn correlation_colours_span_blue_white_red() {
        assert_eq!(correlation_colour(0.0), RGBColor(255, 255, 255));
        assert_eq!(correlation_colour(1.0), RGBColor(255, 40, 40));
        assert_eq!(correlation_colour(-1.0), RGBColor(40, 40, 255));
        assert_eq!(correlation_colour(7.0), correlation_colour(1.0));
    }

    #[test]
    fn log_range_covers_the_data_in_whole_decades() {
        assert_eq!(
            log_range([0.003, 0.2, -1.0, 0.0].into_iter()),
            Some((0.001, 1.0))
        );
        assert_eq!(log_range([0.0, -2.0].into_iter()), None);
    }

    /// Number of `<rect` elements filled with `colour` (as plotters writes it).
    fn rects_of(svg: &str, colour: RGBColor) -> usize {
        let fill = format!("fill=\"#{:02X}{:02X}{:02X}\"", colour.0, colour.1, colour.2);
        svg.split("<rect")
            .skip(1)
            .filter(|r| r.contains(&fill))
            .count()
    }

    #[test]
    fn heatmap_draws_one_cell_per_entry_in_its_colour() {
        let names: Vec<String> = ["a", "b"].iter().map(|s| s.to_string()).collect();
        let svg = heatmap(&names, &[1.0, -1.0, -1.0, 1.0]).unwrap();
        assert_eq!(rects_of(&svg, correlation_colour(1.0)), 2);
        assert_eq!(rects_of(&svg, correlation_colour(-1.0)), 2);
    }

    #[test]
    fn bars_draw_one_bar_per_nonzero_value() {
        let svg = before_after_bars(&[3.0, 2.0, 5.0], &[1.0, 0.5, 0.25], "r", "um").unwrap();
        assert!(svg.starts_with("<svg"));
        // 3 bars each plus one legend swatch each.
        assert_eq!(rects_of(&svg, BEFORE), 4);
        assert_eq!(rects_of(&svg, AFTER), 4);
    }

    #[test]
    fn empty_inputs_give_a_figure_that_says_so() {
        let svg = convergence(&[], "Convergence").unwrap();
        assert!(svg.contains("Convergence: no data"));
    }
}
