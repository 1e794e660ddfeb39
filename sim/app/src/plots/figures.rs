//! The time-history figures, as [`Grid`]s built from result folders: the comparisons of the
//! bogies wheel by wheel (`DIR/plots/`), the rail and axle forces, and one overview per bogie.

use super::chart::{Grid, LegendEntry, Level, Line, Mark, Panel, decimate};
use super::data::{ResultFolder, WheelHistory};
use plotters::style::RGBColor;

/// Points kept per curve: about one bucket per pixel of a panel's width.
const BUCKETS: usize = 600;
pub const COMPARISON_SIZE: (u32, u32) = (1400, 1000);
const OVERVIEW_SIZE: (u32, u32) = (1400, 1800);

/// The wheels in the grid as they sit on the bogie seen from above, travel upwards.
pub const WHEEL_GRID: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// A per-wheel column compared across the bogies.
#[derive(Debug, Clone, Copy)]
pub struct Quantity {
    pub column: &'static str,
    /// File name in `DIR/plots/` (without extension).
    pub file: &'static str,
    pub title: &'static str,
    /// The sign convention and frame, for the subtitle.
    pub note: &'static str,
    pub y_label: &'static str,
    /// Multiplies the column's SI value into the axis unit.
    pub scale: f64,
}

pub const COMPARISONS: &[Quantity] = &[
    Quantity {
        column: "fx_tread",
        file: "creep_longitudinal",
        title: "Longitudinal creep force at the tread",
        note: "force of the rail on the wheel along the wheel's x (forward)",
        y_label: "force, kN",
        scale: 1e-3,
    },
    Quantity {
        column: "fy_tread",
        file: "creep_lateral",
        title: "Lateral creep force at the tread",
        note: "force of the rail on the wheel along the wheel's y (axle, to the left)",
        y_label: "force, kN",
        scale: 1e-3,
    },
    Quantity {
        column: "n_flange",
        file: "flange_normal",
        title: "Flange normal force",
        note: "normal force at the flange contact (gauge face), positive",
        y_label: "force, kN",
        scale: 1e-3,
    },
    Quantity {
        column: "n_groove",
        file: "groove_normal",
        title: "Groove normal force",
        note: "normal force at the flange's back on the groove's check face, positive",
        y_label: "force, kN",
        scale: 1e-3,
    },
    Quantity {
        column: "attack_angle",
        file: "angle_of_attack",
        title: "Angle of attack",
        note: "yaw of the wheel against the rail tangent, positive to the left",
        y_label: "angle, mrad",
        scale: 1e3,
    },
    Quantity {
        column: "y_rel",
        file: "lateral_displacement",
        title: "Lateral displacement on the rail",
        note: "wheel centre from its centred position, positive to the left; flange play 3.5 mm",
        y_label: "displacement, mm",
        scale: 1e3,
    },
    Quantity {
        column: "y_over_q",
        file: "y_over_q",
        title: "Derailment quotient Y/Q",
        note: "lateral over vertical wheel force in the track's frame, Y positive towards the track centre",
        y_label: "Y/Q",
        scale: 1.0,
    },
    Quantity {
        column: "t_gamma",
        file: "t_gamma",
        title: "Wear number T-gamma",
        note: "creep forces times creepages, tread and flange: energy dissipated per metre rolled",
        y_label: "T-gamma, N (J/m)",
        scale: 1.0,
    },
];

/// Colours of the bogies (and of further models, in turn).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(230, 120, 10),
    RGBColor(40, 150, 40),
    RGBColor(150, 60, 170),
    RGBColor(140, 86, 75),
    RGBColor(90, 90, 90),
];

pub fn bogie_colour(model: &str, index: usize) -> RGBColor {
    match model {
        "bw" => PALETTE[0],
        "bi" => PALETTE[1],
        "ba" => PALETTE[2],
        _ => PALETTE[3 + index % 3],
    }
}

