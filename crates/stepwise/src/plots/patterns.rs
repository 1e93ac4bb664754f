//! Pictures of the learned patterns, as SVG and PNG.
//!
//! - **Figure 4** ([`global_svg`], [`global_png`]): the global patterns. Top:
//!   the stride distribution of each family (walk, run, travelling jump) as
//!   a histogram of its examples (0.1 m bins, translucent, so overlapping
//!   bars show through). Bottom: each family's range — a thin line from the
//!   shortest to the longest example, a box over the 5th–95th percentiles, a
//!   tick at the mean. The overlaps `A_walk ∩ A_run` and `A_run ∩ A_jump`
//!   that recognition uses are shaded across both panels, and the limits
//!   (each family's maximum) are dashed lines.
//! - **Jump patterns** ([`jumps_svg`], [`jumps_png`]): the local two-feet
//!   pattern of Figures 5–6: every two-feet take-off (filled circle) and
//!   landing (open circle) of the database's jumps as `θ` (angle of the
//!   line from the support foot to the other foot against the support's
//!   lateral axis, degrees) against `d` (distance between the feet, m),
//!   coloured by the step's label. The shaded rectangle `|θ| ≤ θ_thres`,
//!   `d ≤ d_max` is what recognition calls "side by side"; dashed lines mark
//!   `±` the mean `|θ|` (the paper's averaged angle).
//!
//! Drawn on the program's one plotting set-up ([`super`]).

use super::{DrawResult, FONT, PlotError, render_png, render_svg, write_files};
use patterns::Patterns;
use patterns::learn::DistanceRange;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use step_db::steps::StepLabel;

/// Size of Figure 4, pixels.
pub const GLOBAL_SIZE: (u32, u32) = (1000, 700);
/// Size of the jump-pattern picture, pixels.
pub const JUMPS_SIZE: (u32, u32) = (900, 620);
/// Histogram bin width, metres.
pub const BIN_M: f64 = 0.1;

const WALK: RGBColor = RGBColor(33, 113, 181);
const RUN: RGBColor = RGBColor(230, 120, 20);
const JUMP: RGBColor = RGBColor(200, 30, 40);
const WALK_RUN: RGBColor = RGBColor(117, 61, 168);
const RUN_JUMP: RGBColor = RGBColor(110, 110, 110);
const INSIDE: RGBColor = RGBColor(26, 152, 80);

/// The families with examples: name, range, colour.
fn families(p: &Patterns) -> Vec<(&'static str, &DistanceRange, RGBColor)> {
    [
        ("walk", &p.global.walk, WALK),
        ("run", &p.global.run, RUN),
        ("jump (one-foot take-off)", &p.global.jump, JUMP),
    ]
    .into_iter()
    .filter_map(|(n, r, c)| r.as_ref().map(|r| (n, r, c)))
    .collect()
}

/// The overlaps: label, interval, colour.
fn overlaps(p: &Patterns) -> Vec<(&'static str, (f64, f64), RGBColor)> {
    [
        ("A_walk ∩ A_run", p.global.walk_run_overlap, WALK_RUN),
        ("A_run ∩ A_jump", p.global.run_jump_overlap, RUN_JUMP),
    ]
    .into_iter()
    .filter_map(|(n, o, c)| o.map(|o| (n, o, c)))
    .collect()
}

/// Counts per bin of `BIN_M` from 0.
fn histogram(samples: &[f64], bins: usize) -> Vec<usize> {
    let mut h = vec![0usize; bins];
    for &v in samples {
        if v.is_finite() && v >= 0.0 {
            let b = ((v / BIN_M).floor() as usize).min(bins.saturating_sub(1));
            if let Some(slot) = h.get_mut(b) {
                *slot += 1;
            }
        }
    }
    h
}

