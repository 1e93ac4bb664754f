//! Pictures of a composed animation, as SVG and PNG (`stepwise view --plots DIR`).
//!
//! - **Plan** ([`Plot::Plan`], `plan.svg`/`.png`): the footprints seen from
//!   above (+z up the page, +x to the left, equal scale on both axes) as
//!   foot-shaped marks coloured by behaviour, with a legend; corrected
//!   footprints' original positions hollow with a dashed line to the
//!   corrected mark; the root's path; every fifth footprint numbered.
//! - **Speed** ([`Plot::Speed`], `speed.svg`/`.png`): the root's horizontal
//!   speed over time (per frame, light; averaged over 0.5 s, dark), each
//!   step's target speed (the report's `steps[].target_speed_m_s`) and the
//!   transition windows shaded: steps whose coarse behaviour (walk, run,
//!   jump, …; `transitions::Behaviour`) differs from the previous step's, or
//!   whose target speed differs from that behaviour's steady speed (the
//!   target speed most of its steps have). A strip along the bottom shows
//!   each step's behaviour.
//! - **Placement** ([`Plot::Placement`], `placement.svg`/`.png`): per
//!   footprint the report's `placement_error_m` (mean horizontal distance
//!   between ankle and footprint over its planted frames) as a bar coloured
//!   by behaviour, its `max_placement_error_m` as a tick, footprints without
//!   a measurement as a grey cross.
//!
//! The data comes from the clip (metres, Y up) and an [`Overlay`] (the
//! report or footprint file read by [`Overlay::new`]), drawn on the
//! program's one plotting set-up ([`super`]).

use super::{DrawResult, FONT, PlotError, render_png, render_svg, write_files};
use crate::view::{Overlay, ViewFootprint, behaviour_colour};
use mocap_io::{Clip, Side};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use transitions::Behaviour;

/// Size of the plan, pixels.
pub const PLAN_SIZE: (u32, u32) = (1000, 800);
/// Size of the speed plot, pixels.
pub const SPEED_SIZE: (u32, u32) = (1100, 500);
/// Size of the placement-error plot, pixels.
pub const PLACEMENT_SIZE: (u32, u32) = (1100, 480);
/// The dark speed curve averages over this long (s).
pub const SPEED_WINDOW_S: f64 = 0.5;

const WINDOW: RGBColor = RGBColor(140, 90, 200);
const PATH: RGBColor = RGBColor(90, 90, 90);

/// The three pictures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plot {
    Plan,
    Speed,
    Placement,
}

impl Plot {
    pub const ALL: [Plot; 3] = [Plot::Plan, Plot::Speed, Plot::Placement];

    /// File name without extension.
    pub fn stem(self) -> &'static str {
        match self {
            Plot::Plan => "plan",
            Plot::Speed => "speed",
            Plot::Placement => "placement",
        }
    }

    /// Picture size, pixels.
    pub fn size(self) -> (u32, u32) {
        match self {
            Plot::Plan => PLAN_SIZE,
            Plot::Speed => SPEED_SIZE,
            Plot::Placement => PLACEMENT_SIZE,
        }
    }

    fn draw<DB: DrawingBackend>(
        self,
        root: &DrawingArea<DB, Shift>,
        clip: &Clip,
        o: &Overlay,
    ) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        match self {
            Plot::Plan => draw_plan(root, clip, o),
            Plot::Speed => draw_speed(root, clip, o),
            Plot::Placement => draw_placement(root, o),
        }?;
        root.present()
    }
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn colour_of(f: &ViewFootprint) -> RGBColor {
    rgb(behaviour_colour(f.behaviour.as_deref()))
}

/// One picture as SVG text.
pub fn svg(plot: Plot, clip: &Clip, overlay: &Overlay) -> Result<String, PlotError> {
    render_svg(plot.stem(), plot.size(), |root| {
        plot.draw(root, clip, overlay)
    })
}

/// One picture as PNG bytes.
pub fn png(plot: Plot, clip: &Clip, overlay: &Overlay) -> Result<Vec<u8>, PlotError> {
    render_png(plot.stem(), plot.size(), |root| {
        plot.draw(root, clip, overlay)
    })
}