/// The wheels' colours in the overview of one bogie.
const WHEEL_COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(40, 150, 40),
    RGBColor(230, 120, 10),
];

/// `BW (bogie on wheelsets)`.
pub fn bogie_label(f: &ResultFolder) -> String {
    match f.summary["description"].as_str() {
        Some(d) => format!("{} ({d})", f.model.to_uppercase()),
        None => f.model.to_uppercase(),
    }
}

/// The scenario in words: `the 50 m left curve at 7 m/s`.
pub fn scenario_words(f: &ResultFolder) -> String {
    let s = &f.summary["scenario"];
    let speed = s["speed"].as_f64().unwrap_or(f64::NAN);
    match s["radius"].as_f64() {
        Some(r) => format!(
            "the {r} m {} curve at {speed} m/s",
            s["curve"].as_str().unwrap_or("left")
        ),
        None => format!("straight track at {speed} m/s"),
    }
}

/// `fl: front left, inner rail`.
pub fn wheel_title(f: &ResultFolder, wheel: &str) -> String {
    let position = match wheel {
        "fl" => "front left",
        "fr" => "front right",
        "rl" => "rear left",
        "rr" => "rear right",
        _ => wheel,
    };
    let curve = f.summary["scenario"]["curve"].as_str().unwrap_or("left");
    let straight = f.summary["scenario"]["radius"].as_f64().is_none();
    let left = wheel.ends_with('l');
    if straight {
        format!("{wheel}: {position}")
    } else if left == (curve == "left") {
        format!("{wheel}: {position}, inner rail")
    } else {
        format!("{wheel}: {position}, outer rail")
    }
}

/// Where a wheel enters the transition and the full curve.
fn curve_marks(folders: &[ResultFolder], wheel: &str) -> Vec<Mark> {
    folders
        .iter()
        .find_map(|f| f.curve_times(wheel))
        .map(|(transition, curve)| {
            vec![
                Mark {
                    t: transition,
                    label: "transition".into(),
                },
                Mark {
                    t: curve,
                    label: "curve".into(),
                },
            ]
        })
        .unwrap_or_default()
}

fn line(
    w: &WheelHistory,
    column: &str,
    scale: f64,
    colour: RGBColor,
    dashed: bool,
) -> Option<Line> {
    let values: Vec<f64> = w.column(column)?.iter().map(|v| v * scale).collect();
    Some(Line {
        colour,
        points: decimate(&w.t, &values, BUCKETS),
        dashed,
    })
}

fn legend(folders: &[ResultFolder]) -> Vec<LegendEntry> {
    folders
        .iter()
        .enumerate()
        .map(|(i, f)| LegendEntry {
            label: bogie_label(f),
            colour: bogie_colour(&f.model, i),
            dashed: false,
        })
        .collect()
}

fn x_range(folders: &[ResultFolder]) -> (f64, f64) {
    let end = folders
        .iter()
        .map(|f| f.scenario_value("duration").unwrap_or_else(|| f.end_time()))
        .fold(0.0, f64::max);
    (0.0, if end > 0.0 { end } else { 1.0 })
}

fn nadal_level(f: &ResultFolder) -> Option<Level> {
    let limit = f.summary["nadal"]["limit"].as_f64()?;
    Some(Level {
        value: limit,
        label: format!("Nadal limit {limit:.2}"),
    })
}

/// Whether a figure of `column` has anything to show: groove forces only when one occurs.
fn worth_drawing(folders: &[ResultFolder], column: &str) -> bool {
    let present = folders
        .iter()
        .any(|f| f.wheels.iter().any(|w| w.column(column).is_some()));
    let any_force = folders.iter().any(|f| {
        f.wheels
            .iter()
            .filter_map(|w| w.column(column))
            .any(|v| v.iter().any(|x| *x != 0.0))
    });
    present && (column != "n_groove" || any_force)
}

