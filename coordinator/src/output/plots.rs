//! PNG plots of the force and probe histories (plotters, bitmap backend, DejaVu Sans embedded
//! so that no system font is needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The embedded font is a valid TTF; if registering ever failed, plotting would report
        // the missing font as an error below instead of panicking.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// One line of a plot.
pub struct Series<'a> {
    /// Legend label.
    pub label: String,
    /// (x, y) points.
    pub points: &'a [(f64, f64)],
    /// Draw as markers instead of a line (for experimental data).
    pub markers: bool,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Width of the plot itself, px (the legend comes to its right).
const PLOT_WIDTH: u32 = 1000;
/// Height of the image, px.
const PLOT_HEIGHT: u32 = 600;
/// Height of one legend entry, px.
const LEGEND_LINE: i32 = 24;
/// Longest legend label drawn, characters (longer ones are cut with `…`).
const LEGEND_CHARS: usize = 40;

/// Draws the series into a PNG: a 1000 × 600 plot with axis labels and, to its right, outside
/// the plot area so that it never covers the data, a legend of the series (as many as fit in
/// the height; the rest are counted).
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
) -> Result<(), String> {
    register_font();
    let finite = |v: &f64| v.is_finite();
    // The time axis spans the lines (the runs); reference markers beyond them (an experiment
    // recorded for longer than the run) are left out rather than squeezing the run's data.
    let has_lines = series.iter().any(|s| !s.markers);
    let xs = series
        .iter()
        .filter(|s| !has_lines || !s.markers)
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .filter(finite);
    let (x0, x1) = bounds(xs);
    let inside = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite() && p.0 >= x0 && p.0 <= x1;
    let ys = series
        .iter()
        .flat_map(|s| s.points.iter().filter(|p| inside(p)).map(|p| p.1));
    let (y0, y1) = bounds(ys);
    let labels: Vec<String> = series.iter().map(|s| legend_text(&s.label)).collect();
    let legend_width = legend_width(&labels);
    let root =
        BitMapBackend::new(path, (PLOT_WIDTH + legend_width, PLOT_HEIGHT)).into_drawing_area();
    let e = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (plot_area, legend_area) = root.split_horizontally(PLOT_WIDTH);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(95)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    let (x_ticks, y_ticks) = (|v: &f64| tick(*v, x0, x1), |v: &f64| tick(*v, y0, y1));
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|x| e(&x))?;
    for (i, s) in series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let points = s.points.iter().copied().filter(inside);
        if s.markers {
            chart
                .draw_series(points.map(|p| Circle::new(p, 4, color.filled())))
                .map_err(|x| e(&x))?;
        } else {
            // A line of few points (a sweep) also shows its points.
            if s.points.len() <= 20 {
                let vertices = s.points.iter().copied().filter(inside);
                chart
                    .draw_series(vertices.map(|p| Circle::new(p, 4, color.filled())))
                    .map_err(|x| e(&x))?;
            }
            // Lines wider than one pixel are drawn past the chart (up to the image edge) at
            // steep segments by plotters' bitmap backend (plotters-rs/plotters issue #549, open),
            // so a dense history (a pressure spike) is drawn one pixel wide.
            let width = if s.points.len() <= 20 { 2 } else { 1 };
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(width)))
                .map_err(|x| e(&x))?;
        }
    }
    draw_legend(&legend_area, series, &labels).map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))
}

/// A tick label on an axis from `lo` to `hi`: with enough decimals to tell ten ticks apart, or
/// in exponent form (three digits) for values below 1e-3 or from 1e5 up.
fn tick(v: f64, lo: f64, hi: f64) -> String {
    let span = (hi - lo).abs();
    let magnitude = lo.abs().max(hi.abs());
    if !(span > 0.0 && span.is_finite()) {
        return format!("{v}");
    }
    if !(1e-3..1e5).contains(&magnitude) {
        return format!("{v:.2e}");
    }
    let decimals = (-(span / 10.0).log10()).ceil().clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// A label as the legend shows it (cut after [`LEGEND_CHARS`] characters).
fn legend_text(label: &str) -> String {
    if label.chars().count() > LEGEND_CHARS {
        let cut: String = label.chars().take(LEGEND_CHARS - 1).collect();
        cut + "…"
    } else {
        label.to_string()
    }
}

/// Width of the legend column, px: room for the longest label (about 9 px a character at
/// 16 px) after the sample line; none without series.
fn legend_width(labels: &[String]) -> u32 {
    if labels.is_empty() {
        return 0;
    }
    let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    (50 + 9 * longest).clamp(120, 50 + 9 * LEGEND_CHARS as u32)
}

/// The legend, one entry a line from the top of the plot area down: a sample of the line (or
/// marker) and the label; entries beyond the image height are counted in a last line.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    series: &[Series<'_>],
    labels: &[String],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let top = 60;
    let fit = ((PLOT_HEIGHT as i32 - top - 40) / LEGEND_LINE).max(1) as usize;
    let shown = if series.len() > fit { fit - 1 } else { fit };
    for (i, (s, label)) in series.iter().zip(labels).take(shown).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let y = top + LEGEND_LINE * i as i32;
        if s.markers {
            area.draw(&Circle::new((20, y), 4, color.filled()))?;
        } else {
            area.draw(&PathElement::new(
                vec![(6, y), (34, y)],
                color.stroke_width(2),
            ))?;
        }
        area.draw(&Text::new(label.clone(), (42, y - 9), ("sans-serif", 16)))?;
    }
    if series.len() > shown {
        let y = top + LEGEND_LINE * shown as i32;
        area.draw(&Text::new(
            format!("… and {} more", series.len() - shown),
            (42, y - 9),
            ("sans-serif", 16),
        ))?;
    }
    Ok(())
}

