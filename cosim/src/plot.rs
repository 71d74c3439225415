//! Plots of a results CSV: one panel per group of columns, written as SVG and PNG.
//! Text in the PNG uses DejaVu Sans embedded from the `dejavu` crate (no system fonts).

use crate::csv::Table;
use crate::error::{Result, file_error, system};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A panel: a title and the columns drawn in it.
pub struct Panel {
    pub title: String,
    pub columns: Vec<String>,
}

/// One panel per column (except `time`), at most `limit`: the columns `cosim plot --vars`
/// names.
pub fn panels_per_column(table: &Table, wanted: &[String], limit: usize) -> Vec<Panel> {
    table
        .names
        .iter()
        .skip(1)
        .filter(|n| wanted.contains(n))
        .take(limit)
        .map(|n| Panel {
            title: n.clone(),
            columns: vec![n.clone()],
        })
        .collect()
}

/// The panels a reader looks at first in a robot run (`--panels main`): tilt true and
/// estimated, position and reference, command, voltage, IR counts. None when the CSV has
/// no plant (`INSTANCE.theta` and `INSTANCE.p`), as for any other system.
pub fn main_panels(table: &Table) -> Option<Vec<Panel>> {
    let plant = crate::view::instance_with(table, &["theta", "p"], None)?;
    let controller = crate::view::instance_with(table, &["motor_command"], Some(plant)).unwrap_or("controller");
    let first = |instance: &str, names: &[&str]| {
        names
            .iter()
            .map(|n| format!("{instance}.{n}"))
            .find(|c| table.column(c).is_some())
    };
    let wanted: [(&str, Vec<Option<String>>); 5] = [
        (
            "tilt θ [rad]",
            vec![
                first(plant, &["theta"]),
                first(controller, &["tilt_estimate", "tilt_angle"]),
            ],
        ),
        (
            "position p [m]",
            vec![first(plant, &["p"]), first(controller, &["reference_position"])],
        ),
        (
            "motor command [VEX counts]",
            vec![first(controller, &["motor_command"])],
        ),
        ("motor voltage [V]", vec![first(plant, &["motor_voltage"])]),
        (
            "IR sensors [ADC counts]",
            ["ir_front_left", "ir_front_right", "ir_back_left", "ir_back_right"]
                .iter()
                .map(|n| first(plant, &[n]))
                .collect(),
        ),
    ];
    let panels = wanted.into_iter().map(|(title, columns)| Panel {
        title: title.to_string(),
        columns: columns.into_iter().flatten().collect(),
    });
    Some(panels.filter(|p| !p.columns.is_empty()).collect())
}

/// Every column (`--panels all`), one quantity per panel: columns share a panel when
/// they have the same instance, unit and first word (`ir_front_left` … `ir_back_right`,
/// `tilt_angle` and `tilt_estimate`), never only because their unit is the same;
/// `units[i]` is the unit of `table.names[i]`, when known.
pub fn panels_per_quantity(table: &Table, units: &[(String, Option<String>)]) -> Vec<Panel> {
    let mut panels: Vec<(String, Panel)> = Vec::new();
    for (name, unit) in units {
        if table.column(name).is_none() {
            continue;
        }
        let (instance, variable) = name.split_once('.').unwrap_or(("", name));
        let stem = variable.split('_').next().unwrap_or(variable);
        let unit = unit.as_deref().map_or(String::new(), |u| format!(" [{u}]"));
        let key = format!("{instance}.{stem}{unit}");
        match panels.iter_mut().find(|(k, _)| *k == key) {
            Some((_, panel)) => panel.columns.push(name.clone()),
            None => panels.push((
                key.clone(),
                Panel {
                    title: format!("{instance}.{stem}*{unit}"),
                    columns: vec![name.clone()],
                },
            )),
        }
    }
    let mut panels: Vec<Panel> = panels.into_iter().map(|(_, panel)| panel).collect();
    for panel in panels.iter_mut().filter(|p| p.columns.len() == 1) {
        let unit = panel.title.split_once(" [").map(|(_, u)| format!(" [{u}"));
        panel.title = format!("{}{}", panel.columns[0], unit.unwrap_or_default());
    }
    panels
}

/// The columns whose every value is the same (flags that never flip, an integral that
/// stays 0): listed under the plot with their value instead of a flat panel.
pub fn constant_columns(table: &Table) -> Vec<(String, f64)> {
    table
        .names
        .iter()
        .zip(&table.columns)
        .skip(1)
        .filter(|(_, values)| values.windows(2).all(|w| w[0].to_bits() == w[1].to_bits()))
        .filter_map(|(name, values)| Some((name.clone(), *values.first()?)))
        .collect()
}