fn draw_global<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &Patterns) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let fams = families(p);
    let over = overlaps(p);
    let longest = fams.iter().map(|f| f.1.max).fold(0.0, f64::max);
    let x_max = ((longest + 0.25) / 0.5).ceil() * 0.5;
    let bins = (x_max / BIN_M).ceil() as usize;
    let hists: Vec<Vec<usize>> = fams.iter().map(|f| histogram(&f.1.samples, bins)).collect();
    let y_max = hists.iter().flatten().copied().max().unwrap_or(1).max(1) as f64 * 1.25;
    let (top, bottom) = root.split_vertically(470);

    let mut chart = ChartBuilder::on(&top)
        .caption(
            format!(
                "Figure 4 — global footprint patterns of `{}`: stride of the action foot",
                p.set
            ),
            (FONT, 20),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..x_max, 0.0..y_max)?;
    chart
        .configure_mesh()
        .x_desc("stride (plane distance between the two stances of the action foot), m")
        .y_desc("steps")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (name, (a, b), colour) in &over {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(*a, 0.0), (*b, y_max)],
                colour.mix(0.16).filled(),
            )))?
            .label(format!("{name}: {a:.2}–{b:.2} m"))
            .legend({
                let c = *colour;
                move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], c.mix(0.3).filled())
            });
    }
    for ((name, r, colour), h) in fams.iter().zip(&hists) {
        let bars = h.iter().enumerate().filter(|(_, n)| **n > 0).map(|(k, n)| {
            let x0 = k as f64 * BIN_M;
            Rectangle::new(
                [(x0 + 0.004, 0.0), (x0 + BIN_M - 0.004, *n as f64)],
                colour.mix(0.45).filled(),
            )
        });
        chart
            .draw_series(bars)?
            .label(format!("{name}: {} examples, max {:.2} m", r.count, r.max))
            .legend({
                let c = *colour;
                move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], c.mix(0.6).filled())
            });
        // The family's limit (its longest example).
        chart.draw_series(DashedLineSeries::new(
            [(r.max, 0.0), (r.max, y_max)],
            6,
            4,
            colour.stroke_width(2),
        ))?;
    }
    for (name, (a, b), _) in &over {
        chart.draw_series(std::iter::once(Text::new(
            name.to_string(),
            ((a + b) / 2.0, y_max * 0.97),
            (FONT, 14)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        )))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::MiddleRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 13))
        .draw()?;

    // Ranges.
    let rows = fams.len().max(1) as f64;
    let mut ranges = ChartBuilder::on(&bottom)
        .margin(12)
        .margin_top(4)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .caption(
            "ranges: min–max (line), 5–95 % (box), mean (tick); dashed: the limits",
            (FONT, 15),
        )
        .build_cartesian_2d(0.0..x_max, -0.5..rows - 0.5)?;
    ranges
        .configure_mesh()
        .disable_y_mesh()
        .disable_y_axis()
        .x_desc("stride, m")
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (_, (a, b), colour) in &over {
        ranges.draw_series(std::iter::once(Rectangle::new(
            [(*a, -0.5), (*b, rows - 0.5)],
            colour.mix(0.16).filled(),
        )))?;
    }
    for (k, (name, r, colour)) in fams.iter().enumerate() {
        let y = rows - 1.0 - k as f64;
        ranges.draw_series(std::iter::once(PathElement::new(
            vec![(r.min, y), (r.max, y)],
            colour.stroke_width(2),
        )))?;
        ranges.draw_series(std::iter::once(Rectangle::new(
            [(r.p05, y - 0.18), (r.p95, y + 0.18)],
            colour.mix(0.55).filled(),
        )))?;
        ranges.draw_series(std::iter::once(PathElement::new(
            vec![(r.mean, y - 0.3), (r.mean, y + 0.3)],
            BLACK.stroke_width(2),
        )))?;
        // Text from the range's start, or ending at its end when the range
        // lies in the right half.
        let (at, h) = if r.min > x_max / 2.0 {
            (r.max, HPos::Right)
        } else {
            (r.min, HPos::Left)
        };
        ranges.draw_series(std::iter::once(Text::new(
            format!(
                "{name}: {:.2}–{:.2} m (5–95 %: {:.2}–{:.2}, mean {:.2})",
                r.min, r.max, r.p05, r.p95, r.mean
            ),
            (at, y + 0.24),
            (FONT, 13)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(h, VPos::Bottom)),
        )))?;
    }
    root.present()?;
    Ok(())
}

fn label_colour(l: StepLabel) -> RGBColor {
    match l {
        StepLabel::JumpTwoFeet => RGBColor(33, 113, 181),
        StepLabel::JumpOneFoot => RGBColor(215, 48, 39),
        StepLabel::JumpLandOneFoot => RGBColor(117, 61, 168),
        StepLabel::Leap => RGBColor(191, 129, 45),
        StepLabel::Hop => RGBColor(1, 133, 113),
        _ => RGBColor(102, 102, 102),
    }
}