/// The comparison of one quantity: a panel per wheel, the bogies on common axes.
pub fn comparison(folders: &[ResultFolder], q: &Quantity) -> Option<Grid> {
    if !worth_drawing(folders, q.column) {
        return None;
    }
    let first = folders.first()?;
    let panels = WHEEL_GRID
        .iter()
        .map(|wheel| Panel {
            title: wheel_title(first, wheel),
            lines: folders
                .iter()
                .enumerate()
                .filter_map(|(i, f)| {
                    line(
                        f.wheel(wheel)?,
                        q.column,
                        q.scale,
                        bogie_colour(&f.model, i),
                        false,
                    )
                })
                .collect(),
            marks: curve_marks(folders, wheel),
            levels: if q.column == "y_over_q" {
                nadal_level(first).into_iter().collect()
            } else {
                Vec::new()
            },
        })
        .collect();
    Some(Grid {
        size: COMPARISON_SIZE,
        title: format!("{} entering {}", q.title, scenario_words(first)),
        subtitle: format!(
            "{}\nwheels as seen from above, travel upwards; dashed verticals: the wheel enters the transition and the full curve",
            q.note
        ),
        legend: legend(folders),
        columns: 2,
        panels,
        x_label: "time, s".into(),
        y_label: q.y_label.into(),
        x_range: x_range(folders),
        shared_y: true,
        y_labels: Vec::new(),
    })
}

/// A history summed over wheels with signs: `terms` of (wheel, sign).
fn summed(
    f: &ResultFolder,
    column: &str,
    terms: &[(&str, f64)],
    scale: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut total: Option<(Vec<f64>, Vec<f64>)> = None;
    for (wheel, sign) in terms {
        let w = f.wheel(wheel)?;
        let v = w.column(column)?;
        let (t, sum) = total.get_or_insert_with(|| (w.t.clone(), vec![0.0; v.len()]));
        if t.len() != v.len() {
            return None;
        }
        for (s, x) in sum.iter_mut().zip(v) {
            *s += sign * x * scale;
        }
    }
    total
}