/// Writes `plan`, `speed` and `placement` as `.svg` and `.png` into `dir`
/// (created if needed; each file written atomically). Returns the files.
pub fn write_all(dir: &Path, clip: &Clip, overlay: &Overlay) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    for plot in Plot::ALL {
        files.push((
            format!("{}.svg", plot.stem()),
            svg(plot, clip, overlay)?.into_bytes(),
        ));
        files.push((format!("{}.png", plot.stem()), png(plot, clip, overlay)?));
    }
    write_files(dir, files)
}

/// The sole outline (see `view.html`): x towards the foot's left, z forward.
const SOLE: [(f64, f64); 15] = [
    (0.0, -0.075),
    (0.03, -0.066),
    (0.043, -0.035),
    (0.046, 0.03),
    (0.052, 0.1),
    (0.047, 0.15),
    (0.03, 0.185),
    (0.005, 0.197),
    (-0.022, 0.19),
    (-0.043, 0.165),
    (-0.05, 0.12),
    (-0.036, 0.06),
    (-0.034, 0.0),
    (-0.036, -0.04),
    (-0.027, -0.066),
];

/// The sole in plan coordinates `(-x, z)`, enlarged by `scale`.
fn sole(position: [f64; 3], heading_deg: f64, foot: Side, scale: f64) -> Vec<(f64, f64)> {
    let h = heading_deg.to_radians();
    let (fw, left) = ((h.sin(), h.cos()), (h.cos(), -h.sin()));
    let m = if foot == Side::Right { -1.0 } else { 1.0 };
    SOLE.iter()
        .map(|&(x, z)| {
            let (x, z) = (x * m * scale, z * scale);
            let wx = position[0] + left.0 * x + fw.0 * z;
            let wz = position[2] + left.1 * x + fw.1 * z;
            (-wx, wz)
        })
        .collect()
}

fn root_path(clip: &Clip) -> Vec<(f64, f64)> {
    (0..clip.frame_count())
        .map(|f| {
            let r = clip.root_translation(f);
            (-r.x, r.z)
        })
        .collect()
}

/// Behaviours present: label and colour, in order of appearance.
fn legend(o: &Overlay) -> Vec<(String, RGBColor)> {
    o.behaviours()
        .into_iter()
        .map(|b| {
            let c = rgb(behaviour_colour(b.as_deref()));
            (b.unwrap_or_else(|| "no behaviour".to_owned()), c)
        })
        .collect()
}

