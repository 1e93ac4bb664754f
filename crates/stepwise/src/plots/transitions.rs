//! Figure 8 of the paper for a transition graph, as SVG and PNG.
//!
//! Horizontal axis: the steps of the transition (the required footprints,
//! 1 … n); vertical axis: root speed in m/s. The mean speed is the thick
//! line, with the band of ± one sample standard deviation (none where only
//! one recording has the step) and the number of recordings at each step;
//! each aligned recording is a thin line. A dashed vertical line marks the
//! characteristic step, a dotted one where the target behaviour starts.
//!
//! Drawn on the program's one plotting set-up ([`super`]).

use super::{DrawResult, FONT, PlotError, error, render_png, render_svg, write_files};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use transitions::graph::{Provenance, TransitionGraph};
use transitions::learned::TransitionGraphs;

/// Picture size, pixels.
pub const SIZE: (u32, u32) = (900, 600);

/// Colours of the individual recordings (dark enough on white).
const PALETTE: [RGBColor; 8] = [
    RGBColor(215, 48, 39),
    RGBColor(26, 152, 80),
    RGBColor(117, 61, 168),
    RGBColor(33, 113, 181),
    RGBColor(191, 129, 45),
    RGBColor(197, 27, 125),
    RGBColor(1, 133, 113),
    RGBColor(102, 102, 102),
];

/// Base name of a graph's pictures: `walk-to-run`.
pub fn file_stem(g: &TransitionGraph) -> String {
    format!("{}-to-{}", g.from.name(), g.to.name())
}

