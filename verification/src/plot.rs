//! PNG figures: panels of line, dashed and marker series on linear or logarithmic axes, laid out in a grid.
//!
//! Text is rendered in pure Rust (plotters' `ab_glyph` feature) with DejaVu Sans, read at run time from
//! [`FONT_PATH`].

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::combinators::WithKeyPoints;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::data::float::pretty_print_float;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The font all text is drawn with; Debian ships it in the package `fonts-dejavu-core`.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Size of one panel in pixels.
const PANEL_SIZE: (u32, u32) = (640, 420);

/// Series colours in order (Tableau 10); the eleventh series reuses the first colour.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Line,
    Dashed,
    Markers,
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

/// One set of axes.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(pub String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError(format!("drawing failed: {e}"))
    }
}

/// The drawing area of one panel.
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws the panels in a grid with `columns` columns (each panel about 640x420 px) and writes a PNG.
///
/// Panels fill the grid row by row; with fewer panels than `columns` the grid has only as many columns as
/// panels. Points that are not finite, or not positive on a logarithmic axis, are left out.
pub fn write_png(path: &Path, panels: &[Panel], columns: usize) -> Result<(), PlotError> {
    if panels.is_empty() || columns == 0 {
        return Err(PlotError(format!("cannot lay out {} panels in {columns} columns", panels.len())));
    }
    register_font()?;
    let columns = columns.min(panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (PANEL_SIZE.0 * columns as u32, PANEL_SIZE.1 * rows as u32);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE)?;
    for (area, panel) in root.split_evenly((rows, columns)).iter().zip(panels) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(|e| PlotError(format!("cannot write {}: {e}", path.display())))
}

/// Registers DejaVu Sans as plotters' "sans-serif" font, once per process.
///
/// plotters keeps fonts as `&'static [u8]`, so the file's bytes are leaked (once).
fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bytes = std::fs::read(FONT_PATH).map_err(|e| {
                format!("cannot read the font {FONT_PATH} ({e}); install the Debian package fonts-dejavu-core")
            })?;
            plotters::style::register_font("sans-serif", FontStyle::Normal, Box::leak(bytes.into_boxed_slice()))
                .map_err(|_| format!("{FONT_PATH} is not a usable TrueType font"))
        })
        .clone()
        .map_err(PlotError)
}

/// DejaVu Sans at `size` pixels.
fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size).into_font())
}

/// Draws one panel: axes fitted to its drawable points, or an empty frame saying "no data".
fn draw_panel(area: &Area, panel: &Panel) -> Result<(), PlotError> {
    let drawable =
        |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && (!panel.log_x || x > 0.0) && (!panel.log_y || y > 0.0);
    let series: Vec<Series> = panel
        .series
        .iter()
        .map(|s| Series {
            label: s.label.clone(),
            points: s.points.iter().copied().filter(drawable).collect(),
            style: s.style,
        })
        .collect();
    let points = || series.iter().flat_map(|s| s.points.iter());
    let (Some((x0, x1)), Some((y0, y1))) = (extent(points().map(|p| p.0)), extent(points().map(|p| p.1))) else {
        return draw_empty(area, panel);
    };
    let x = axis_range(x0, x1, panel.log_x);
    let y = axis_range(y0, y1, panel.log_y);
    match (panel.log_x, panel.log_y) {
        (false, false) => draw_chart(area, panel, &series, x, y),
        (true, false) => draw_chart(area, panel, &series, log_axis(x), y),
        (false, true) => draw_chart(area, panel, &series, x, log_axis(y)),
        (true, true) => draw_chart(area, panel, &series, log_axis(x), log_axis(y)),
    }
}

/// Smallest and largest of `values`, or `None` if there are none.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| Some(acc.map_or((v, v), |(lo, hi)| (f64::min(lo, v), f64::max(hi, v)))))
}