/// Registers the bundled font as "sans-serif" once (every plot of the kit draws with it).
pub fn font_ready() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// The finite values' range, widened when it is empty or a single value.
fn value_range(series: &[(&String, &[f64])]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, values) in series {
        for value in values.iter().filter(|v| v.is_finite()) {
            lo = lo.min(*value);
            hi = hi.max(*value);
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    if hi - lo < 1e-12 {
        (lo, hi) = (lo - 1.0, hi + 1.0);
    }
    (lo, hi)
}

/// Panel size in pixels, the legend's share of its width, a line of the constants' table.
const WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 260;
const LEGEND_WIDTH: u32 = 220;
const TABLE_LINE: u32 = 18;
/// Constants listed per line of the table under the panels.
const PER_LINE: usize = 3;

/// Line colours: the first series (the truth) wide, the others narrow on top of it.
const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// A tick's label with the digits the axis's span needs, and "0" for a rounded zero
/// (never "-0.0").
fn tick_label(value: f64, span: f64) -> String {
    let digits = (1 - span.log10().floor() as i32).clamp(0, 9) as usize;
    let text = format!("{value:.digits$}");
    match text.parse::<f64>() {
        // -0.0 is 0.0 to a pattern.
        Ok(0.0) => "0".to_string(),
        _ => text,
    }
}

/// One panel: its chart on the left, its legend on the right, outside the data.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    time: &[f64],
    series: &[(&String, &[f64])],
    title: &str,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (chart_area, legend) = area.split_horizontally(WIDTH - LEGEND_WIDTH);
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(1.0),
    );
    let (lo, hi) = value_range(series);
    let pad = (hi - lo) * 0.05;
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1.max(t0 + 1e-12), (lo - pad)..(hi + pad))?;
    let (time_span, value_span) = (t1 - t0, hi - lo + 2.0 * pad);
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .x_label_formatter(&|t| tick_label(*t, time_span))
        .y_label_formatter(&|v| tick_label(*v, value_span))
        .label_style(("sans-serif", 12))
        .draw()?;
    for (position, (_, values)) in series.iter().enumerate() {
        let colour = COLOURS[position % COLOURS.len()];
        let width = if position == 0 { 2 } else { 1 };
        let points = time
            .iter()
            .copied()
            .zip(values.iter().copied())
            .filter(|(_, v)| v.is_finite());
        chart.draw_series(LineSeries::new(points, colour.stroke_width(width)))?;
    }
    for (position, (name, _)) in series.iter().enumerate() {
        let y = 40 + 20 * position as i32;
        let colour = COLOURS[position % COLOURS.len()];
        legend.draw(&PathElement::new(vec![(4, y), (28, y)], colour.stroke_width(3)))?;
        legend.draw(&Text::new(name.to_string(), (34, y - 7), ("sans-serif", 13)))?;
    }
    Ok(())
}

/// The table under the panels: each constant column and its value.
fn draw_constants<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    constants: &[(String, f64)],
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = ("sans-serif", 13);
    area.draw(&Text::new("Constant over the run (no panel):", (12, 6), style))?;
    for (line, chunk) in constants.chunks(PER_LINE).enumerate() {
        for (slot, (name, value)) in chunk.iter().enumerate() {
            let at = (12 + slot as i32 * 330, 6 + TABLE_LINE as i32 * (line as i32 + 1));
            area.draw(&Text::new(format!("{name} = {value}"), at, style))?;
        }
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    table: &Table,
    panels: &[Panel],
    constants: &[(String, f64)],
) -> std::result::Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (panel_area, table_area) = root.split_vertically(PANEL_HEIGHT * panels.len() as u32);
    let areas = panel_area.split_evenly((panels.len().max(1), 1));
    for (panel, area) in panels.iter().zip(areas) {
        let series: Vec<(&String, &[f64])> = panel
            .columns
            .iter()
            .filter_map(|c| table.column(c).map(|v| (c, v)))
            .collect();
        draw_panel(&area, &table.columns[0], &series, &panel.title).map_err(err)?;
    }
    if !constants.is_empty() {
        draw_constants(&table_area, constants).map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Writes `<stem>.svg` and `<stem>.png` beside each other: the panels' columns that
/// change, and the table of `constants` (a constant column of a panel has no line).
pub fn plot(table: &Table, panels: &[Panel], constants: &[(String, f64)], svg: &Path, png: &Path) -> Result<()> {
    let changing: Vec<Panel> = panels
        .iter()
        .map(|p| Panel {
            title: p.title.clone(),
            columns: p
                .columns
                .iter()
                .filter(|c| !constants.iter().any(|(n, _)| n == *c))
                .cloned()
                .collect(),
        })
        .filter(|p| !p.columns.is_empty())
        .collect();
    if changing.is_empty() && constants.is_empty() {
        return Err(system("nothing to plot: no column matched"));
    }
    font_ready();
    let table_height = match constants.len() {
        0 => 0,
        n => TABLE_LINE * (n.div_ceil(PER_LINE) as u32 + 1) + 12,
    };
    let (width, height) = (WIDTH, (PANEL_HEIGHT * changing.len() as u32 + table_height).max(120));
    let fail = |file: &Path, message: String| file_error(file, message);
    draw(
        SVGBackend::new(svg, (width, height)).into_drawing_area(),
        table,
        &changing,
        constants,
    )
    .map_err(|m| fail(svg, m))?;
    let mut pixels = vec![255u8; (width * height * 3) as usize];
    draw(
        BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area(),
        table,
        &changing,
        constants,
    )
    .map_err(|m| fail(png, m))?;
    write_png(&pixels, (width, height), png)
}

/// Writes RGB pixels (what `BitMapBackend::with_buffer` drew) as a PNG file.
pub fn write_png(pixels: &[u8], (width, height): (u32, u32), png: &Path) -> Result<()> {
    let fail = |file: &Path, message: String| file_error(file, message);
    let file = std::fs::File::create(png).map_err(|e| fail(png, e.to_string()))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // Mostly white with thin lines: the best compression and filters keep it small.
    encoder.set_compression(png::Compression::Best);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header().map_err(|e| fail(png, e.to_string()))?;
    writer.write_image_data(pixels).map_err(|e| fail(png, e.to_string()))?;
    Ok(())
}