fn clip_name(path: &str) -> &str {
    let file = path.rsplit('/').next().unwrap_or(path);
    file.strip_suffix(".bvh").unwrap_or(file)
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, g: &TransitionGraph) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let n = g.steps();
    let c = g.characteristic;
    let x_of = |k: usize| (k + 1) as f64;
    let mut top: f64 = 0.0;
    for (k, p) in g.points.iter().enumerate() {
        top = top.max(p.mean + p.sd.unwrap_or(0.0));
        for m in &g.members {
            if let Some(v) = m.speed_at(k, c) {
                top = top.max(v);
            }
        }
    }
    // Room above the data for the legend.
    let top = (top * 1.55).max(0.5);
    let how = match g.provenance {
        Provenance::Learned => format!(
            "learned from {} recorded transition{}",
            g.members.len(),
            if g.members.len() == 1 { "" } else { "s" }
        ),
        Provenance::Reversed => format!("{} → {} reversed", g.to, g.from),
    };
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!("{} → {}: {} steps ({how})", g.from, g.to, n),
            (FONT, 24),
        )
        .margin(18)
        .x_label_area_size(50)
        .y_label_area_size(64)
        .build_cartesian_2d(0.5f64..(n as f64 + 0.5), 0.0f64..top)?;
    let int_label = |x: &f64| {
        if (x - x.round()).abs() < 1e-9 && *x >= 1.0 {
            format!("{}", x.round())
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_labels(n + 1)
        .x_label_formatter(&int_label)
        .disable_x_mesh()
        .x_desc("required footprints (step of the transition)")
        .y_desc("root speed (m/s)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(240, 240, 240))
        .y_max_light_lines(1)
        .draw()?;
    // Spread band.
    let band = RGBColor(70, 110, 200);
    if n >= 2 {
        let mut poly: Vec<(f64, f64)> = g
            .points
            .iter()
            .enumerate()
            .map(|(k, p)| (x_of(k), p.mean + p.sd.unwrap_or(0.0)))
            .collect();
        poly.extend(
            g.points
                .iter()
                .enumerate()
                .rev()
                .map(|(k, p)| (x_of(k), (p.mean - p.sd.unwrap_or(0.0)).max(0.0))),
        );
        chart
            .draw_series(std::iter::once(Polygon::new(poly, band.mix(0.18).filled())))?
            .label("mean ± 1 sd")
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 20, y + 6)], band.mix(0.18).filled())
            });
    } else if let Some(p) = g.points.first() {
        let sd = p.sd.unwrap_or(0.0);
        chart.draw_series(std::iter::once(ErrorBar::new_vertical(
            1.0,
            (p.mean - sd).max(0.0),
            p.mean,
            p.mean + sd,
            band.stroke_width(2),
            12,
        )))?;
    }
    // Characteristic step and onset.
    let grey = RGBColor(90, 90, 90);
    let xc = x_of(c);
    chart
        .draw_series(DashedLineSeries::new(
            vec![(xc, 0.0), (xc, top)],
            8,
            6,
            grey.stroke_width(1),
        ))?
        .label(format!("characteristic step ({} speed)", g.extreme.name()))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(1)));
    let xo = g.onset as f64 + 0.5;
    let orange = RGBColor(220, 120, 20);
    chart
        .draw_series(DashedLineSeries::new(
            vec![(xo, 0.0), (xo, top)],
            2,
            4,
            orange.stroke_width(2),
        ))?
        .label(format!("{} from here on", g.to))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(2)));
    // Aligned recordings.
    for (i, m) in g.members.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let pts: Vec<(f64, f64)> = (0..n)
            .filter_map(|k| m.speed_at(k, c).map(|v| (x_of(k), v)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(1)))?
            .label(clip_name(&m.clip).to_owned())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(1))
            });
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    // Mean.
    let means: Vec<(f64, f64)> = g
        .points
        .iter()
        .enumerate()
        .map(|(k, p)| (x_of(k), p.mean))
        .collect();
    chart
        .draw_series(LineSeries::new(means.clone(), BLACK.stroke_width(3)))?
        .label("mean root speed")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    chart.draw_series(means.iter().map(|&p| Circle::new(p, 5, BLACK.filled())))?;
    let label_style = (FONT, 14).into_font().color(&BLACK);
    // Each mean's label goes to the right of it, below the line where
    // the line rises to the right, above it where it falls.
    let rises_after = |k: usize| {
        let next = g
            .points
            .get(k + 1)
            .or_else(|| k.checked_sub(1).and_then(|j| g.points.get(j)));
        match next {
            Some(q) if k + 1 < n => q.mean >= g.points[k].mean,
            Some(q) => q.mean <= g.points[k].mean,
            None => true,
        }
    };
    chart.draw_series(g.points.iter().enumerate().map(|(k, p)| {
        let dy = if rises_after(k) { 6 } else { -22 };
        EmptyElement::at((x_of(k), p.mean))
            + Text::new(
                format!("{:.2} m/s (n={})", p.mean, p.count),
                (10, dy),
                label_style.clone(),
            )
    }))?;
    let rising =
        g.points.last().map_or(0.0, |p| p.mean) >= g.points.first().map_or(0.0, |p| p.mean);
    chart
        .configure_series_labels()
        .position(if rising {
            SeriesLabelPosition::UpperLeft
        } else {
            SeriesLabelPosition::UpperRight
        })
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font((FONT, 14))
        .draw()?;
    root.present()?;
    Ok(())
}

/// The SVG text of one graph's figure.
pub fn svg(g: &TransitionGraph) -> Result<String, PlotError> {
    let stem = file_stem(g);
    g.validate().map_err(|e| error(&stem, e))?;
    render_svg(&stem, SIZE, |root| draw(root, g))
}

/// The PNG bytes of one graph's figure.
pub fn png(g: &TransitionGraph) -> Result<Vec<u8>, PlotError> {
    let stem = file_stem(g);
    g.validate().map_err(|e| error(&stem, e))?;
    render_png(&stem, SIZE, |root| draw(root, g))
}

/// Draws Figure 8 for every learned pair into `dir` (created if needed):
/// `FROM-to-TO.svg` and `.png`. Returns the files written.
pub fn plot_all(graphs: &TransitionGraphs, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    for g in &graphs.graphs {
        let stem = file_stem(g);
        files.push((format!("{stem}.svg"), svg(g)?.into_bytes()));
        files.push((format!("{stem}.png"), png(g)?));
    }
    write_files(dir, files)
}