/// The axis range for data from `lo` to `hi`, padded by 5 % of the span (of the decades on a log axis).
///
/// A log range spanning less than a decade is widened to the nearest ticks of
/// [`log_axis`] (multiples 1–9 of a power of ten) outside it, so it has at least two.
fn axis_range(lo: f64, hi: f64, log: bool) -> Range<f64> {
    if !log {
        return padded(lo, hi);
    }
    let Range { start, end } = padded(lo.log10(), hi.log10());
    let (mut start, mut end) = (10f64.powf(start), 10f64.powf(end));
    if end < 10.0 * start {
        let below = |v: f64| {
            let decade = 10f64.powf(v.log10().floor());
            (v / decade).floor().max(1.0) * decade
        };
        let above = |v: f64| {
            let decade = 10f64.powf(v.log10().floor());
            (v / decade).ceil() * decade
        };
        (start, end) = (below(start), above(end));
        if end <= start {
            end = above(start * 1.0001);
        }
    }
    start..end
}

/// `lo..hi` widened by 5 % of its span on each side; a single value gets 5 % of itself (or 1 if zero).
fn padded(lo: f64, hi: f64) -> Range<f64> {
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else if lo != 0.0 {
        0.05 * lo.abs()
    } else {
        1.0
    };
    lo - pad..hi + pad
}

/// A log axis over `range` with the ticks of [`log_ticks`].
///
/// plotters' own log ticks leave out values below `f64::EPSILON`, where error norms often lie.
fn log_axis(range: Range<f64>) -> WithKeyPoints<LogCoord<f64>> {
    let ticks = log_ticks(&range);
    range.log_scale().with_key_points(ticks)
}

/// Ticks at powers of ten, at most about eight of them; over fewer than three
/// decades also at 2 and 5 times them, and within less than a decade at every
/// multiple 1–9, so that a short axis still reads.
fn log_ticks(range: &Range<f64>) -> Vec<f64> {
    let (lo, hi) = (range.start.log10(), range.end.log10());
    let multiples: &[f64] = match hi - lo {
        d if d >= 3.0 => &[1.0],
        d if d >= 0.99 => &[1.0, 2.0, 5.0],
        _ => &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
    };
    let (first, last) = if multiples.len() == 1 { (lo.ceil(), hi.floor()) } else { (lo.floor(), hi.ceil()) };
    let (first, last) = (first as i32, last as i32);
    let step = ((last - first) / 8 + 1) as usize;
    let inside = |v: &f64| *v >= range.start * (1.0 - 1e-12) && *v <= range.end * (1.0 + 1e-12);
    (first..=last).step_by(step).flat_map(|e| multiples.iter().map(move |m| m * 10f64.powi(e))).filter(inside).collect()
}

/// Tick label text: scientific notation (`1e-20`) on log axes; on linear axes the shortest readable form,
/// with values within rounding error of zero (relative to the axis `span`) shown as 0.
fn tick_label(value: f64, log: bool, span: f64) -> String {
    if log {
        if (1e-3..1e4).contains(&value.abs()) {
            pretty_print_float(value, true)
        } else {
            format!("{value:.0e}")
        }
    } else if value.abs() < 1e-9 * span {
        "0".to_string()
    } else {
        pretty_print_float(value, true)
    }
}

/// The caption, margins and label areas shared by every panel.
fn chart_builder<'a, 'b>(area: &'a Area<'b>, panel: &Panel) -> ChartBuilder<'a, 'b, BitMapBackend<'b>> {
    let mut builder = ChartBuilder::on(area);
    builder.caption(&panel.title, font(20.0)).margin(12).x_label_area_size(48).y_label_area_size(72);
    builder
}

