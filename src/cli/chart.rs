//! The sweep chart of `sweep --plot` and `skidpad plot`: a metric against the first varied key,
//! one line per combination of the other keys (named by their values), diverged runs marked and
//! listed, optionally on a logarithmic value axis, drawn through the offscreen renderer.

use std::path::Path;

use anyhow::{Context, anyhow};
use egui_plot::{AxisHints, GridMark, Line, MarkerShape, Plot, PlotPoints, Points};

use skidpad::render::{palette, ticks};
use skidpad::scenario::params;
use skidpad::sweep::{Grid, Metric, SweepRow, Table};

use super::CliError;

/// One run of a sweep as the chart sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartPoint {
    /// The first varied key's value.
    pub x: f64,
    /// The metric, where it applies and the run finished.
    pub y: Option<f64>,
    /// The run diverged.
    pub diverged: bool,
}

/// One line of the chart.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartSeries {
    /// The legend entry: the table and the values of the other keys.
    pub label: String,
    /// Its runs, in the order of x.
    pub points: Vec<ChartPoint>,
}

/// A whole chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Heading.
    pub title: String,
    /// The varied key with its unit.
    pub x_label: String,
    /// The metric with its unit.
    pub metric: Metric,
    /// The lines.
    pub series: Vec<ChartSeries>,
    /// A logarithmic value axis.
    pub log_y: bool,
}

/// `terrain.mu` or `controller.omega_o [rad/s]`: a varied key with the unit of its table row.
pub fn key_label(key: &str) -> String {
    match params::PARAMS
        .iter()
        .find(|p| p.key == params::base_key(key))
        .map(|p| p.unit)
    {
        Some(unit) if !unit.is_empty() => format!("{key} [{unit}]"),
        _ => key.to_string(),
    }
}

/// The message for a metric that no row of a table has a value of (`icr_in_band` of a
/// diff-drive sweep), with those that have one.
fn no_value(table: &str, metric: Metric, with: &[&str]) -> String {
    format!(
        "{table}: --metric {} has no value in any row (it does not apply to this scenario); \
         metrics with values: {}",
        metric.name(),
        with.join(", ")
    )
}

/// The lines of a sweep just run: one per combination of the keys after the first; an error if
/// `metric` has a value in none of them.
pub fn from_rows(
    grid: &Grid,
    rows: &[SweepRow],
    metric: Metric,
    prefix: &str,
) -> Result<Vec<ChartSeries>, String> {
    let has_value = |m: Metric| rows.iter().any(|r| m.of(r).is_some_and(f64::is_finite));
    if !rows.is_empty() && !has_value(metric) {
        let with: Vec<&str> = Metric::ALL
            .iter()
            .filter(|m| has_value(**m))
            .map(|m| m.name())
            .collect();
        return Err(no_value("the sweep", metric, &with));
    }
    let inner = (grid.len() / grid.axes[0].values.len()).max(1);
    let other_keys: Vec<&str> = grid.axes[1..].iter().map(|a| a.key.as_str()).collect();
    // The first `inner` combinations run through every value of the other keys.
    let mut series: Vec<ChartSeries> = grid
        .combinations()
        .take(inner)
        .map(|(_, values)| ChartSeries {
            label: combination_label(prefix, &other_keys, &values[1..]),
            points: Vec::new(),
        })
        .collect();
    for r in rows {
        series[r.index % inner].points.push(ChartPoint {
            x: r.values[0],
            y: metric.of(r).filter(|v| v.is_finite()),
            diverged: r.diverged_at.is_some(),
        });
    }
    for s in &mut series {
        s.points.sort_by(|a, b| a.x.total_cmp(&b.x));
    }
    Ok(series)
}

/// "geso.csv: controller.omega_o=100, terrain.k_f=10", or the prefix alone for a 1-D sweep.
fn combination_label(prefix: &str, keys: &[&str], values: &[f64]) -> String {
    let pairs: Vec<String> = keys
        .iter()
        .zip(values)
        .map(|(k, v)| format!("{k}={}", short(*v)))
        .collect();
    match (prefix.is_empty(), pairs.is_empty()) {
        (_, true) => prefix.to_string(),
        (true, false) => pairs.join(", "),
        (false, false) => format!("{prefix}: {}", pairs.join(", ")),
    }
}