fn draw_jumps<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &Patterns) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let l = &p.local;
    let d_top = l
        .pairs
        .iter()
        .map(|q| q.distance)
        .fold(l.d_max, f64::max)
        .max(0.1)
        * 1.2;
    let theta_seen = l
        .pairs
        .iter()
        .map(|q| q.theta_deg.abs())
        .fold(l.theta_thres_deg, f64::max);
    let theta_top = (theta_seen * 1.5).clamp(45.0, 90.0);
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "Jump patterns of `{}`: two-feet take-offs and landings, Π = {{θ, d}}",
                p.set
            ),
            (FONT, 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..d_top, -theta_top..theta_top)?;
    chart
        .configure_mesh()
        .x_desc("d: distance between the feet, m")
        .y_desc("θ: support → other foot against the lateral axis, °")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .light_line_style(WHITE.mix(0.0))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()?;
    if l.pairs.is_empty() {
        chart.draw_series(std::iter::once(Text::new(
            "no two-feet take-off or landing in the database: no thresholds".to_owned(),
            (d_top / 2.0, theta_top / 2.0),
            (FONT, 16)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        )))?;
        root.present()?;
        return Ok(());
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, -l.theta_thres_deg), (l.d_max, l.theta_thres_deg)],
            INSIDE.mix(0.13).filled(),
        )))?
        .label(format!(
            "side by side: |θ| ≤ θ_thres = {:.1}°, d ≤ d_max = {:.2} m",
            l.theta_thres_deg, l.d_max
        ))
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], INSIDE.mix(0.3).filled()));
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, -l.theta_thres_deg), (l.d_max, l.theta_thres_deg)],
        INSIDE.stroke_width(2),
    )))?;
    for sign in [1.0, -1.0] {
        let series = chart.draw_series(DashedLineSeries::new(
            [
                (0.0, sign * l.theta_mean_deg),
                (d_top, sign * l.theta_mean_deg),
            ],
            6,
            4,
            BLACK.mix(0.6).stroke_width(1),
        ))?;
        if sign > 0.0 {
            series
                .label(format!(
                    "± mean |θ| = {:.1}° (the paper's averaged angle)",
                    l.theta_mean_deg
                ))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], BLACK.mix(0.6)));
        }
    }
    let mut labels: Vec<StepLabel> = l.pairs.iter().map(|q| q.label).collect();
    labels.sort();
    labels.dedup();
    for label in labels {
        let colour = label_colour(label);
        let of = |takeoff: bool| {
            l.pairs
                .iter()
                .filter(move |q| q.label == label && q.takeoff == takeoff)
                .map(|q| (q.distance, q.theta_deg))
        };
        let n = l.pairs.iter().filter(|q| q.label == label).count();
        let twins = l
            .pairs
            .iter()
            .filter(|q| q.label == label && q.mirrored)
            .count();
        chart
            .draw_series(of(true).map(|c| Circle::new(c, 5, colour.filled())))?
            .label(format!(
                "{label}: {n} (● take-off, ○ landing; {twins} mirrored twins, drawn on their originals)"
            ))
            .legend(move |(x, y)| Circle::new((x + 7, y), 5, colour.filled()));
        chart.draw_series(of(false).map(|c| Circle::new(c, 6, colour.stroke_width(2))))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 13))
        .draw()?;
    root.present()?;
    Ok(())
}

/// The two pictures.
#[derive(Debug, Clone, Copy)]
enum Figure {
    Global,
    Jumps,
}

impl Figure {
    fn name(self) -> &'static str {
        match self {
            Figure::Global => "global patterns",
            Figure::Jumps => "jump patterns",
        }
    }

    fn size(self) -> (u32, u32) {
        match self {
            Figure::Global => GLOBAL_SIZE,
            Figure::Jumps => JUMPS_SIZE,
        }
    }

    fn draw<DB: DrawingBackend>(
        self,
        root: &DrawingArea<DB, Shift>,
        p: &Patterns,
    ) -> DrawResult<DB> {
        match self {
            Figure::Global => draw_global(root, p),
            Figure::Jumps => draw_jumps(root, p),
        }
    }
}

fn svg_of(fig: Figure, p: &Patterns) -> Result<String, PlotError> {
    render_svg(fig.name(), fig.size(), |root| fig.draw(root, p))
}

fn png_of(fig: Figure, p: &Patterns) -> Result<Vec<u8>, PlotError> {
    render_png(fig.name(), fig.size(), |root| fig.draw(root, p))
}

/// Figure 4 as SVG text.
pub fn global_svg(p: &Patterns) -> Result<String, PlotError> {
    svg_of(Figure::Global, p)
}

/// Figure 4 as PNG bytes.
pub fn global_png(p: &Patterns) -> Result<Vec<u8>, PlotError> {
    png_of(Figure::Global, p)
}

/// The jump patterns as SVG text.
pub fn jumps_svg(p: &Patterns) -> Result<String, PlotError> {
    svg_of(Figure::Jumps, p)
}

/// The jump patterns as PNG bytes.
pub fn jumps_png(p: &Patterns) -> Result<Vec<u8>, PlotError> {
    png_of(Figure::Jumps, p)
}

/// Writes `global-patterns.svg`/`.png` (Figure 4) and
/// `jump-patterns.svg`/`.png` into `dir` (created if needed; each file
/// written atomically). Returns the files written.
pub fn plot_all(p: &Patterns, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    write_files(
        dir,
        [
            (
                "global-patterns.svg".to_owned(),
                global_svg(p)?.into_bytes(),
            ),
            ("global-patterns.png".to_owned(), global_png(p)?),
            ("jump-patterns.svg".to_owned(), jumps_svg(p)?.into_bytes()),
            ("jump-patterns.png".to_owned(), jumps_png(p)?),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_bins_from_zero() {
        assert_eq!(
            histogram(&[0.0, 0.05, 0.1, 0.29, 5.0, f64::NAN, -1.0], 3),
            vec![2, 1, 2]
        );
    }
}
