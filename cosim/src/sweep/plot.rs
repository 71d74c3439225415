//! Pictures of a sweep's output (`cosim plot-sweep`), as PNG and SVG: a heat map of a
//! metric over two varied parameters (the mean over the runs of a cell, e.g. its seeds),
//! a line plot over one parameter (the mean, the min-to-max spread of the Monte Carlo
//! runs, and every run as a dot), or a histogram over every run. Marked runs (by default
//! those stopped early: a fallen robot) are crossed out in the heat map and drawn red.

use super::output::{Columns, SweepTable};
use crate::error::{Result, file_error, system};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Which picture.
pub enum Chart {
    HeatMap { x: String, y: String },
    Line { x: String },
    Histogram,
}

/// The sorted distinct finite values of a column.
fn levels(values: &[f64]) -> Vec<f64> {
    let mut levels: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    levels
}

/// The runs grouped by their value of `x` (and `y`): per group, the metric's values and
/// whether a run of it is marked.
#[derive(Debug, PartialEq)]
pub struct Groups {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// `[ix * ys.len() + iy]`: the finite metric values of the group.
    pub values: Vec<Vec<f64>>,
    /// Whether the run of each of those values is marked.
    pub runs_marked: Vec<Vec<bool>>,
    /// Whether any run of the group is marked.
    pub marked: Vec<bool>,
}

impl Groups {
    pub fn new(x: &[f64], y: Option<&[f64]>, metric: &[f64], marked: &[bool]) -> Groups {
        let xs = levels(x);
        let ys = y.map_or(vec![0.0], levels);
        let mut groups = Groups {
            values: vec![Vec::new(); xs.len() * ys.len()],
            runs_marked: vec![Vec::new(); xs.len() * ys.len()],
            marked: vec![false; xs.len() * ys.len()],
            xs,
            ys,
        };
        for run in 0..metric.len() {
            // By bisection: a random design has as many levels as runs (quadratic otherwise).
            let find = |levels: &[f64], v: f64| {
                v.is_finite()
                    .then(|| levels.binary_search_by(|l| l.partial_cmp(&v).expect("finite")).ok())
                    .flatten()
            };
            let (Some(ix), Some(iy)) = (find(&groups.xs, x[run]), find(&groups.ys, y.map_or(0.0, |y| y[run]))) else {
                continue;
            };
            let cell = ix * groups.ys.len() + iy;
            if metric[run].is_finite() {
                groups.values[cell].push(metric[run]);
                groups.runs_marked[cell].push(marked[run]);
            }
            groups.marked[cell] |= marked[run];
        }
        groups
    }

    fn mean(&self, cell: usize) -> Option<f64> {
        let values = &self.values[cell];
        (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
    }
}

/// Draws `chart` of `metric` from a sweep CSV into `<stem>.png` and `<stem>.svg`.
pub fn plot_sweep(
    csv: &Path,
    metric: &str,
    chart: &Chart,
    mark: Option<&str>,
    stem: &Path,
) -> Result<(PathBuf, PathBuf)> {
    let table = SweepTable::read(csv)?;
    let values = table.require(metric, csv)?;
    let (mark, mark_column) = match mark {
        Some(Columns::STOPPED_AT) => (Mark::StoppedEarly, Some(table.require(Columns::STOPPED_AT, csv)?)),
        Some(name) => (Mark::NotZero(name.to_string()), Some(table.require(name, csv)?)),
        None => (Mark::StoppedEarly, table.column(Columns::STOPPED_AT)),
    };
    let marked: Vec<bool> = match mark_column {
        Some(column) => column.iter().map(|&v| mark.holds(v)).collect(),
        None => vec![false; values.len()],
    };
    let figure = match chart {
        Chart::HeatMap { x, y } => Figure {
            groups: Groups::new(table.require(x, csv)?, Some(table.require(y, csv)?), values, &marked),
            labels: Labels::new(x, y, metric, mark),
            kind: FigureKind::HeatMap,
        },
        Chart::Line { x } => Figure {
            groups: Groups::new(table.require(x, csv)?, None, values, &marked),
            labels: Labels::new(x, "", metric, mark),
            kind: FigureKind::Line,
        },
        Chart::Histogram => Figure {
            groups: Groups::new(&vec![0.0; values.len()], None, values, &marked),
            labels: Labels::new(metric, "", "runs", mark),
            kind: FigureKind::Histogram(histogram(values, &marked)),
        },
    };
    if figure.groups.values.iter().all(Vec::is_empty) {
        return Err(system(format!(
            "{}: metric '{metric}' has no value in any run",
            csv.display()
        )));
    }
    let (png, svg) = (stem.with_extension("png"), stem.with_extension("svg"));
    crate::plot::font_ready();
    let size = (900u32, 640u32);
    figure
        .draw(SVGBackend::new(&svg, size).into_drawing_area())
        .map_err(|m| file_error(&svg, m))?;
    let mut pixels = vec![255u8; (size.0 * size.1 * 3) as usize];
    figure
        .draw(BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area())
        .map_err(|m| file_error(&png, m))?;
    crate::plot::write_png(&pixels, size, &png)?;
    Ok((png, svg))
}

/// The runs a plot marks.
enum Mark {
    /// Those with a stop time (the default: a fallen robot).
    StoppedEarly,
    /// Those whose value in the named column is a number other than 0.
    NotZero(String),
}

impl Mark {
    /// Whether a run with `value` in the mark's column is marked.
    fn holds(&self, value: f64) -> bool {
        value.is_finite() && (matches!(self, Mark::StoppedEarly) || value != 0.0)
    }