fn draw_plan<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    clip: &Clip,
    o: &Overlay,
) -> DrawResult<DB> {
    let path = root_path(clip);
    let mut points: Vec<(f64, f64)> = path.clone();
    for f in &o.footprints {
        points.push((-f.position[0], f.position[2]));
        if let Some(c) = f.corrected_from {
            points.push((-c[0], c[2]));
        }
    }
    let (mut u0, mut u1, mut z0, mut z1) = points.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), &(u, z)| (a.min(u), b.max(u), c.min(z), d.max(z)),
    );
    if !u0.is_finite() {
        (u0, u1, z0, z1) = (-1.0, 1.0, -1.0, 1.0);
    }
    // Equal scale: fit the larger extent into the plotting area (the size
    // minus caption, labels and margins).
    let (w, h) = root.dim_in_pixel();
    let (pw, ph) = (f64::from(w) - 90.0, f64::from(h) - 100.0);
    let m_per_px = ((u1 - u0 + 1.0) / pw).max((z1 - z0 + 1.0) / ph);
    let (cu, cz) = ((u0 + u1) / 2.0, (z0 + z1) / 2.0);
    let (hu, hz) = (m_per_px * pw / 2.0, m_per_px * ph / 2.0);
    // Marks at true size unless smaller than 10 px long.
    let scale = (10.0 * m_per_px / 0.27).max(1.0);
    let caption = format!(
        "Footprint plan seen from above: {} footprints{}",
        o.footprints.len(),
        if scale > 1.0 {
            format!(" (marks enlarged ×{scale:.1})")
        } else {
            String::new()
        }
    );
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d((cu - hu)..(cu + hu), (cz - hz)..(cz + hz))?;
    chart
        .configure_mesh()
        .x_desc("x, m (+x to the left: seen from above, +z up the page)")
        .y_desc("z, m")
        .x_label_formatter(&|u| format!("{:.1}", -u + 0.0))
        .y_label_formatter(&|z| format!("{z:.1}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    if path.len() > 1 {
        chart
            .draw_series(LineSeries::new(path.iter().copied(), PATH.stroke_width(2)))?
            .label("root path")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], PATH.stroke_width(2)));
    }
    let corrected: Vec<&ViewFootprint> = o
        .footprints
        .iter()
        .filter(|f| f.corrected_from.is_some())
        .collect();
    for f in &corrected {
        if let Some(c) = f.corrected_from {
            let mut outline = sole(c, f.heading_deg, f.foot, scale);
            outline.extend(outline.first().copied());
            chart.draw_series(std::iter::once(PathElement::new(
                outline,
                colour_of(f).stroke_width(1),
            )))?;
            chart.draw_series(std::iter::once(DashedPathElement::new(
                [(-c[0], c[2]), (-f.position[0], f.position[2])],
                4,
                3,
                BLACK.mix(0.7).stroke_width(1),
            )))?;
        }
    }
    for f in &o.footprints {
        let outline = sole(f.position, f.heading_deg, f.foot, scale);
        chart.draw_series(std::iter::once(Polygon::new(
            outline.clone(),
            colour_of(f).mix(0.85).filled(),
        )))?;
        let mut closed = outline;
        closed.extend(closed.first().copied());
        let edge = if f.inserted {
            BLACK.mix(1.0)
        } else {
            BLACK.mix(0.5)
        };
        chart.draw_series(std::iter::once(PathElement::new(
            closed,
            edge.stroke_width(if f.inserted { 2 } else { 1 }),
        )))?;
    }
    let last = o.footprints.len().saturating_sub(1);
    for (k, f) in o.footprints.iter().enumerate() {
        if k % 5 == 0 || k == last {
            let label = (-f.position[0] + 0.12 * scale, f.position[2]);
            chart.draw_series(std::iter::once(Text::new(
                f.index.to_string(),
                label,
                (FONT, 11).into_font().color(&BLACK),
            )))?;
        }
    }
    for (name, colour) in legend(o) {
        chart
            .draw_series(std::iter::empty::<Polygon<(f64, f64)>>())?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], colour.filled()));
    }
    if !corrected.is_empty() {
        chart
            .draw_series(std::iter::empty::<Polygon<(f64, f64)>>())?
            .label("original position (corrected)")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], BLACK.stroke_width(1)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(190, 190, 190))
        .label_font((FONT, 13))
        .draw()?;
    Ok(())
}

/// Root horizontal speed per frame (central differences), m/s.
pub fn root_speed(clip: &Clip) -> Vec<f64> {
    let n = clip.frame_count();
    let dt = clip.frame_time();
    if n < 2 || dt <= 0.0 {
        return vec![0.0; n];
    }
    (0..n)
        .map(|f| {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
            let (p, q) = (clip.root_translation(a), clip.root_translation(b));
            (q.x - p.x).hypot(q.z - p.z) / ((b - a) as f64 * dt)
        })
        .collect()
}

fn moving_average(v: &[f64], half: usize) -> Vec<f64> {
    (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half).min(v.len() - 1));
            v[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
        })
        .collect()
}

fn coarse(name: &str) -> Option<Behaviour> {
    name.parse().ok()
}

/// Which of the overlay's steps are in a transition window (see the
/// module documentation).
pub fn transition_steps(o: &Overlay) -> Vec<bool> {
    // Steady speed per coarse behaviour: its most common target speed.
    let mut counts: Vec<(Option<Behaviour>, f64, usize)> = Vec::new();
    for s in &o.steps {
        if let Some(v) = s.target_speed_m_s {
            let b = coarse(&s.behaviour);
            match counts
                .iter_mut()
                .find(|(cb, cv, _)| *cb == b && (cv - v).abs() <= 1e-6)
            {
                Some(c) => c.2 += 1,
                None => counts.push((b, v, 1)),
            }
        }
    }
    let steady = |b: Option<Behaviour>| {
        counts
            .iter()
            .filter(|c| c.0 == b)
            .max_by_key(|c| c.2)
            .map(|c| c.1)
    };
    o.steps
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let b = coarse(&s.behaviour);
            let changed = i > 0 && coarse(&o.steps[i - 1].behaviour) != b;
            let off_speed = match (s.target_speed_m_s, steady(b)) {
                (Some(v), Some(st)) => (v - st).abs() > 1e-6,
                _ => false,
            };
            changed || off_speed
        })
        .collect()
}