/// Draws the axes, grid, series and legend of a panel on the axes `x` and `y`.
fn draw_chart<X, Y>(area: &Area, panel: &Panel, series: &[Series], x: X, y: Y) -> Result<(), PlotError>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = chart_builder(area, panel).build_cartesian_2d(x, y)?;
    let (x_span, y_span) = (chart.x_range().end - chart.x_range().start, chart.y_range().end - chart.y_range().start);
    let x_format = |v: &f64| tick_label(*v, panel.log_x, x_span);
    let y_format = |v: &f64| tick_label(*v, panel.log_y, y_span);
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .label_style(font(14.0))
        .axis_desc_style(font(15.0))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()?;
    draw_frame(&chart.plotting_area().strip_coord_spec())?;
    let mut covered = Vec::new();
    for (s, &colour) in series.iter().zip(PALETTE.iter().cycle()) {
        let line = colour.stroke_width(2);
        let marker = colour.filled();
        let pixels: Vec<(i32, i32)> = s.points.iter().map(|p| chart.backend_coord(p)).collect();
        covered.extend(covered_pixels(&pixels, s.style));
        let points = s.points.iter().copied();
        let annotation = match s.style {
            Style::Line => chart.draw_series(LineSeries::new(points, line))?,
            Style::Dashed => chart.draw_series(DashedLineSeries::new(points, 8, 5, line))?,
            Style::Markers => chart.draw_series(points.map(|p| Circle::new(p, 3, marker)))?,
        };
        if !s.label.is_empty() {
            let style = s.style;
            annotation.label(s.label.as_str()).legend(move |(x, y)| match style {
                Style::Line => PathElement::new([(x, y), (x + 24, y)], line).into_dyn(),
                Style::Dashed => DashedPathElement::new([(x, y), (x + 24, y)], 8, 5, line).into_dyn(),
                Style::Markers => Circle::new((x + 12, y), 3, marker).into_dyn(),
            });
        }
    }
    let labels: Vec<&str> = series.iter().map(|s| s.label.as_str()).filter(|l| !l.is_empty()).collect();
    if !labels.is_empty() {
        let legend_font = font(14.0);
        let mut text = MultiLineText::<(i32, i32), &str>::new((0, 0), legend_font.clone());
        labels.into_iter().for_each(|l| text.push_line(l));
        let (w, h) = text.estimate_dimension().map_err(|e| PlotError(format!("cannot lay out the legend: {e}")))?;
        // plotters adds a 30 px column for the samples and a 10 px margin all round.
        let corner = legend_corner(&covered, chart.plotting_area().get_pixel_range(), (w + 50, h + 20));
        chart
            .configure_series_labels()
            .label_font(legend_font)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .position(corner)
            .draw()?;
    }
    Ok(())
}

/// Pixels a series through `points` (in backend pixels) covers: its markers, or every other pixel along its line.
fn covered_pixels(points: &[(i32, i32)], style: Style) -> Vec<(i32, i32)> {
    if style == Style::Markers {
        return points.to_vec();
    }
    let along = points.windows(2).flat_map(|pair| {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        let steps = ((x1 - x0).abs().max((y1 - y0).abs()) / 2).max(1);
        (0..steps).map(move |i| (x0 + (x1 - x0) * i / steps, y0 + (y1 - y0) * i / steps))
    });
    along.chain(points.last().copied()).collect()
}

/// Where a legend of `size` pixels goes: the corner of the plot (pixel ranges `area`) where it hides the fewest
/// `covered` pixels, preferring upper right, then upper left, lower right and lower left on a tie.
fn legend_corner(covered: &[(i32, i32)], area: (Range<i32>, Range<i32>), size: (i32, i32)) -> SeriesLabelPosition {
    use SeriesLabelPosition::{LowerLeft, LowerRight, UpperLeft, UpperRight};
    // plotters keeps the legend 5 px from the frame; 4 px more on each side cover marker radii and line widths.
    let (xs, ys) = area;
    let left = xs.start + 1..xs.start + 9 + size.0;
    let right = xs.end - 9 - size.0..xs.end - 1;
    let top = ys.start + 1..ys.start + 9 + size.1;
    let bottom = ys.end - 9 - size.1..ys.end - 1;
    let hidden =
        |x: &Range<i32>, y: &Range<i32>| covered.iter().filter(|(px, py)| x.contains(px) && y.contains(py)).count();
    [(UpperRight, &right, &top), (UpperLeft, &left, &top), (LowerRight, &right, &bottom), (LowerLeft, &left, &bottom)]
        .into_iter()
        .min_by_key(|(_, x, y)| hidden(x, y))
        .map_or(UpperRight, |(corner, ..)| corner)
}

/// Draws a panel without drawable points: its title, an empty frame and "no data".
fn draw_empty(area: &Area, panel: &Panel) -> Result<(), PlotError> {
    let chart = chart_builder(area, panel).build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    let plot = chart.plotting_area();
    draw_frame(&plot.strip_coord_spec())?;
    plot.draw(&Text::new("no data", (0.5, 0.5), font(18.0).pos(Pos::new(HPos::Center, VPos::Center))))?;
    Ok(())
}