    /// What a mark means, as a caption says it.
    fn meaning(&self) -> String {
        match self {
            Mark::StoppedEarly => "stopped early".into(),
            Mark::NotZero(column) => format!("with {column} not 0"),
        }
    }
}

/// One bar of a histogram.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bin {
    lower: f64,
    width: f64,
    runs: usize,
    marked: usize,
}

/// 30 bins over the finite values.
fn histogram(values: &[f64], marked: &[bool]) -> Vec<Bin> {
    let finite = levels(values);
    let (lo, hi) = match (finite.first(), finite.last()) {
        (Some(lo), Some(hi)) if hi > lo => (*lo, *hi),
        (Some(x), _) => (x - 0.5, x + 0.5),
        _ => return Vec::new(),
    };
    let width = (hi - lo) / 30.0;
    let bin = |i: usize| Bin {
        lower: lo + i as f64 * width,
        width,
        runs: 0,
        marked: 0,
    };
    let mut bins: Vec<Bin> = (0..30).map(bin).collect();
    for (value, marked) in values.iter().zip(marked).filter(|(v, _)| v.is_finite()) {
        let bin = &mut bins[(((value - lo) / width) as usize).min(29)];
        bin.runs += 1;
        bin.marked += usize::from(*marked);
    }
    bins
}

enum FigureKind {
    HeatMap,
    Line,
    Histogram(Vec<Bin>),
}

struct Figure {
    groups: Groups,
    labels: Labels,
    kind: FigureKind,
}

/// What the axes, the caption and the colour bar name.
struct Labels {
    x: String,
    y: String,
    metric: String,
    mark: Mark,
}

impl Labels {
    fn new(x: &str, y: &str, metric: &str, mark: Mark) -> Labels {
        Labels {
            x: x.into(),
            y: y.into(),
            metric: metric.into(),
            mark,
        }
    }
}

/// A line plot's point: the mean of the runs at one x and their spread.
struct Spread {
    x: f64,
    min: f64,
    mean: f64,
    max: f64,
}