fn draw_speed<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    clip: &Clip,
    o: &Overlay,
) -> DrawResult<DB> {
    let dt = clip.frame_time();
    let speed = root_speed(clip);
    let half = ((SPEED_WINDOW_S / dt / 2.0).round() as usize).max(1);
    let smooth = if speed.is_empty() {
        Vec::new()
    } else {
        moving_average(&speed, half)
    };
    let t_end = (clip.frame_count().max(2) - 1) as f64 * dt;
    let top = speed
        .iter()
        .copied()
        .chain(o.steps.iter().filter_map(|s| s.target_speed_m_s))
        .fold(1.0, f64::max)
        * 1.12;
    let strip = top * 0.06;
    let windows = transition_steps(o);
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "Root speed over time ({} frames at {:.0} fps, {} steps)",
                clip.frame_count(),
                clip.fps(),
                o.steps.len()
            ),
            (FONT, 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t_end, -strip * 1.6..top)?;
    chart
        .configure_mesh()
        .x_desc("time, s")
        .y_desc("horizontal root speed, m/s")
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()?;
    let span = |s: &crate::view::ViewStep| {
        let a = s.first_frame as f64 * dt;
        (a, (a + s.frames as f64 * dt).min(t_end))
    };
    let shaded: Vec<(f64, f64)> = o
        .steps
        .iter()
        .zip(&windows)
        .filter(|(_, w)| **w)
        .map(|(s, _)| span(s))
        .collect();
    let anno = chart.draw_series(
        shaded
            .iter()
            .map(|&(a, b)| Rectangle::new([(a, 0.0), (b, top)], WINDOW.mix(0.16).filled())),
    )?;
    if !shaded.is_empty() {
        anno.label("transition window").legend(|(x, y)| {
            Rectangle::new([(x, y - 6), (x + 14, y + 6)], WINDOW.mix(0.3).filled())
        });
    }
    chart.draw_series(o.steps.iter().map(|s| {
        let (a, b) = span(s);
        Rectangle::new(
            [(a, -strip * 1.4), (b, -strip * 0.3)],
            rgb(behaviour_colour(Some(&s.behaviour))).filled(),
        )
    }))?;
    let at = |f: usize| f as f64 * dt;
    chart
        .draw_series(LineSeries::new(
            speed.iter().enumerate().map(|(f, &v)| (at(f), v)),
            RGBColor(120, 170, 220).stroke_width(1),
        ))?
        .label("per frame")
        .legend(|(x, y)| {
            PathElement::new(
                [(x, y), (x + 16, y)],
                RGBColor(120, 170, 220).stroke_width(1),
            )
        });
    chart
        .draw_series(LineSeries::new(
            smooth.iter().enumerate().map(|(f, &v)| (at(f), v)),
            RGBColor(20, 60, 130).stroke_width(2),
        ))?
        .label(format!("mean over {SPEED_WINDOW_S} s"))
        .legend(|(x, y)| {
            PathElement::new([(x, y), (x + 16, y)], RGBColor(20, 60, 130).stroke_width(2))
        });
    let targets: Vec<PathElement<(f64, f64)>> = o
        .steps
        .iter()
        .filter_map(|s| {
            let v = s.target_speed_m_s?;
            let (a, b) = span(s);
            Some(PathElement::new([(a, v), (b, v)], BLACK.stroke_width(2)))
        })
        .collect();
    if !targets.is_empty() {
        chart
            .draw_series(targets)?
            .label("target speed of the step")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.stroke_width(2)));
    }
    let mut seen: Vec<&str> = Vec::new();
    for s in &o.steps {
        if !seen.contains(&s.behaviour.as_str()) {
            seen.push(&s.behaviour);
        }
    }
    for name in seen {
        let c = rgb(behaviour_colour(Some(name)));
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
            .label(name.to_owned())
            .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 14, y + 4)], c.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(190, 190, 190))
        .label_font((FONT, 12))
        .draw()?;
    Ok(())
}