/// The lines of a sweep table read back (`skidpad plot`), and its first varied key.
pub fn from_table(
    table: &Table,
    metric: Metric,
    prefix: &str,
) -> Result<(String, Vec<ChartSeries>), String> {
    let column = |name: &str| table.header.iter().position(|h| h == name);
    let first_metric = column(Metric::ALL[0].name()).ok_or_else(|| {
        format!(
            "{prefix}: not a sweep table (no {} column)",
            Metric::ALL[0].name()
        )
    })?;
    let keys: Vec<&str> = table.header[1..first_metric]
        .iter()
        .map(String::as_str)
        .collect();
    let Some(x_key) = keys.first() else {
        return Err(format!("{prefix}: the table has no varied key"));
    };
    let y_column = column(metric.name())
        .ok_or_else(|| format!("{prefix}: no column {} in the table", metric.name()))?;
    let has_value = |name: &str| {
        column(name).is_some_and(|i| {
            table.records.iter().any(|r| {
                r.get(i)
                    .and_then(|v| v.parse::<f64>().ok())
                    .is_some_and(f64::is_finite)
            })
        })
    };
    if !has_value(metric.name()) {
        let with: Vec<&str> = Metric::ALL
            .iter()
            .map(|m| m.name())
            .filter(|name| has_value(name))
            .collect();
        return Err(no_value(prefix, metric, &with));
    }
    let diverged_column = column("diverged");
    let mut series: Vec<ChartSeries> = Vec::new();
    for record in &table.records {
        let number = |i: usize| record.get(i).and_then(|v| v.parse::<f64>().ok());
        let Some(x) = number(1) else { continue };
        let others: Vec<f64> = (2..first_metric).filter_map(number).collect();
        let label = combination_label(prefix, &keys[1..], &others);
        let point = ChartPoint {
            x,
            y: number(y_column).filter(|v| v.is_finite()),
            diverged: diverged_column
                .and_then(|i| record.get(i))
                .is_some_and(|v| v == "true"),
        };
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => series.push(ChartSeries {
                label,
                points: vec![point],
            }),
        }
    }
    for s in &mut series {
        s.points.sort_by(|a, b| a.x.total_cmp(&b.x));
    }
    Ok((x_key.to_string(), series))
}