/// A colour on a viridis-like ramp, `u` from 0 to 1.
fn ramp(u: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let scaled = u.clamp(0.0, 1.0) * 4.0;
    let i = (scaled as usize).min(3);
    let f = scaled - i as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A level's label on a category axis: four significant digits, no trailing zeros.
fn level_label(levels: &[f64], position: f64) -> String {
    let index = position.round();
    if (position - index).abs() > 1e-6 || index < 0.0 || index as usize >= levels.len() {
        return String::new();
    }
    let value = levels[index as usize];
    // In f64: the exponent of 0 is -inf, which as an integer would overflow the subtraction.
    let decimals = (3.0 - value.abs().log10().floor()).clamp(0.0, 12.0) as usize;
    let text = format!("{value:.decimals$}");
    match text.contains('.') {
        true => text.trim_end_matches('0').trim_end_matches('.').to_string(),
        false => text,
    }
}

type Drawn = std::result::Result<(), String>;

impl Figure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Drawn {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        match &self.kind {
            FigureKind::HeatMap => self.heat_map(&root)?,
            FigureKind::Line => self.line(&root)?,
            FigureKind::Histogram(bins) => self.histogram(&root, bins)?,
        }
        root.present().map_err(err)
    }

    fn heat_map<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (map, bar) = root.split_horizontally(770);
        let g = &self.groups;
        let means: Vec<Option<f64>> = (0..g.values.len()).map(|cell| g.mean(cell)).collect();
        let (lo, hi) = means
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
        let span = if hi > lo { hi - lo } else { 1.0 };
        let (nx, ny) = (g.xs.len() as f64, g.ys.len() as f64);
        let mut chart = captioned_chart(
            &map,
            format!(
                "{} (mean per cell); X: a run {} ({} of {} cells)",
                self.labels.metric,
                self.labels.mark.meaning(),
                g.marked.iter().filter(|m| **m).count(),
                g.marked.len()
            ),
            70,
            -0.5..nx - 0.5,
            -0.5..ny - 0.5,
        )
        .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.labels.x)
            .y_desc(&self.labels.y)
            .x_labels(g.xs.len().min(12))
            .y_labels(g.ys.len().min(12))
            .x_label_formatter(&|p| level_label(&g.xs, *p))
            .y_label_formatter(&|p| level_label(&g.ys, *p))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        let cells = (0..g.xs.len()).flat_map(|ix| (0..g.ys.len()).map(move |iy| (ix, iy)));
        chart
            .draw_series(cells.clone().map(|(ix, iy)| {
                let color = means[ix * g.ys.len() + iy].map_or(RGBColor(200, 200, 200), |m| ramp((m - lo) / span));
                let (x, y) = (ix as f64, iy as f64);
                Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], color.filled())
            }))
            .map_err(err)?;
        let crosses = cells.filter(|(ix, iy)| g.marked[ix * g.ys.len() + iy]);
        chart
            .draw_series(crosses.flat_map(|(ix, iy)| {
                let (x, y, r) = (ix as f64, iy as f64, 0.3);
                [
                    PathElement::new(vec![(x - r, y - r), (x + r, y + r)], RED.stroke_width(2)),
                    PathElement::new(vec![(x - r, y + r), (x + r, y - r)], RED.stroke_width(2)),
                ]
            }))
            .map_err(err)?;
        color_bar(&bar, lo, hi).map_err(err)
    }

    fn line<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let g = &self.groups;
        let spread: Vec<Spread> = (0..g.xs.len())
            .filter_map(|ix| {
                let v = &g.values[ix];
                let mean = g.mean(ix)?;
                let (min, max) = v
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
                Some(Spread {
                    x: g.xs[ix],
                    min,
                    mean,
                    max,
                })
            })
            .collect();
        let (lo, hi) = spread.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s.min), b.max(s.max))
        });
        let pad = if hi > lo { (hi - lo) * 0.05 } else { 1.0 };
        let (x0, x1) = (g.xs[0], g.xs[g.xs.len() - 1]);
        let xpad = if x1 > x0 { 0.0 } else { 1.0 };
        let caption = format!(
            "{}: mean and min to max per value; red: runs {}",
            self.labels.metric,
            self.labels.mark.meaning()
        );
        let (x, y) = (x0 - xpad..x1 + xpad, lo - pad..hi + pad);
        let mut chart = self.framed(root, caption, &self.labels.metric, 70, x, y).map_err(err)?;
        let band: Vec<(f64, f64)> = spread
            .iter()
            .map(|s| (s.x, s.max))
            .chain(spread.iter().rev().map(|s| (s.x, s.min)))
            .collect();
        chart
            .draw_series([Polygon::new(band, BLUE.mix(0.15).filled())])
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                spread.iter().map(|s| (s.x, s.mean)),
                BLUE.stroke_width(2),
            ))
            .map_err(err)?;
        let dots = (0..g.xs.len()).flat_map(|ix| g.values[ix].iter().zip(&g.runs_marked[ix]).map(move |v| (ix, v)));
        chart
            .draw_series(dots.map(|(ix, (v, marked))| {
                let color = if *marked { RED } else { BLACK };
                Circle::new((g.xs[ix], *v), 2, color.mix(0.5).filled())
            }))
            .map_err(err)?;
        Ok(())
    }

    /// The frame of the line plot and the histogram: `caption` above, the sweep's x along
    /// the bottom and `y_desc` up the side (`y_label_width` wide), over `x` and `y`.
    fn framed<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        caption: String,
        y_desc: &str,
        y_label_width: u32,
        x: std::ops::Range<f64>,
        y: std::ops::Range<f64>,
    ) -> std::result::Result<Frame<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
        let mut chart = captioned_chart(area, caption, y_label_width, x, y)?;
        chart
            .configure_mesh()
            .x_desc(&self.labels.x)
            .y_desc(y_desc)
            .label_style(("sans-serif", 12))
            .draw()?;
        Ok(chart)
    }

    fn histogram<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, bins: &[Bin]) -> Drawn {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let top = bins.iter().map(|b| b.runs).max().unwrap_or(1).max(1) as f64;
        let last = bins[bins.len() - 1];
        let (x0, x1) = (bins[0].lower, last.lower + last.width);
        let runs: usize = bins.iter().map(|b| b.runs).sum();
        let marked: usize = bins.iter().map(|b| b.marked).sum();
        let caption = format!(
            "{} over {runs} runs; red: the {marked} runs {}",
            self.labels.x,
            self.labels.mark.meaning()
        );
        let mut chart = self
            .framed(root, caption, "runs", 60, x0..x1, 0.0..top * 1.05)
            .map_err(err)?;
        let bars = bins.iter().flat_map(|b| {
            let (x, w) = (b.lower, b.width);
            [
                Rectangle::new([(x, 0.0), (x + w, b.runs as f64)], BLUE.mix(0.6).filled()),
                Rectangle::new([(x, 0.0), (x + w, b.marked as f64)], RED.mix(0.8).filled()),
            ]
        });
        chart.draw_series(bars).map_err(err)?;
        Ok(())
    }
}