/// Axis range of the values with a 5 % margin (a unit range around a constant).
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * (1.0 + lo.abs()) {
        return (lo - 0.5 - lo.abs() * 0.05, hi + 0.5 + hi.abs() * 0.05);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// What a side-view image shows.
pub struct SideView<'a> {
    /// Title.
    pub title: String,
    /// Horizontal (x) and vertical (z) ranges, m.
    pub x_range: (f64, f64),
    /// Vertical range, m.
    pub z_range: (f64, f64),
    /// Speed mapped to the top of the colour scale, m/s.
    pub speed_scale: f64,
    /// Particle diameter, m (sets the dot size).
    pub particle_diameter_m: f64,
    /// Fluid particles.
    pub particles: &'a [protocol::wire::ParticleRecord],
    /// Beam elements.
    pub beams: &'a [protocol::wire::BeamRecord],
}

/// Draws particles (x–z side view, coloured by speed, viridis) and beam elements (grey; plastic
/// hinge orange; fractured member red; drawn with their section width, slightly transparent: an
/// unresolved member does not displace the fluid) into a PNG.
pub fn side_view(path: &Path, v: &SideView<'_>) -> Result<(), String> {
    use plotters::style::colors::colormaps::ViridisRGB;
    use protocol::wire::{BEAM_MEMBER_FRACTURED, BEAM_PLASTIC_HINGE};
    register_font();
    let e = |x: &dyn std::fmt::Display| format!("{}: {x}", path.display());
    let (w_m, h_m) = (v.x_range.1 - v.x_range.0, v.z_range.1 - v.z_range.0);
    let width = 1200u32;
    let height = ((f64::from(width) - 100.0) * h_m / w_m + 120.0).clamp(200.0, 1600.0) as u32;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&v.title, ("sans-serif", 24))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(v.x_range.0..v.x_range.1, v.z_range.0..v.z_range.1)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("z (m)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    let px_per_m = (f64::from(width) - 100.0) / w_m;
    let radius = ((0.5 * px_per_m * v.particle_diameter_m).round() as i32).clamp(1, 8);
    let mut order: Vec<usize> = (0..v.particles.len()).collect();
    // back to front in y, so the nearer particles are drawn last
    order.sort_by(|a, b| v.particles[*a].position_m[1].total_cmp(&v.particles[*b].position_m[1]));
    chart
        .draw_series(order.iter().map(|&i| {
            let p = &v.particles[i];
            let s = p.velocity_m_s.iter().map(|c| c * c).sum::<f64>().sqrt();
            let c = ViridisRGB::get_color((s / v.speed_scale).clamp(0.0, 1.0));
            Circle::new((p.position_m[0], p.position_m[2]), radius, c.filled())
        }))
        .map_err(|x| e(&x))?;
    for b in v.beams {
        let color = if b.flags & BEAM_MEMBER_FRACTURED != 0 {
            RGBColor(214, 39, 40)
        } else if b.flags & BEAM_PLASTIC_HINGE != 0 {
            RGBColor(255, 127, 14)
        } else {
            RGBColor(60, 60, 60)
        };
        let stroke = ((b.section_size_m[0] * px_per_m).round() as u32).clamp(2, 60);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(b.x0_m[0], b.x0_m[2]), (b.x1_m[0], b.x1_m[2])],
                color.mix(0.75).stroke_width(stroke),
            )))
            .map_err(|x| e(&x))?;
    }
    root.draw(&Text::new(
        format!("colour: |v| from 0 to {:.2} m/s", v.speed_scale),
        (70, (height - 18) as i32),
        ("sans-serif", 14),
    ))
    .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_tell_the_ticks_apart() {
        assert_eq!(tick(90.0, 0.0, 95.0), "90");
        assert_eq!(tick(0.5, 0.0, 1.0), "0.5");
        assert_eq!(tick(2.0e-5, 0.0, 3.4e-5), "2.00e-5");
        assert_eq!(tick(2.5e6, 0.0, 3e6), "2.50e6");
        assert_eq!(tick(0.012, 0.01, 0.014), "0.0120");
    }

    #[test]
    fn writes_a_png_with_text() {
        let path = std::env::temp_dir().join(format!("cosim-plot-{}.png", std::process::id()));
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|i| (i as f64 * 0.01, (i as f64 * 0.2).sin()))
            .collect();
        line_plot(
            &path,
            "test",
            "time (s)",
            "force (N)",
            &[Series {
                label: "a".into(),
                points: &pts,
                markers: false,
            }],
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // the legend is a column to the right of the 1000 px plot, not over the data
        let width = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
        assert_eq!(width, PLOT_WIDTH + legend_width(&["a".to_string()]));
        assert!(width > PLOT_WIDTH);
        let _ = std::fs::remove_file(&path);
    }
}
