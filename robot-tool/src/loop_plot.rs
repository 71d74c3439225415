//! The Bode and Nyquist plots of `robot analyze`, as PNG and SVG, drawn with the plotting
//! stack of `cosim` (plotters, its font, its PNG writer).

use crate::analysis::Analysis;
use nalgebra::Complex;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

type Drawn = Result<(), String>;

/// Writes `<stem>.png` and `<stem>.svg`: Bode magnitude and phase on the left, Nyquist on
/// the right.
pub fn write(analysis: &Analysis, stem: &Path) -> Result<(PathBuf, PathBuf), String> {
    let (png, svg) = (stem.with_extension("png"), stem.with_extension("svg"));
    cosim::plot::font_ready();
    let size = (1200u32, 600u32);
    draw(analysis, SVGBackend::new(&svg, size).into_drawing_area()).map_err(|e| format!("{}: {e}", svg.display()))?;
    let mut pixels = vec![255u8; (size.0 * size.1 * 3) as usize];
    draw(
        analysis,
        BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area(),
    )
    .map_err(|e| format!("{}: {e}", png.display()))?;
    cosim::plot::write_png(&pixels, size, &png).map_err(|e| e.to_string())?;
    Ok((png, svg))
}

fn draw<DB: DrawingBackend>(analysis: &Analysis, root: DrawingArea<DB, Shift>) -> Drawn {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (bode, nyquist) = root.split_horizontally(640);
    let (magnitude, phase) = bode.split_vertically(300);
    let f = &analysis.frequencies;
    let decibels: Vec<f64> = analysis.response.iter().map(|l| 20.0 * l.norm().log10()).collect();
    let degrees = unwrapped_phase(&analysis.response);
    let range = f[0]..f[f.len() - 1];
    bode_panel(
        &magnitude,
        "|L| (dB)",
        range.clone(),
        f,
        &decibels,
        0.0,
        &gain_frequencies(analysis),
    )?;
    let phase_marks: Vec<f64> = analysis.margins.phase().iter().map(|c| c.frequency).collect();
    let reference = degrees.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // The phase is unwrapped: the −180° + 360k line just below its highest value.
    let line = -180.0 + 360.0 * ((reference + 180.0) / 360.0).floor();
    bode_panel(&phase, "arg L (°)", range, f, &degrees, line, &phase_marks)?;
    nyquist_panel(&nyquist, &analysis.response)?;
    root.present().map_err(err)
}

/// Where the reported gain margins are read (the −180° crossings at the nulls of a hold's
/// average, with |L| near 0, are left unmarked).
fn gain_frequencies(analysis: &Analysis) -> Vec<f64> {
    let m = &analysis.margins;
    [m.gain_lower(), m.gain_upper()]
        .iter()
        .flatten()
        .map(|c| c.frequency)
        .collect()
}

/// The phase in degrees, continuous along the frequency grid.
fn unwrapped_phase(response: &[Complex<f64>]) -> Vec<f64> {
    let mut previous: Option<f64> = None;
    response
        .iter()
        .map(|l| {
            let mut angle = l.arg().to_degrees();
            if let Some(before) = previous {
                angle += 360.0 * ((before - angle) / 360.0).round();
            }
            previous = Some(angle);
            angle
        })
        .collect()
}

fn finite_range(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if lo < hi { (lo, hi) } else { (lo - 1.0, lo + 1.0) }
}

/// One Bode panel over a log frequency axis, with a dashed reference line and the crossings marked.
fn bode_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    range: std::ops::Range<f64>,
    frequencies: &[f64],
    values: &[f64],
    reference: f64,
    marks: &[f64],
) -> Drawn {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (lo, hi) = finite_range(values);
    let (lo, hi) = (lo.min(reference), hi.max(reference));
    let pad = (hi - lo) * 0.05;
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(range.log_scale(), lo - pad..hi + pad)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("frequency (Hz)")
        .y_desc(label)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    let points = frequencies
        .iter()
        .copied()
        .zip(values.iter().copied())
        .filter(|(_, v)| v.is_finite());
    chart
        .draw_series(LineSeries::new(points, BLUE.stroke_width(2)))
        .map_err(err)?;
    let (f0, f1) = (frequencies[0], frequencies[frequencies.len() - 1]);
    chart
        .draw_series(DashedLineSeries::new(
            [(f0, reference), (f1, reference)],
            6,
            4,
            BLACK.into(),
        ))
        .map_err(err)?;
    for &f in marks {
        chart
            .draw_series(LineSeries::new([(f, lo - pad), (f, hi + pad)], RED.mix(0.6)))
            .map_err(err)?;
    }
    Ok(())
}

/// The Nyquist plot near −1 (the square |Re L|, |Im L| ≤ 2.5 shown), with −1 marked and the unit circle.
fn nyquist_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, response: &[Complex<f64>]) -> Drawn {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let limit = 2.5;
    let mut chart = ChartBuilder::on(area)
        .caption("Nyquist: L(jω), ω > 0 (solid), ω < 0 (dashed)", ("sans-serif", 14))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(-limit..limit, -limit..limit)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("Re L")
        .y_desc("Im L")
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    let circle = (0..=100).map(|i| {
        let a = std::f64::consts::TAU * f64::from(i) / 100.0;
        (a.cos(), a.sin())
    });
    chart
        .draw_series(DashedLineSeries::new(circle, 4, 4, BLACK.mix(0.4).into()))
        .map_err(err)?;
    // Pieces inside the window: a curve that leaves it (near an integrator) is cut there.
    let inside = |l: &Complex<f64>| l.re.abs() <= limit && l.im.abs() <= limit;
    for piece in response.split(|l| !inside(l)).filter(|p| p.len() > 1) {
        chart
            .draw_series(LineSeries::new(
                piece.iter().map(|l| (l.re, l.im)),
                BLUE.stroke_width(2),
            ))
            .map_err(err)?;
        chart
            .draw_series(DashedLineSeries::new(
                piece.iter().map(|l| (l.re, -l.im)),
                6,
                4,
                BLUE.mix(0.5).into(),
            ))
            .map_err(err)?;
    }
    chart
        .draw_series([Cross::new((-1.0, 0.0), 6, RED.stroke_width(2))])
        .map_err(err)?;
    Ok(())
}
