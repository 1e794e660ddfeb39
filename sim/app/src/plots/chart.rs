//! A figure of line charts in a grid of panels, with one legend, common axes, event marks
//! (vertical) and limits (horizontal): every time-history plot is one of these, described as
//! data and drawn on any plotters backend (PNG and SVG from the same description).

use super::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Pixels of a subtitle line in the figure's header.
const SUBTITLE_LINE: u32 = 23;
pub const TITLE_SIZE: u32 = 28;
pub const TEXT_SIZE: u32 = 17;
const CAPTION_SIZE: u32 = 21;
pub const GREY: RGBColor = RGBColor(110, 110, 110);
pub const LIMIT_RED: RGBColor = RGBColor(200, 30, 30);

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub colour: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

/// A vertical event line (e.g. where the wheel enters the curve).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub t: f64,
    pub label: String,
}

/// A horizontal reference value (e.g. Nadal's limit).
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub value: f64,
    pub label: String,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    pub title: String,
    pub lines: Vec<Line>,
    pub marks: Vec<Mark>,
    pub levels: Vec<Level>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub colour: RGBColor,
    pub dashed: bool,
}

/// A grid of panels filled row by row, `columns` wide.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub size: (u32, u32),
    pub title: String,
    pub subtitle: String,
    pub legend: Vec<LegendEntry>,
    pub columns: usize,
    pub panels: Vec<Panel>,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    /// One y range for every panel (the comparison figures), or each its own (the overview,
    /// whose panels show different quantities).
    pub shared_y: bool,
    /// The y label of each panel when not shared.
    pub y_labels: Vec<String>,
}

impl Drawing for Grid {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(text)?;
        let (header, body) = root.split_vertically(header_height(&self.subtitle));
        draw_header(&header, &self.title, &self.subtitle, &self.legend)?;
        let rows = self.panels.len().div_ceil(self.columns.max(1));
        let areas = body.split_evenly((rows.max(1), self.columns.max(1)));
        let shared = y_range(self.panels.iter());
        for (k, (area, panel)) in areas.iter().zip(&self.panels).enumerate() {
            let y = if self.shared_y {
                shared
            } else {
                y_range(std::iter::once(panel))
            };
            let y_label = match self.y_labels.get(k) {
                Some(label) if !self.shared_y => label,
                _ => &self.y_label,
            };
            draw_panel(area, panel, self.x_range, y, &self.x_label, y_label)?;
        }
        Ok(())
    }
}

pub fn text<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing: {e:?}")
}

/// Pixels of the header above the panels: the title, the subtitle's lines (`\n` separates
/// them) and the legend.
pub fn header_height(subtitle: &str) -> u32 {
    70 + SUBTITLE_LINE * subtitle.lines().count() as u32
}

/// Title, subtitle (its lines) and the legend below them, on the left.
pub fn draw_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    legend: &[LegendEntry],
) -> Result<(), String> {
    let style = |size: u32| ("sans-serif", size).into_font().color(&BLACK);
    area.draw(&Text::new(title.to_string(), (16, 10), style(TITLE_SIZE)))
        .map_err(text)?;
    let mut y = 44;
    for line in subtitle.lines() {
        area.draw(&Text::new(
            line.to_string(),
            (16, y),
            ("sans-serif", TEXT_SIZE).into_font().color(&GREY),
        ))
        .map_err(text)?;
        y += SUBTITLE_LINE as i32;
    }
    let mut x = 16;
    let y = y + 9;
    for entry in legend {
        let stroke = entry.colour.stroke_width(3);
        if entry.dashed {
            for k in 0..3 {
                area.draw(&PathElement::new(
                    vec![(x + 12 * k, y), (x + 12 * k + 7, y)],
                    stroke,
                ))
                .map_err(text)?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + 32, y)], stroke))
                .map_err(text)?;
        }
        area.draw(&Text::new(
            entry.label.clone(),
            (x + 40, y - 9),
            style(TEXT_SIZE),
        ))
        .map_err(text)?;
        x += 40 + text_width(&entry.label, TEXT_SIZE) + 36;
    }
    Ok(())
}

/// The width of a text in pixels, estimated (0.56 em a character in DejaVu Sans).
pub fn text_width(s: &str, size: u32) -> i32 {
    (s.chars().count() as f64 * 0.56 * size as f64).round() as i32
}

/// The range of every line, level and zero, with a margin; never empty.
fn y_range<'a>(panels: impl Iterator<Item = &'a Panel>) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for p in panels {
        for (_, v) in p.lines.iter().flat_map(|l| &l.points) {
            if v.is_finite() {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
        }
        for l in &p.levels {
            lo = lo.min(l.value);
            hi = hi.max(l.value);
        }
    }
    if hi - lo <= 0.0 {
        return (-1.0, 1.0);
    }
    let margin = 0.06 * (hi - lo);
    (lo - margin, hi + margin)
}

