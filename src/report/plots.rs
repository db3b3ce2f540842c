//! The report's charts, drawn by `plotters` into SVG strings that the page inlines: overlaid
//! histograms, scatter plots, horizontal bar charts (plain and stacked). Text is left to the
//! browser's fonts, so no font files are needed.

use crate::error::{Error, Result};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// Chart size in pixels.
pub const SIZE: (u32, u32) = (560, 340);

/// A series' colour.
pub type Colour = (u8, u8, u8);

/// dynadog's synthetic data.
pub const SYNTHETIC: Colour = (31, 119, 180);
/// The reference (placement prior, real photos).
pub const REFERENCE: Colour = (230, 120, 20);
/// Channel colours.
pub const CHANNELS: [Colour; 3] = [(214, 39, 40), (44, 160, 44), (31, 119, 180)];

fn rgb(c: Colour) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn err(e: impl std::fmt::Display) -> Error {
    Error::msg(format!("cannot draw a chart: {e}"))
}

/// One histogram to overlay: bin counts over shared bins.
pub struct Hist<'a> {
    /// Legend text.
    pub name: String,
    /// Line colour.
    pub colour: Colour,
    /// Counts per bin.
    pub counts: &'a [u64],
    /// Dashed (a reference) or solid.
    pub dashed: bool,
}

/// Histograms over `bins` equal bins of [lo, hi], drawn as densities (each integrates to 1) so
/// that sets of different sizes compare; with `log_x`, the bins are equal in log space, the
/// axis is logarithmic and the density is per unit of ln x.
pub fn histograms(title: &str, x_label: &str, lo: f64, hi: f64, log_x: bool, series: &[Hist]) -> Result<String> {
    if log_x {
        draw_histograms(title, x_label, (lo..hi).log_scale(), (lo.ln(), hi.ln()), f64::exp, series)
    } else {
        draw_histograms(title, x_label, lo..hi, (lo, hi), |x| x, series)
    }
}

/// [`histograms`] on axis `x`; bins are equal in the coordinate `t` over `t_range`, and
/// `to_x` maps t to the axis value.
fn draw_histograms<X>(
    title: &str,
    x_label: &str,
    x: X,
    t_range: (f64, f64),
    to_x: impl Fn(f64) -> f64,
    series: &[Hist],
) -> Result<String>
where
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
{
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let bins = series.first().map(|s| s.counts.len()).unwrap_or(1).max(1);
        let (a, b) = t_range;
        let width = (b - a) / bins as f64;
        let density = |s: &Hist| -> Vec<f64> {
            let n: u64 = s.counts.iter().sum();
            s.counts.iter().map(|&c| if n == 0 { 0.0 } else { c as f64 / n as f64 / width }).collect()
        };
        let top = series.iter().flat_map(&density).fold(0.0f64, f64::max).max(1e-9) * 1.08;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(x, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("density")
            .x_label_formatter(&|v| format_number(*v))
            .y_label_formatter(&|v| format_number(*v))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for s in series {
            let d = density(s);
            let mut pts = vec![(to_x(a), 0.0)];
            for (i, v) in d.iter().enumerate() {
                pts.push((to_x(a + i as f64 * width), *v));
                pts.push((to_x(a + (i + 1) as f64 * width), *v));
            }
            pts.push((to_x(b), 0.0));
            let colour = rgb(s.colour);
            let style = colour.stroke_width(2);
            if s.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, style)).map_err(err)?
            } else {
                chart.draw_series(AreaSeries::new(pts, 0.0, colour.mix(0.18)).border_style(style)).map_err(err)?
            }
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// A set of points for [`image_scatter`].
pub struct Points<'a> {
    /// Legend text.
    pub name: String,
    /// Colour.
    pub colour: Colour,
    /// (x, y) pairs.
    pub xy: &'a [(f64, f64)],
}

/// Points in the unit square of the image (x right, y down, as in the image).
pub fn image_scatter(title: &str, series: &[Points]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (SIZE.0, SIZE.1 + 40)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..1.0f64, 1.0..0.0f64)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("box centre x / image width")
            .y_desc("centre y / image height")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for s in series {
            let c = rgb(s.colour);
            let alpha = (200.0 / (s.xy.len() as f64 + 1.0)).clamp(0.12, 0.8);
            chart
                .draw_series(s.xy.iter().map(|&(x, y)| Circle::new((x, y), 2, c.mix(alpha).filled())))
                .map_err(err)?
                .label(s.name.as_str())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Horizontal bars, one per label from the top down, each split into segments of `stacks[i]`
/// (fractions or counts) coloured as `segments` (the page prints the legend: a legend inside
/// the plot would hide bars).
pub fn stacked_bars(
    title: &str,
    x_label: &str,
    labels: &[String],
    stacks: &[Vec<f64>],
    segments: &[Colour],
) -> Result<String> {
    let rows = labels.len().max(1);
    let height = (70 + 16 * rows as u32).max(180);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (SIZE.0, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let top = stacks.iter().map(|s| s.iter().sum::<f64>()).fold(0.0f64, f64::max).max(1e-9);
        let longest = labels.iter().map(|l| l.len()).max().unwrap_or(4) as u32;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size((longest * 7 + 12).min(220))
            .build_cartesian_2d(0.0..top * 1.02, -0.5..rows as f64 - 0.5)
            .map_err(err)?;
        // Row i is drawn at y = rows - 1 - i, so the first label is at the top.
        let label_of = |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[labels.len() - 1 - i as usize].clone()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_labels(rows * 2 + 1)
            .y_label_formatter(&label_of)
            .y_label_style(("sans-serif", 11))
            .x_label_formatter(&|v| format_number(*v))
            .disable_y_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (k, colour) in segments.iter().enumerate() {
            let c = rgb(*colour);
            let bars = stacks.iter().enumerate().map(|(i, s)| {
                let start: f64 = s[..k].iter().sum();
                let y = (rows - 1 - i) as f64;
                Rectangle::new([(start, y - 0.38), (start + s[k], y + 0.38)], c.filled())
            });
            chart.draw_series(bars).map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// A short label for an axis value.
fn format_number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if a >= 1000.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}").trim_end_matches(".0").to_string()
    } else if a >= 0.1 {
        format!("{v:.2}").trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.3}").trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn charts_are_svg_with_their_text() {
        let a = [1u64, 4, 9, 4, 1];
        let b = [2u64, 3, 5, 3, 2];
        let svg = histograms(
            "Box size",
            "size",
            0.0,
            1.0,
            false,
            &[
                Hist { name: "dynadog".into(), colour: SYNTHETIC, counts: &a, dashed: false },
                Hist { name: "prior".into(), colour: REFERENCE, counts: &b, dashed: true },
            ],
        )
        .unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("Box size") && svg.contains("prior"), "{svg}");
        let xy = [(0.2, 0.3), (0.5, 0.5)];
        let svg = image_scatter("Centres", &[Points { name: "dynadog".into(), colour: SYNTHETIC, xy: &xy }]).unwrap();
        assert!(svg.contains("<circle"));
        let svg = stacked_bars(
            "Visibility",
            "fraction",
            &["nose".into(), "tail".into()],
            &[vec![0.5, 0.3, 0.2], vec![0.1, 0.1, 0.8]],
            &[SYNTHETIC, REFERENCE, (150, 150, 150)],
        )
        .unwrap();
        assert!(svg.contains("nose") && svg.contains("<rect"));
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(format_number(0.25), "0.25");
        assert_eq!(format_number(12.0), "12");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(2500.0), "2500");
    }
}