/// Draws a thin black box around the whole of `area`.
fn draw_frame(area: &Area) -> Result<(), PlotError> {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Rectangle::new([(0, 0), (w as i32 - 1, h as i32 - 1)], BLACK.stroke_width(1)))?;
    Ok(())
}

/// A scalar field on a regular grid of cells, for [`write_map_png`].
#[derive(Debug, Clone, PartialEq)]
pub struct MapImage {
    /// `[x_min, x_max, y_min, y_max]` of the whole grid, in `length_unit`.
    pub extent: [f64; 4],
    /// Unit of the axes ("kpc"; empty for dimensionless box coordinates).
    pub length_unit: String,
    pub nx: usize,
    pub ny: usize,
    /// `values[iy * nx + ix]` is cell (ix, iy); row 0 is at `y_min`.
    pub values: Vec<f64>,
    /// Label of the colour bar (quantity and unit).
    pub label: String,
    /// The colour scale's (low, high); `None` fits it to the values (see
    /// [`write_map_png`]). Give it to draw a series of maps on one scale.
    pub range: Option<(f64, f64)>,
}

/// Width of the colour-bar column (bar and tick labels).
const COLOUR_BAR_COLUMN: u32 = 130;
/// Largest dynamic range a fitted colour scale spans: four decades, enough for
/// the arm-interarm contrast of a galaxy map (about 10–100) with room for voids.
const MAX_DECADES: f64 = 4.0;

/// Colour-map anchors from dark to bright (a black-purple-orange-yellow ramp in
/// the spirit of perceptually ordered maps; darker is lower).
const RAMP: [(f64, f64, f64); 7] = [
    (0.0, 0.0, 0.02),
    (0.18, 0.04, 0.37),
    (0.42, 0.08, 0.43),
    (0.68, 0.2, 0.33),
    (0.9, 0.4, 0.12),
    (0.98, 0.68, 0.1),
    (0.99, 0.98, 0.7),
];

/// Colour of `t` in [0, 1] on [`RAMP`], linearly between anchors.
fn ramp_colour(t: f64) -> RGBColor {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let scaled = t * (RAMP.len() - 1) as f64;
    let k = (scaled.floor() as usize).min(RAMP.len() - 2);
    let f = scaled - k as f64;
    let (a, b) = (RAMP[k], RAMP[k + 1]);
    let channel = |x: f64, y: f64| ((x + f * (y - x)) * 255.0).round() as u8;
    RGBColor(channel(a.0, b.0), channel(a.1, b.1), channel(a.2, b.2))
}

/// The colour scale (low, high) of a map: its `range`, or from the largest
/// positive value down to the 1st percentile of the positive values, but at most
/// [`MAX_DECADES`] and at least one decade (so the bar has a power-of-ten tick).
fn colour_range(map: &MapImage) -> Result<(f64, f64), PlotError> {
    if let Some((lo, hi)) = map.range {
        if lo > 0.0 && hi > lo && hi.is_finite() {
            return Ok((lo, hi));
        }
        return Err(PlotError(format!("colour range ({lo}, {hi}) is not positive and increasing")));
    }
    let mut positive: Vec<f64> = map.values.iter().copied().filter(|v| v.is_finite() && *v > 0.0).collect();
    if positive.is_empty() {
        return Ok((0.1, 1.0));
    }
    positive.sort_by(f64::total_cmp);
    let hi = positive[positive.len() - 1];
    let lo = positive[positive.len() / 100].max(hi * 10f64.powf(-MAX_DECADES)).min(hi / 10.0);
    Ok((lo, hi))
}

/// Pixel sizes of a map panel: the square plotting area, the margin around the
/// chart, the tick-label areas left and below, the title band above, and fonts.
#[derive(Debug, Clone, Copy)]
struct MapLayout {
    plot: u32,
    margin: u32,
    y_labels: u32,
    x_labels: u32,
    title: u32,
    title_font: f64,
    label_font: f64,
}

impl MapLayout {
    fn width(&self) -> u32 {
        2 * self.margin + self.y_labels + self.plot
    }