/// Tick labels with as many decimals as the tick spacing needs.
fn tick_label(v: f64, span: f64) -> String {
    let step = span / 10.0;
    let decimals = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".to_string()
    } else {
        s
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    x_label: &str,
    y_label: &str,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", CAPTION_SIZE))
        .margin_left(10)
        .margin_right(22)
        .margin_top(6)
        .margin_bottom(6)
        .x_label_area_size(44)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(text)?;
    let (x_span, y_span) = (x1 - x0, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", TEXT_SIZE))
        .x_label_formatter(&|v| tick_label(*v, x_span))
        .y_label_formatter(&|v| tick_label(*v, y_span))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(text)?;
    let small = ("sans-serif", TEXT_SIZE - 2).into_font().color(&GREY);
    for m in &panel.marks {
        if m.t < x0 || m.t > x1 {
            continue;
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(m.t, y0), (m.t, y1)],
                6,
                5,
                GREY.stroke_width(1),
            ))
            .map_err(text)?;
        chart
            .draw_series(std::iter::once(Text::new(
                m.label.clone(),
                (m.t + 0.01 * x_span, y1 - 0.02 * y_span),
                small.clone(),
            )))
            .map_err(text)?;
    }
    // Above its line, from the left.
    let red = ("sans-serif", TEXT_SIZE - 2)
        .into_font()
        .color(&LIMIT_RED)
        .pos(Pos::new(HPos::Left, VPos::Bottom));
    for l in &panel.levels {
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, l.value), (x1, l.value)],
                8,
                5,
                LIMIT_RED.stroke_width(2),
            ))
            .map_err(text)?;
        chart
            .draw_series(std::iter::once(Text::new(
                l.label.clone(),
                (x0 + 0.02 * x_span, l.value + 0.01 * y_span),
                red.clone(),
            )))
            .map_err(text)?;
    }
    for line in &panel.lines {
        let style = line.colour.stroke_width(2);
        if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(line.points.clone(), 7, 5, style))
                .map_err(text)?;
        } else {
            chart
                .draw_series(LineSeries::new(line.points.clone(), style))
                .map_err(text)?;
        }
    }
    Ok(())
}

/// At most `2 buckets` points of (t, v) keeping each bucket's smallest and largest value in time
/// order, so that peaks survive (a plain stride would drop them).
pub fn decimate(t: &[f64], v: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(v.len());
    if n <= 2 * buckets {
        return t.iter().copied().zip(v.iter().copied()).take(n).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets + 1);
    for b in 0..buckets {
        let (from, to) = (
            b * n / buckets,
            ((b + 1) * n / buckets).max(b * n / buckets + 1),
        );
        let (mut lo, mut hi) = (from, from);
        for i in from..to {
            if v[i] < v[lo] {
                lo = i;
            }
            if v[i] > v[hi] {
                hi = i;
            }
        }
        let (a, b) = (lo.min(hi), lo.max(hi));
        out.push((t[a], v[a]));
        if b != a {
            out.push((t[b], v[b]));
        }
    }
    if let (Some(&last), Some(&(tl, _))) = (t.get(n - 1), out.last())
        && tl != last
    {
        out.push((last, v[n - 1]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_peaks_and_ends() {
        let t: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        let mut v: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        v[4321] = 50.0;
        v[7777] = -40.0;
        let d = decimate(&t, &v, 600);
        assert!(d.len() <= 1201, "{}", d.len());
        assert!(d.contains(&(t[4321], 50.0)) && d.contains(&(t[7777], -40.0)));
        assert_eq!(d.first(), Some(&(0.0, 0.0)));
        assert_eq!(d.last().map(|p| p.0), Some(t[9999]));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        // Short series are kept whole.
        assert_eq!(decimate(&t[..100], &v[..100], 600).len(), 100);
    }

    #[test]
    fn ranges_and_ticks() {
        let panel = |values: &[f64]| Panel {
            lines: vec![Line {
                colour: BLACK,
                points: values.iter().map(|v| (0.0, *v)).collect(),
                dashed: false,
            }],
            ..Default::default()
        };
        // Zero is always in the range, with a 6 % margin.
        let (lo, hi) = y_range([panel(&[10.0, 60.0])].iter());
        assert!((lo + 3.6).abs() < 1e-12 && (hi - 63.6).abs() < 1e-12);
        assert_eq!(y_range([panel(&[0.0])].iter()), (-1.0, 1.0));
        assert_eq!(tick_label(12.4, 60.0), "12");
        assert_eq!(tick_label(0.026, 0.5), "0.03");
        assert_eq!(tick_label(-0.0001, 0.5), "0");
    }
}