/// Rail lateral forces (per rail, the Y of its wheels, positive outwards) and track-shifting
/// forces (per axle, positive towards the outer rail), with Prud'homme's limit.
pub fn track_forces(folders: &[ResultFolder]) -> Option<Grid> {
    if !worth_drawing(folders, "y_lateral") {
        return None;
    }
    let first = folders.first()?;
    let outer_right = first.summary["outer_rail"].as_str() != Some("left");
    // Track-shifting = Y_outer - Y_inner (tram::output): the signs of the left and right wheels.
    let (left, right) = if outer_right {
        (-1.0, 1.0)
    } else {
        (1.0, -1.0)
    };
    type Spec<'a> = (&'a str, [(&'a str, f64); 2], &'a str);
    let specs: [Spec; 4] = [
        (
            "left rail: lateral force on the rail, outwards",
            [("fl", 1.0), ("rl", 1.0)],
            "fl",
        ),
        (
            "right rail: lateral force on the rail, outwards",
            [("fr", 1.0), ("rr", 1.0)],
            "fr",
        ),
        (
            "front axle: track-shifting force, towards the outer rail",
            [("fl", left), ("fr", right)],
            "fl",
        ),
        (
            "rear axle: track-shifting force, towards the outer rail",
            [("rl", left), ("rr", right)],
            "rl",
        ),
    ];
    let panels = specs
        .iter()
        .enumerate()
        .map(|(k, (title, terms, marks_of))| {
            let lines = folders
                .iter()
                .enumerate()
                .filter_map(|(n, f)| {
                    let (t, v) = summed(f, "y_lateral", terms, 1e-3)?;
                    Some(Line {
                        colour: bogie_colour(&f.model, n),
                        points: decimate(&t, &v, BUCKETS),
                        dashed: false,
                    })
                })
                .collect();
            let axle = if k == 2 { "front" } else { "rear" };
            let levels = if k >= 2 {
                prudhomme_level(folders, axle)
            } else {
                Vec::new()
            };
            Panel {
                title: title.to_string(),
                lines,
                marks: curve_marks(folders, marks_of),
                levels,
            }
        })
        .collect();
    Some(Grid {
        size: COMPARISON_SIZE,
        title: format!("Lateral forces on the track entering {}", scenario_words(first)),
        subtitle: "sums of the wheels' Y (track frame, tread and flange); Prud'homme's limit applies to the mean over 2 m of running\ndashed verticals: the wheels of the axle (the front ones for a rail) enter the transition and the full curve".into(),
        legend: legend(folders),
        columns: 2,
        panels,
        x_label: "time, s".into(),
        y_label: "force, kN".into(),
        x_range: x_range(folders),
        shared_y: true,
        y_labels: Vec::new(),
    })
}

/// Prud'homme's limit of the axle with the lowest static load among the bogies.
fn prudhomme_level(folders: &[ResultFolder], axle: &str) -> Vec<Level> {
    folders
        .iter()
        .filter_map(|f| f.summary["axles"][axle]["prudhomme_limit"].as_f64())
        .reduce(f64::min)
        .map(|limit| {
            let kn = limit * 1e-3;
            vec![
                Level {
                    value: kn,
                    label: format!("Prud'homme limit {kn:.1} kN"),
                },
                Level {
                    value: -kn,
                    label: String::new(),
                },
            ]
        })
        .unwrap_or_default()
}

/// One bogie's main histories, each panel with its four wheels.
pub fn overview(f: &ResultFolder) -> Grid {
    let specs: [(&str, &str, &str, f64); 8] = [
        ("tread normal force", "n_tread", "force, kN", 1e-3),
        (
            "longitudinal creep force (x forward)",
            "fx_tread",
            "force, kN",
            1e-3,
        ),
        (
            "lateral creep force (y to the left)",
            "fy_tread",
            "force, kN",
            1e-3,
        ),
        (
            "flange normal force (dashed: groove)",
            "n_flange",
            "force, kN",
            1e-3,
        ),
        ("Y/Q", "y_over_q", "Y/Q", 1.0),
        ("wear number T-gamma", "t_gamma", "N (J/m)", 1.0),
        ("angle of attack", "attack_angle", "mrad", 1e3),
        ("lateral displacement on the rail", "y_rel", "mm", 1e3),
    ];
    let folders = std::slice::from_ref(f);
    let panels = specs
        .iter()
        .map(|(title, column, _, scale)| {
            let mut lines: Vec<Line> = WHEEL_GRID
                .iter()
                .zip(WHEEL_COLOURS)
                .filter_map(|(w, c)| line(f.wheel(w)?, column, *scale, c, false))
                .collect();
            if *column == "n_flange" && worth_drawing(folders, "n_groove") {
                lines.extend(
                    WHEEL_GRID
                        .iter()
                        .zip(WHEEL_COLOURS)
                        .filter_map(|(w, c)| line(f.wheel(w)?, "n_groove", *scale, c, true)),
                );
            }
            Panel {
                title: title.to_string(),
                lines,
                marks: curve_marks(folders, "fl"),
                levels: if *column == "y_over_q" {
                    nadal_level(f).into_iter().collect()
                } else {
                    Vec::new()
                },
            }
        })
        .collect();
    Grid {
        size: OVERVIEW_SIZE,
        title: format!("{} entering {}", bogie_label(f), scenario_words(f)),
        subtitle: "forces of the rail on the wheel; dashed verticals: the front wheels enter the transition and the full curve".into(),
        legend: WHEEL_GRID
            .iter()
            .zip(WHEEL_COLOURS)
            .map(|(w, colour)| LegendEntry {
                label: wheel_title(f, w),
                colour,
                dashed: false,
            })
            .collect(),
        columns: 2,
        panels,
        x_label: "time, s".into(),
        y_label: String::new(),
        x_range: x_range(folders),
        shared_y: false,
        y_labels: specs.iter().map(|s| s.2.to_string()).collect(),
    }
}