    fn height(&self) -> u32 {
        self.title + 2 * self.margin + self.x_labels + self.plot
    }
}

/// One map per figure.
const SINGLE_MAP: MapLayout =
    MapLayout { plot: 576, margin: 12, y_labels: 60, x_labels: 48, title: 40, title_font: 20.0, label_font: 14.0 };
/// A panel of a montage.
const MONTAGE_MAP: MapLayout =
    MapLayout { plot: 300, margin: 8, y_labels: 44, x_labels: 36, title: 28, title_font: 15.0, label_font: 12.0 };
/// Height of a montage's title band.
const MONTAGE_TITLE: u32 = 44;

/// Draws a map with a logarithmic colour scale and a colour bar, `overlays`
/// (polylines in kpc, drawn in cyan and clipped to the map) over it, axes in kpc
/// with equal scales, and `title` above; writes a PNG of 790 x 688 pixels.
///
/// Values at or below the scale's low end, zero, negative or not finite are drawn
/// in the darkest colour; above the high end in the brightest. Each screen pixel
/// shows the cell under its centre.
pub fn write_map_png(path: &Path, map: &MapImage, overlays: &[Vec<(f64, f64)>], title: &str) -> Result<(), PlotError> {
    check_map(map)?;
    register_font()?;
    let range = colour_range(map)?;
    let size = (SINGLE_MAP.width() + COLOUR_BAR_COLUMN, SINGLE_MAP.height());
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (map_area, bar_area) = root.split_horizontally(SINGLE_MAP.width());
    draw_map(&map_area, map, overlays, title, range, &SINGLE_MAP)?;
    let (_, bar_area) = bar_area.split_vertically(SINGLE_MAP.title);
    draw_colour_bar(&bar_area, range, &map.label, &SINGLE_MAP)?;
    root.present().map_err(|e| PlotError(format!("cannot write {}: {e}", path.display())))
}