/// A value as a legend shows it: four significant digits at most (0.08333, not 0.0833333333333).
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{v:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The colour and dash of line `i`: the six series colours, then darker ones dashed, so that no
/// two lines of a chart look alike up to 18.
fn line_style(i: usize) -> (egui::Color32, egui_plot::LineStyle) {
    let base = palette::SERIES[i % palette::SERIES.len()];
    let round = i / palette::SERIES.len();
    let shade = |c: u8| (f32::from(c) * 0.62f32.powi(round as i32)) as u8;
    let color = egui::Color32::from_rgb(shade(base.r()), shade(base.g()), shade(base.b()));
    let style = match round {
        0 => egui_plot::LineStyle::Solid,
        1 => egui_plot::LineStyle::dashed_loose(),
        _ => egui_plot::LineStyle::dotted_loose(),
    };
    (color, style)
}

/// A value-axis label of a logarithmic chart: the value 10^mark it stands for (0.002, 0.5, 20).
fn power_label(mark: GridMark) -> String {
    short(10f64.powf(mark.value))
}

/// Draws the chart into a PNG at `path` and returns the runs it could not draw as lines: the
/// diverged ones, and on a log axis those with a metric ≤ 0.
pub fn render(chart: &Chart, path: &Path) -> Result<Vec<String>, CliError> {
    let mut missing = Vec::new();
    let mut lines: Vec<(String, Vec<[f64; 2]>)> = Vec::new();
    let mut crosses = Vec::new();
    for s in &chart.series {
        let mut points = Vec::new();
        for p in &s.points {
            let y = p.y.filter(|y| !chart.log_y || *y > 0.0);
            match (p.diverged, y) {
                (false, Some(y)) => points.push([p.x, if chart.log_y { y.log10() } else { y }]),
                (true, _) => {
                    crosses.push(p.x);
                    missing.push(format!(
                        "{} at {} = {}: diverged",
                        s.label, chart.x_label, p.x
                    ));
                }
                (false, None) => missing.push(format!(
                    "{} at {} = {}: no value{}",
                    s.label,
                    chart.x_label,
                    p.x,
                    if chart.log_y {
                        " above 0 for the log axis"
                    } else {
                        ""
                    }
                )),
            }
        }
        lines.push((s.label.clone(), points));
    }
    // Diverged runs sit on the bottom of the drawn values, as crosses.
    let floor = lines
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q[1]))
        .fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() { floor } else { 0.0 };
    let crosses: Vec<[f64; 2]> = crosses.into_iter().map(|x| [x, floor]).collect();
    let y_label = format!(
        "{} {}{}",
        chart.metric.name(),
        chart.metric.unit(),
        if chart.log_y { ", log scale" } else { "" }
    );
    let mut shooter = skidpad::app::Shooter::new()?;
    let image = shooter
        .render_ui([1200, 700], |ui| {
            ui.heading(&chart.title);
            ui.horizontal_wrapped(|ui| {
                ui.spacing_mut().item_spacing.x = 14.0;
                // An entry never breaks inside itself; the row wraps between entries.
                let entry = |ui: &mut egui::Ui, color, text: String| {
                    ui.add(
                        egui::Label::new(egui::RichText::new(text).color(color))
                            .wrap_mode(egui::TextWrapMode::Extend),
                    );
                };
                for (i, (label, _)) in lines.iter().enumerate() {
                    let (color, _) = line_style(i);
                    let mark = if i < palette::SERIES.len() {
                        "—"
                    } else {
                        "- -"
                    };
                    entry(ui, color, format!("{mark} {label}"));
                }
                if !crosses.is_empty() {
                    entry(ui, palette::VERMILLION, "× diverged".to_string());
                }
            });
            let plot = Plot::new("sweep")
                .height(ui.available_height() - 24.0 * missing.len().min(6) as f32)
                .custom_x_axes(vec![
                    AxisHints::new_x()
                        .label(chart.x_label.as_str())
                        .label_spacing(ticks::X.hide_below..=ticks::X.hide_below + 8.0),
                ])
                .custom_y_axes(vec![
                    AxisHints::new_y()
                        .label(y_label.as_str())
                        .label_spacing(ticks::Y.hide_below..=ticks::Y.hide_below + 4.0),
                ])
                .x_grid_spacer(ticks::spacer(ticks::X))
                .x_axis_formatter(|mark, _| ticks::label(mark));
            let plot = if chart.log_y {
                plot.y_grid_spacer(ticks::log_spacer)
                    .y_axis_formatter(|mark, _| power_label(mark))
            } else {
                plot.y_grid_spacer(ticks::spacer(ticks::Y))
                    .y_axis_formatter(|mark, _| ticks::label(mark))
            };
            plot.show(ui, |p| {
                for (i, (label, points)) in lines.iter().enumerate() {
                    let (color, style) = line_style(i);
                    p.line(
                        Line::new(label.clone(), PlotPoints::from(points.clone()))
                            .color(color)
                            .style(style)
                            .width(2.5),
                    );
                    p.points(
                        Points::new(label.clone(), PlotPoints::from(points.clone()))
                            .color(color)
                            .radius(4.0),
                    );
                }
                if !crosses.is_empty() {
                    p.points(
                        Points::new("diverged", PlotPoints::from(crosses.clone()))
                            .shape(MarkerShape::Cross)
                            .color(palette::VERMILLION)
                            .radius(7.0),
                    );
                }
            });
            for line in missing.iter().take(6) {
                ui.label(line);
            }
        })
        .map_err(|e| anyhow!("drawing the chart failed: {e}"))?;
    image
        .save(path)
        .with_context(|| format!("cannot write the chart {}", path.display()))?;
    Ok(missing)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Table {
        let path = std::env::temp_dir().join(format!("skidpad-chart-{}.csv", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let table = skidpad::sweep::read_rows(&path).unwrap();
        std::fs::remove_file(&path).ok();
        table
    }

    #[test]
    fn legend_values_read_as_a_person_writes_them_and_no_two_lines_look_alike() {
        assert_eq!(short(0.0833333333333), "0.08333");
        assert_eq!(short(0.25), "0.25");
        assert_eq!(short(100.0), "100");
        assert_eq!(short(2.5e-4), "0.00025");
        let styles: Vec<String> = (0..18).map(|i| format!("{:?}", line_style(i))).collect();
        for (i, a) in styles.iter().enumerate() {
            assert!(
                !styles[..i].contains(a),
                "line {i} looks like an earlier one"
            );
        }
    }

    #[test]
    fn a_log_axis_labels_its_lowest_decade_and_each_two_and_five() {
        // log10 of 5e-4 to 0.5.
        let marks = ticks::log_spacer(egui_plot::GridInput {
            bounds: (5e-4f64.log10(), 0.5f64.log10()),
            base_step_size: 0.01,
        });
        let labelled: Vec<String> = marks
            .iter()
            .filter(|m| m.step_size >= 0.3)
            .map(|m| power_label(*m))
            .collect();
        for expected in [
            "0.0005", "0.001", "0.002", "0.005", "0.01", "0.1", "0.2", "0.5",
        ] {
            assert!(
                labelled.iter().any(|l| l == expected),
                "{expected} in {labelled:?}"
            );
        }
    }

    #[test]
    fn a_two_key_table_gives_a_line_per_value_of_the_second_key_named_by_it() {
        let t = table(
            "index,controller.omega_o,controller.k.1,rms_e_pos,max_e_pos,final_e_pos,saturation_pct,\
             max_v_omega,icr_in_band,diverged,diverged_at\n\
             0,5,1,0.1,0.4,0.01,,2,,false,\n\
             1,5,4,0.2,0.5,0.02,,2,,false,\n\
             2,50,1,0.05,0.3,0.01,,2,,false,\n\
             3,50,4,,,,,,,true,1.5\n",
        );
        let (key, series) = from_table(&t, Metric::RmsEPos, "a.csv").unwrap();
        assert_eq!(key, "controller.omega_o");
        let labels: Vec<&str> = series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            ["a.csv: controller.k.1=1", "a.csv: controller.k.1=4"]
        );
        assert_eq!(
            series[1].points[1],
            ChartPoint {
                x: 50.0,
                y: None,
                diverged: true
            }
        );
        assert_eq!(key_label(&key), "controller.omega_o [rad/s]");
        assert_eq!(key_label("terrain.mu"), "terrain.mu");
    }

    #[test]
    fn log_labels_read_as_values() {
        let mark = |value| GridMark {
            value,
            step_size: 0.2,
        };
        assert_eq!(power_label(mark(-1.0)), "0.1");
        assert_eq!(power_label(mark(2.0)), "100");
        assert_eq!(power_label(mark(0.5f64.log10())), "0.5");
    }
}