/// The coordinates of the sweep's figures: numbers on both axes.
type Frame<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The frame of the sweep's heat map, line plot and histogram on `area`: `caption` above,
/// the axes' label areas (the y axis's `y_label_width` wide), over `x` and `y`.
fn captioned_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: String,
    y_label_width: u32,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> std::result::Result<Frame<'_, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(y_label_width)
        .build_cartesian_2d(x, y)
}

fn color_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lo: f64,
    hi: f64,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(50)
        .margin_left(10)
        .set_label_area_size(LabelAreaPosition::Right, 80)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 12))
        .draw()?;
    let steps = 64;
    chart.draw_series((0..steps).map(|i| {
        let (a, b) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
        let value = |u: f64| lo + (hi - lo) * u;
        Rectangle::new([(0.0, value(a)), (1.0, value(b))], ramp((a + b) / 2.0).filled())
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_group_by_their_values_and_a_cell_is_marked_if_one_of_its_runs_is() {
        let x = [1.0, 1.0, 2.0, 2.0, 1.0, 2.0];
        let y = [5.0, 6.0, 5.0, 6.0, 5.0, 6.0];
        let metric = [0.1, 0.2, 0.3, f64::NAN, 0.5, 0.6];
        let marked = [false, false, false, true, false, false];
        let groups = Groups::new(&x, Some(&y), &metric, &marked);
        assert_eq!(
            (groups.xs.as_slice(), groups.ys.as_slice()),
            (&[1.0, 2.0][..], &[5.0, 6.0][..])
        );
        assert_eq!(groups.values, [vec![0.1, 0.5], vec![0.2], vec![0.3], vec![0.6]]);
        assert_eq!(groups.marked, [false, false, false, true]);
        assert_eq!(
            groups.runs_marked[3],
            [false],
            "the marked run has no value; the other is not marked"
        );
        assert_eq!(groups.mean(0), Some((0.1 + 0.5) / 2.0));
    }

    #[test]
    fn axis_labels_keep_four_significant_digits() {
        let levels = [-1154.5454545454545, 0.0, 0.038, 0.19999999999999998, 12000.0];
        let labels: Vec<String> = (0..5).map(|i| level_label(&levels, i as f64)).collect();
        assert_eq!(labels, ["-1155", "0", "0.038", "0.2", "12000"]);
        assert_eq!(level_label(&levels, 0.5), "", "between two levels: no label");
        // 0 alone: its exponent is -inf, which overflowed the subtraction in a debug build.
        let labels: Vec<String> = [0.0, -0.0, 1e-300].iter().map(|&v| level_label(&[v], 0.0)).collect();
        assert_eq!(labels, ["0", "-0", "0"]);
    }

    #[test]
    fn a_line_over_as_many_levels_as_runs_has_a_group_per_run() {
        // A random design: every run has an x of its own (as many levels as runs).
        let x: Vec<f64> = (0..200_000).map(|i| f64::from(i) * 0.37).collect();
        let metric: Vec<f64> = x.iter().map(|v| v.sin()).collect();
        let groups = Groups::new(&x, None, &metric, &vec![false; x.len()]);
        assert_eq!(groups.values.len(), x.len());
        assert!(groups.values.iter().zip(&metric).all(|(v, m)| v == &[*m]));
    }

    #[test]
    fn a_histogram_counts_every_finite_value_once() {
        let values: Vec<f64> = (0..100).map(f64::from).chain([f64::NAN]).collect();
        let marked: Vec<bool> = (0..101).map(|i| i % 10 == 0).collect();
        let bins = histogram(&values, &marked);
        assert_eq!(bins.len(), 30);
        assert_eq!(bins.iter().map(|b| b.runs).sum::<usize>(), 100);
        assert_eq!(bins.iter().map(|b| b.marked).sum::<usize>(), 10);
        assert_eq!((bins[0].runs, bins[29].runs), (4, 4), "{bins:?}");
        assert_eq!(bins[0].lower, 0.0);
        assert!(
            (bins[29].lower + bins[29].width - 99.0).abs() < 1e-12,
            "the last bin ends at the largest value"
        );
    }
}