fn draw_placement<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    o: &Overlay,
) -> DrawResult<DB> {
    let mm = |v: Option<f64>| v.map(|m| m * 1000.0);
    let values: Vec<f64> = o
        .footprints
        .iter()
        .filter_map(|f| mm(f.placement_error_m))
        .collect();
    let mean = (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64);
    let largest = o
        .footprints
        .iter()
        .filter_map(|f| mm(f.max_placement_error_m.or(f.placement_error_m)))
        .fold(0.0, f64::max);
    let top = (largest * 1.2).max(1.0);
    let n = o.footprints.len().max(1) as f64;
    let caption = match mean {
        Some(m) => format!(
            "Placement error per footprint: mean {m:.2} mm, largest mean {:.2} mm, largest {largest:.2} mm",
            values.iter().copied().fold(0.0, f64::max)
        ),
        None => "Placement error per footprint: no measurements in the report".to_owned(),
    };
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(-0.6..(n - 0.4), 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("footprint (index in the corrected sequence)")
        .y_desc("mean |ankle − footprint| while planted, mm")
        .x_label_formatter(&|v| format!("{:.0}", v.round() + 0.0))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(238, 238, 238))
        .disable_x_mesh()
        .draw()?;
    let bars: Vec<Rectangle<(f64, f64)>> = o
        .footprints
        .iter()
        .enumerate()
        .filter_map(|(k, f)| {
            let v = mm(f.placement_error_m)?;
            let x = k as f64;
            Some(Rectangle::new(
                [(x - 0.38, 0.0), (x + 0.38, v)],
                colour_of(f).filled(),
            ))
        })
        .collect();
    chart.draw_series(bars)?;
    let ticks = o.footprints.iter().enumerate().filter_map(|(k, f)| {
        let v = mm(f.max_placement_error_m)?;
        let x = k as f64;
        Some(PathElement::new(
            [(x - 0.3, v), (x + 0.3, v)],
            BLACK.stroke_width(2),
        ))
    });
    let ticks: Vec<_> = ticks.collect();
    if !ticks.is_empty() {
        chart
            .draw_series(ticks)?
            .label("largest while planted")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 14, y)], BLACK.stroke_width(2)));
    }
    let missing: Vec<Cross<(f64, f64), i32>> = o
        .footprints
        .iter()
        .enumerate()
        .filter(|(_, f)| f.placement_error_m.is_none())
        .map(|(k, _)| {
            Cross::new(
                (k as f64, top * 0.02),
                5,
                RGBColor(130, 130, 130).stroke_width(2),
            )
        })
        .collect();
    if !missing.is_empty() {
        chart
            .draw_series(missing)?
            .label("not measured (never planted)")
            .legend(|(x, y)| Cross::new((x + 6, y), 5, RGBColor(130, 130, 130).stroke_width(2)));
    }
    if let Some(m) = mean {
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                [(-0.6, m), (n - 0.4, m)],
                6,
                4,
                RGBColor(200, 30, 40).stroke_width(1),
            )))?
            .label("mean")
            .legend(|(x, y)| {
                PathElement::new([(x, y), (x + 14, y)], RGBColor(200, 30, 40).stroke_width(1))
            });
    }
    for (name, colour) in legend(o) {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(190, 190, 190))
        .label_font((FONT, 12))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use crate::view::ViewStep;

    fn step(behaviour: &str, v: f64, first: usize) -> ViewStep {
        ViewStep {
            footprint: None,
            behaviour: behaviour.into(),
            first_frame: first,
            frames: 10,
            target_speed_m_s: Some(v),
        }
    }

    #[test]
    fn transition_windows_are_behaviour_changes_and_off_steady_speeds() {
        let o = Overlay {
            steps: vec![
                step("walk", 1.2, 0),
                step("walk-turn", 1.2, 10),
                step("walk", 1.2, 20),
                step("run", 1.8, 30),
                step("run", 3.1, 40),
                step("run", 3.1, 50),
                step("jump-one-foot", 0.2, 60),
                step("walk", 1.2, 70),
            ],
            ..Overlay::default()
        };
        assert_eq!(
            transition_steps(&o),
            [false, false, false, true, false, false, true, true]
        );
    }
}