/// Draws titled maps in a grid of `columns` columns on one logarithmic colour
/// scale with one colour bar, `overlays` over every map, and `title` above: the
/// side-by-side view of a parameter sweep. The scale is the first map's `range`,
/// or else fitted to all maps' values as [`write_map_png`] fits one.
pub fn write_map_montage_png(
    path: &Path,
    maps: &[(String, MapImage)],
    overlays: &[Vec<(f64, f64)>],
    columns: usize,
    title: &str,
) -> Result<(), PlotError> {
    if maps.is_empty() || columns == 0 {
        return Err(PlotError(format!("cannot lay out {} maps in {columns} columns", maps.len())));
    }
    for (_, map) in maps {
        check_map(map)?;
    }
    register_font()?;
    let range = match maps[0].1.range {
        Some(_) => colour_range(&maps[0].1)?,
        None => colour_range(&MapImage {
            values: maps.iter().flat_map(|(_, m)| m.values.iter().copied()).collect(),
            nx: 1,
            ny: 1,
            ..maps[0].1.clone()
        })?,
    };
    let columns = columns.min(maps.len());
    let rows = maps.len().div_ceil(columns);
    let grid = (MONTAGE_MAP.width() * columns as u32, MONTAGE_MAP.height() * rows as u32);
    let size = (grid.0 + COLOUR_BAR_COLUMN, MONTAGE_TITLE + grid.1);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (title_area, body) = root.split_vertically(MONTAGE_TITLE);
    title_area.draw(&Text::new(
        title.to_string(),
        (size.0 as i32 / 2, MONTAGE_TITLE as i32 / 2),
        font(20.0).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    let (grid_area, bar_area) = body.split_horizontally(grid.0);
    for (area, (panel_title, map)) in grid_area.split_evenly((rows, columns)).iter().zip(maps) {
        draw_map(area, map, overlays, panel_title, range, &MONTAGE_MAP)?;
    }
    let (_, bar_area) = bar_area.split_vertically(MONTAGE_MAP.title);
    let (bar_area, _) = bar_area.split_vertically(MONTAGE_MAP.height() - MONTAGE_MAP.title);
    draw_colour_bar(&bar_area, range, &maps[0].1.label, &MONTAGE_MAP)?;
    root.present().map_err(|e| PlotError(format!("cannot write {}: {e}", path.display())))
}

/// A map's values must fill its grid and its extent must not be empty.
fn check_map(map: &MapImage) -> Result<(), PlotError> {
    let [x_min, x_max, y_min, y_max] = map.extent;
    if map.nx == 0 || map.ny == 0 || map.values.len() != map.nx * map.ny {
        return Err(PlotError(format!("map of {} values is not {} x {}", map.values.len(), map.nx, map.ny)));
    }
    if !(x_max > x_min && y_max > y_min) {
        return Err(PlotError(format!("map extent {:?} is empty", map.extent)));
    }
    Ok(())
}

/// Draws `title` and below it the map on colour scale `(lo, hi)` with axes and
/// overlays, sized by `layout`.
fn draw_map(
    area: &Area,
    map: &MapImage,
    overlays: &[Vec<(f64, f64)>],
    title: &str,
    (lo, hi): (f64, f64),
    layout: &MapLayout,
) -> Result<(), PlotError> {
    let [x_min, x_max, y_min, y_max] = map.extent;
    let (log_lo, log_hi) = (lo.log10(), hi.log10());
    let scale = |v: f64| if v > 0.0 { (v.log10() - log_lo) / (log_hi - log_lo) } else { 0.0 };
    let (title_area, map_area) = area.split_vertically(layout.title);
    let (w, _) = title_area.dim_in_pixel();
    title_area.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, layout.title as i32 / 2),
        font(layout.title_font).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    let mut chart = ChartBuilder::on(&map_area)
        .margin(layout.margin)
        .x_label_area_size(layout.x_labels)
        .y_label_area_size(layout.y_labels)
        .build_cartesian_2d(x_min..x_max, y_min..y_max)?;
    let (x_span, y_span) = (x_max - x_min, y_max - y_min);
    let axis_label = |axis: &str| {
        if map.length_unit.is_empty() {
            axis.to_string()
        } else {
            format!("{axis} ({})", map.length_unit)
        }
    };
    let x_format = |v: &f64| tick_label(*v, false, x_span);
    let y_format = |v: &f64| tick_label(*v, false, y_span);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(axis_label("x"))
        .y_desc(axis_label("y"))
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .label_style(font(layout.label_font))
        .axis_desc_style(font(layout.label_font + 1.0))
        .draw()?;
    let pixels = chart.plotting_area().strip_coord_spec();
    let (w, h) = pixels.dim_in_pixel();
    let (dx, dy) = (x_span / map.nx as f64, y_span / map.ny as f64);
    for py in 0..h {
        let y = y_max - (py as f64 + 0.5) / h as f64 * y_span;
        let iy = (((y - y_min) / dy) as usize).min(map.ny - 1);
        for px in 0..w {
            let x = x_min + (px as f64 + 0.5) / w as f64 * x_span;
            let ix = (((x - x_min) / dx) as usize).min(map.nx - 1);
            pixels.draw_pixel((px as i32, py as i32), &ramp_colour(scale(map.values[iy * map.nx + ix])))?;
        }
    }
    let overlay_style = RGBColor(0, 230, 255).stroke_width(2);
    let inside = |&(x, y): &(f64, f64)| x >= x_min && x <= x_max && y >= y_min && y <= y_max;
    for line in overlays {
        // Consecutive runs of points inside the extent.
        for run in line.split(|p| !inside(p)).filter(|run| run.len() > 1) {
            chart.draw_series(LineSeries::new(run.iter().copied(), overlay_style))?;
        }
    }
    draw_frame(&pixels)
}

/// Draws the colour bar of scale `(lo, hi)` with its label, its top and bottom
/// aligned with a map plotting area of `layout` drawn in an area of the same height.
fn draw_colour_bar(area: &Area, (lo, hi): (f64, f64), label: &str, layout: &MapLayout) -> Result<(), PlotError> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(layout.margin)
        .margin_bottom(layout.margin + layout.x_labels)
        .margin_left(8)
        .margin_right(8)
        .set_label_area_size(LabelAreaPosition::Right, 64)
        .build_cartesian_2d(0.0..1.0, log_axis(lo..hi))?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_label_formatter(&|v: &f64| tick_label(*v, true, 1.0))
        .label_style(font(layout.label_font))
        .axis_desc_style(font(layout.label_font + 1.0))
        .draw()?;
    let strip = bar.plotting_area().strip_coord_spec();
    let (bw, bh) = strip.dim_in_pixel();
    for py in 0..bh {
        let colour = ramp_colour(1.0 - (py as f64 + 0.5) / bh as f64);
        for px in 0..bw {
            strip.draw_pixel((px as i32, py as i32), &colour)?;
        }
    }
    draw_frame(&strip)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Width and height from a PNG's IHDR chunk.
    fn png_size(bytes: &[u8]) -> (u32, u32) {
        let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
        (word(16), word(20))
    }

    fn series(label: &str, style: Style, points: impl IntoIterator<Item = (f64, f64)>) -> Series {
        Series { label: label.to_string(), points: points.into_iter().collect(), style }
    }

    fn panel(title: &str, axes: [&str; 2], log_x: bool, log_y: bool, series: Vec<Series>) -> Panel {
        let [x_label, y_label] = axes.map(str::to_string);
        Panel { title: title.to_string(), x_label, y_label, log_x, log_y, series }
    }

    /// Linear, log-log and semi-log panels with every style, and one panel with nothing drawable.
    fn grid_panels() -> Vec<Panel> {
        let xs: Vec<f64> = (0..=60).map(|i| f64::from(i) * 0.1).collect();
        let hs: Vec<f64> = (0..=8).map(|i| 10f64.powf(-1.0 - 0.25 * f64::from(i))).collect();
        let mut samples: Vec<(f64, f64)> = xs.iter().step_by(4).map(|&x| (x, 0.8 * x.sin())).collect();
        samples.push((f64::NAN, 0.0));
        vec![
            panel(
                "Linear axes",
                ["x", "amplitude"],
                false,
                false,
                vec![
                    series("sin x", Style::Line, xs.iter().map(|&x| (x, x.sin()))),
                    series("cos x", Style::Dashed, xs.iter().map(|&x| (x, x.cos()))),
                    series("samples", Style::Markers, samples),
                ],
            ),
            panel(
                "Convergence (log-log)",
                ["smoothing length h", "L1 error in density"],
                true,
                true,
                vec![
                    series("L1 error", Style::Markers, hs.iter().map(|&h| (h, 3.0 * h * h))),
                    series("second order", Style::Dashed, hs.iter().map(|&h| (h, h * h))),
                    series("round-off", Style::Line, hs.iter().map(|&h| (h, 1e-20 / h))),
                ],
            ),
            panel(
                "Energy drift (log y)",
                ["time t", "relative energy error"],
                false,
                true,
                vec![series(
                    "|dE/E|",
                    Style::Line,
                    xs.iter().map(|&t| (t, 1e-12 * (1.0 + t).powi(6))).chain([(7.0, 0.0)]),
                )],
            ),
            panel(
                "Nothing drawable",
                ["x", "y"],
                true,
                true,
                vec![series("negative", Style::Line, [(1.0, -1.0), (f64::NAN, 2.0)])],
            ),
        ]
    }

    #[test]
    fn writes_a_two_by_two_grid_png() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("grid.png");
        write_png(&path, &grid_panels(), 2).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(png_size(&bytes), (1280, 840));
    }

    #[test]
    fn grid_has_no_more_columns_than_panels() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("one.png");
        write_png(&path, &grid_panels()[..1], 3).unwrap();
        assert_eq!(png_size(&std::fs::read(&path).unwrap()), (640, 420));
    }

    #[test]
    fn rejects_an_empty_layout() {
        let path = Path::new("unused.png");
        assert!(write_png(path, &[], 2).is_err());
        assert!(write_png(path, &grid_panels(), 0).is_err());
    }

    #[test]
    fn log_range_is_padded_and_a_short_one_holds_two_ticks() {
        let r = axis_range(1e-20, 1e-2, true);
        assert!(r.start < 1e-20 && r.end > 1e-2);
        let r = axis_range(2.0, 3.0, true);
        assert_eq!((r.start, r.end), (1.0, 4.0));
        let r = axis_range(0.107, 0.126, true);
        assert!((r.start - 0.1).abs() < 1e-15 && (r.end - 0.2).abs() < 1e-15, "{r:?}");
        assert_eq!(axis_range(0.0, 0.0, false), -1.0..1.0);
    }

    #[test]
    fn a_log_axis_within_a_decade_ticks_every_multiple() {
        let ticks = |lo: f64, hi: f64| log_ticks(&axis_range(lo, hi, true));
        assert_eq!(ticks(0.107, 0.126).len(), 2);
        assert_eq!(ticks(2.0, 9.0).len(), 4);
        assert_eq!(ticks(2.0, 5.0).len(), 6);
        assert_eq!(ticks(1e-3, 0.5).len(), 9);
        assert_eq!(ticks(1e-20, 1e-2).len(), 7);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(1e-20, true, 1.0), "1e-20");
        assert_eq!(tick_label(0.2, true, 1.0), "0.2");
        assert_eq!(tick_label(2.2e-16, false, 2.0), "0");
        assert_eq!(tick_label(0.30000000000000004, false, 2.0), "0.3");
    }
    fn galaxy_like_map() -> MapImage {
        let n = 200;
        let values = (0..n * n)
            .map(|k| {
                let (x, y) =
                    (-4.0 + 8.0 * ((k % n) as f64 + 0.5) / n as f64, -4.0 + 8.0 * ((k / n) as f64 + 0.5) / n as f64);
                let r = (x * x + y * y).sqrt();
                if r > 3.0 {
                    return 0.0;
                }
                let psi = 2.0 * y.atan2(x) + 2.0 * (r / 0.9).ln() / 10f64.to_radians().tan();
                0.03 * (2.5 * psi.cos()).exp()
            })
            .collect();
        MapImage {
            extent: [-4.0, 4.0, -4.0, 4.0],
            length_unit: "kpc".to_string(),
            nx: n,
            ny: n,
            values,
            label: "surface density".to_string(),
            range: None,
        }
    }

    #[test]
    fn writes_a_map_png_with_overlays() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("map.png");
        let spiral: Vec<(f64, f64)> = (0..200)
            .map(|k| {
                let r = 0.3 + 0.03 * k as f64;
                let phi = -(r / 0.9f64).ln() / 10f64.to_radians().tan();
                (r * phi.cos(), r * phi.sin())
            })
            .collect();
        write_map_png(&path, &galaxy_like_map(), &[spiral], "Synthetic spiral").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(png_size(&bytes), (790, 688));
    }

    #[test]
    fn writes_a_montage_of_maps_on_one_scale() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("montage.png");
        let maps: Vec<(String, MapImage)> = (0..5)
            .map(|k| {
                let mut map = galaxy_like_map();
                map.values.iter_mut().for_each(|v| *v *= 1.0 + k as f64);
                (format!("case {k}"), map)
            })
            .collect();
        write_map_montage_png(&path, &maps, &[], 3, "Five maps").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let panel = (MONTAGE_MAP.width(), MONTAGE_MAP.height());
        assert_eq!(png_size(&bytes), (3 * panel.0 + COLOUR_BAR_COLUMN, MONTAGE_TITLE + 2 * panel.1));
        assert!(write_map_montage_png(&path, &[], &[], 3, "none").is_err());
        let mut bad = maps.clone();
        bad[1].1.values.pop();
        let e = write_map_montage_png(&path, &bad, &[], 3, "bad").unwrap_err();
        assert!(e.to_string().contains("is not"), "{e}");
    }

    #[test]
    fn map_colour_scale_is_clamped_and_checked() {
        let mut map = galaxy_like_map();
        let (lo, hi) = colour_range(&map).unwrap();
        assert!(hi / lo <= 1e4 * (1.0 + 1e-12) && hi / lo >= 10.0, "{lo} {hi}");
        map.range = Some((1.0, 0.5));
        assert!(colour_range(&map).is_err());
        map.values.pop();
        assert!(write_map_png(Path::new("unused.png"), &map, &[], "bad").is_err());
        assert_eq!(ramp_colour(0.0), RGBColor(0, 0, 5));
        assert_eq!(ramp_colour(f64::NAN), ramp_colour(0.0));
        assert_eq!(ramp_colour(2.0), ramp_colour(1.0));
    }
}
