//! `bladesim reproduce --figures DIR`: each figure of `sim_core::figures` as a PNG (plotters,
//! the font shipped in `assets/fonts`) and a CSV, and an `index.md` listing ours next to what
//! the thesis shows, and the figures that cannot be made and why.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;

use anyhow::{Context as _, anyhow};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use sim_core::figures::{Figure, FigureError, NOT_MADE, Panel};

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`): plotters'
/// text needs a font, and the machines have no guaranteed system font.
const FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
/// Pixel size of one panel.
const PANEL_PX: (u32, u32) = (1000, 380);

/// What was written for one figure.
#[derive(Debug, serde::Serialize)]
pub struct Written {
    /// The thesis's number.
    pub id: String,
    /// The PNG's file name in the directory.
    pub png: String,
    /// The CSV's file name.
    pub csv: String,
    /// The key numbers of ours.
    pub ours: String,
}

fn file_stem(id: &str) -> String {
    format!("fig-{}", id.replace('.', "-"))
}

/// Checks that `dir` is (or can be made) a folder this process can write into, by creating
/// it and a probe file there; the error names the flag and the path.
pub fn check_writable(dir: &Path) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!("--figures {}: is a file, not a folder", dir.display());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--figures {}: cannot create the folder", dir.display()))?;
    let probe = dir.join(".bladesim-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("--figures {}: cannot write into the folder", dir.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

/// Writes every figure of `figs` into `dir` (created if missing) with `index.md`; a figure
/// that failed is listed in the index with its error.
pub fn write_all(dir: &Path, figs: &[Result<Figure, FigureError>]) -> anyhow::Result<Vec<Written>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    // Registering twice is harmless; the first registration wins.
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow!("the shipped font assets/fonts/DejaVuSans.ttf does not load"))?;
    let mut written = Vec::new();
    let mut index = String::from(
        "# The thesis's figures, made by the model\n\n\
         Written by `bladesim reproduce --figures DIR` from `sim_core::figures`. The thesis's plots \
         are not preserved as data, so \"thesis\" is what its text and tables say. Each figure has \
         a PNG and a CSV (`panel,series,x,y`).\n\n\
         | Figure | Thesis caption | The thesis shows | Ours | Files |\n|---|---|---|---|---|\n",
    );
    for f in figs {
        match f {
            Ok(fig) => {
                let stem = file_stem(fig.id);
                let (png, csv) = (format!("{stem}.png"), format!("{stem}.csv"));
                draw(fig, &dir.join(&png))?;
                std::fs::write(dir.join(&csv), csv_of(fig))
                    .with_context(|| format!("writing {csv}"))?;
                // a `|` inside a cell (|Delta_m|) would split the Markdown table
                let cell = |t: &str| t.replace('|', "\\|");
                let _ = writeln!(
                    index,
                    "| {} | {} | {} | {} | [png]({png}), [csv]({csv}) |",
                    fig.id,
                    cell(fig.caption),
                    cell(fig.thesis_shows),
                    cell(&fig.ours)
                );
                written.push(Written {
                    id: fig.id.to_owned(),
                    png,
                    csv,
                    ours: fig.ours.clone(),
                });
            }
            Err(e) => {
                let _ = writeln!(index, "| - | - | - | not made: {e} | - |");
            }
        }
    }
    index.push_str("\n## Figures the model cannot make\n\n| Figures | Why |\n|---|---|\n");
    for (ids, why) in NOT_MADE {
        let _ = writeln!(index, "| {ids} | {why} |");
    }
    std::fs::write(dir.join("index.md"), index).context("writing index.md")?;
    Ok(written)
}

/// The figure's data as CSV, one row per point: `panel,series,x,y`.
pub fn csv_of(fig: &Figure) -> String {
    let mut s = String::from("panel,series,x,y\n");
    let quote = |t: &str| format!("\"{}\"", t.replace('"', "'"));
    for p in &fig.panels {
        for ser in &p.series {
            for (x, y) in ser.x.iter().zip(&ser.y) {
                let _ = writeln!(s, "{},{},{x},{y}", quote(&p.title), quote(&ser.name));
            }
        }
    }
    s
}

fn draw(fig: &Figure, path: &Path) -> anyhow::Result<()> {
    let n = fig.panels.len().max(1);
    let root =
        BitMapBackend::new(path, (PANEL_PX.0, PANEL_PX.1 * n as u32 + 40)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing figure {}: {e}", fig.id);
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (head, body) = root.split_vertically(40);
    head.draw_text(
        &format!(
            "Figure {} (ours): {}",
            fig.id,
            sim_core::figures::short_caption(fig.caption, 110)
        ),
        &("sans-serif", 18).into_font().color(&BLACK),
        (10, 12),
    )
    .map_err(|e| err(&e))?;
    for (area, p) in body.split_evenly((n, 1)).iter().zip(&fig.panels) {
        let (x, y) = ranges(p);
        if p.log_x && x.start > 0.0 {
            draw_panel(area, p, x.log_scale(), y).map_err(|e| err(&e))?;
        } else {
            draw_panel(area, p, x, y).map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The data's x and y ranges (finite values; dB floors kept within 160 dB of the top).
fn ranges(p: &Panel) -> (Range<f64>, Range<f64>) {
    if p.bars {
        let top = p
            .series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max);
        return (
            -0.5..p.series.len() as f64 - 0.5,
            0.0..(1.1 * top).max(1e-9),
        );
    }
    let fin = |v: &f64| v.is_finite() && (!p.log_x || *v > 0.0);
    let xs = p
        .series
        .iter()
        .flat_map(|s| s.x.iter().copied())
        .filter(fin);
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let ys = p
        .series
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .filter(|v| v.is_finite());
    let (mut y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if p.y_label.contains("dB") {
        y0 = y0.max(y1 - 160.0);
    }
    let pad = 0.05 * (y1 - y0).abs().max(1e-12);
    let (x0, x1) = if x0 < x1 { (x0, x1) } else { (0.0, 1.0) };
    let (y0, y1) = if y0 <= y1 {
        (y0 - pad, y1 + pad)
    } else {
        (0.0, 1.0)
    };
    (x0..x1, y0..y1)
}

fn draw_panel<DB, X>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    x: X,
    y: Range<f64>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
{
    let names: Vec<String> = p.series.iter().map(|s| s.name.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)?;
    let bar_label = |v: &f64| {
        let k = v.round();
        if (v - k).abs() < 1e-6 && k >= 0.0 {
            names.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(p.x_label.as_str()).y_desc(p.y_label.as_str());
    if p.bars {
        mesh.x_label_formatter(&bar_label)
            .x_labels(p.series.len() * 2 + 1);
    }
    mesh.draw()?;
    for (i, s) in p.series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        if p.bars {
            let (x, h) = (
                s.x.first().copied().unwrap_or(i as f64),
                s.y.first().copied().unwrap_or(0.0),
            );
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x - 0.35, 0.0), (x + 0.35, h)],
                color.filled(),
            )))?;
            continue;
        }
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .map(|(a, b)| (*a, *b))
                .collect();
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
            .label(s.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if !p.bars {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}
