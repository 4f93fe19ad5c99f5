//! The membrane-rupture study (docs/membrane_rupture.md) of a scan over pressure difference ×
//! thickness: per thickness, the peak centre deflection against Δp with a straight-line
//! fit over the points that did not rupture, the time of first failure against Δp with a
//! power-law fit t = a Δp^b, the smallest Δp that ruptured (and the largest that did not), and
//! the critical time, the latest first failure of any point (beyond it nothing ruptures).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use serde::Deserialize;

use crate::output::fit;
use crate::output::{PlotSpec, Series, SeriesStyle, plot_png, write_atomic};

/// `[study]` of a scan file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Index of the axis holding Δp (or the pressure that sets it) [Pa].
    #[serde(default)]
    pub pressure_axis: usize,
    /// Index of the axis holding the membrane thickness [m].
    #[serde(default = "one")]
    pub thickness_axis: usize,
    /// Probe column of the centre deflection (its peak is taken).
    #[serde(default = "default_deflection")]
    pub deflection: String,
    /// Probe column of the first failure time (−1 while intact; its final value is taken).
    #[serde(default = "default_failure_time")]
    pub failure_time: String,
    /// Subtracted from the pressure axis to give Δp (the initial pressure of both liquids).
    #[serde(default)]
    pub base_pressure: f64,
}

fn one() -> usize {
    1
}

fn default_deflection() -> String {
    "centre.z".into()
}

fn default_failure_time() -> String {
    "rupture.first_failure_time".into()
}

/// One finished point: Δp [Pa], thickness [m], peak deflection [m], first failure [s] or None.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub dp: f64,
    pub thickness: f64,
    pub peak: f64,
    pub failure: Option<f64>,
}

/// The fits and thresholds of one thickness.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub thickness: f64,
    /// Peak deflection = slope Δp + intercept over the intact points; R².
    pub linear: (f64, f64, f64),
    /// First failure = a Δp^b over the ruptured points; R² in log space.
    pub power: (f64, f64, f64),
    pub min_rupture_dp: Option<f64>,
    pub max_intact_dp: Option<f64>,
    /// Latest first failure of this thickness.
    pub critical_time: Option<f64>,
}

/// Fewest points a fit is drawn and reported for.
pub const MIN_FIT_POINTS: usize = 3;

/// Fits per thickness, thicknesses in increasing order.
pub fn summarise(outcomes: &[Outcome]) -> Vec<Summary> {
    let mut thicknesses: Vec<f64> = outcomes.iter().map(|o| o.thickness).collect();
    thicknesses.sort_by(f64::total_cmp);
    thicknesses.dedup();
    thicknesses
        .into_iter()
        .map(|t| {
            let of: Vec<&Outcome> = outcomes.iter().filter(|o| o.thickness == t).collect();
            let intact: Vec<(f64, f64)> = of
                .iter()
                .filter(|o| o.failure.is_none())
                .map(|o| (o.dp, o.peak))
                .collect();
            let ruptured: Vec<(f64, f64)> = of
                .iter()
                .filter_map(|o| o.failure.map(|f| (o.dp, f)))
                .collect();
            // A line through two points (or a power law through two failures) fits exactly
            // and says nothing: fits, and their R², need three points at least.
            let unfitted = (f64::NAN, f64::NAN, f64::NAN);
            Summary {
                thickness: t,
                linear: if intact.len() >= MIN_FIT_POINTS {
                    fit::linear(&intact)
                } else {
                    unfitted
                },
                power: if ruptured.len() >= MIN_FIT_POINTS {
                    fit::power(&ruptured)
                } else {
                    unfitted
                },
                min_rupture_dp: ruptured.iter().map(|p| p.0).reduce(f64::min),
                max_intact_dp: intact.iter().map(|p| p.0).reduce(f64::max),
                critical_time: ruptured.iter().map(|p| p.1).reduce(f64::max),
            }
        })
        .collect()
}

fn mm(t: f64) -> String {
    format!("{:.3} mm", t * 1e3)
}

/// Writes `study.csv` and the four plots into `out`.
pub fn write(out: &Path, outcomes: &[Outcome]) -> Result<Vec<Summary>> {
    let summaries = summarise(outcomes);
    let mut csv = String::from(
        "thickness,slope_m_per_pa,intercept_m,r2_linear,power_a,power_b,r2_power,\
         min_rupture_dp_pa,max_intact_dp_pa,critical_time_s\n",
    );
    let opt = |v: Option<f64>| v.map_or("nan".to_string(), |v| format!("{v:.6e}"));
    for s in &summaries {
        let _ = writeln!(
            csv,
            "{:.6e},{:.6e},{:.6e},{:.6},{:.6e},{:.6},{:.6},{},{},{}",
            s.thickness,
            s.linear.0,
            s.linear.1,
            s.linear.2,
            s.power.0,
            s.power.1,
            s.power.2,
            opt(s.min_rupture_dp),
            opt(s.max_intact_dp),
            opt(s.critical_time)
        );
    }
    write_atomic(&out.join("study.csv"), csv.as_bytes())?;

    let span = |pts: &[(f64, f64)]| {
        let lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    // Peak deflection vs Δp, with the straight line through the intact points.
    let mut series = Vec::new();
    for s in &summaries {
        let pts: Vec<(f64, f64)> = outcomes
            .iter()
            .filter(|o| o.thickness == s.thickness)
            .map(|o| (o.dp, o.peak))
            .collect();
        series.push(Series {
            label: format!("{} (all points)", mm(s.thickness)),
            points: pts,
            style: SeriesStyle::Markers,
        });
        let intact: Vec<(f64, f64)> = outcomes
            .iter()
            .filter(|o| o.thickness == s.thickness && o.failure.is_none())
            .map(|o| (o.dp, o.peak))
            .collect();
        if s.linear.0.is_finite() {
            let (lo, hi) = span(&intact);
            series.push(Series {
                label: format!("fit {}: R² {:.4}", mm(s.thickness), s.linear.2),
                points: [lo, hi]
                    .iter()
                    .map(|&x| (x, s.linear.0 * x + s.linear.1))
                    .collect(),
                style: SeriesStyle::Line,
            });
        }
    }
    plot_png(
        &out.join("study_deflection.png"),
        &PlotSpec {
            title: "peak centre deflection (line: fit over intact points)".into(),
            x_label: "Δp [Pa]".into(),
            y_label: "deflection [m]".into(),
            log_x: false,
            log_y: false,
            series,
        },
        900,
        600,
    )?;

    // First failure vs Δp, log–log, with the power laws and the critical time.
    let mut series = Vec::new();
    let mut all_dp = Vec::new();
    for s in &summaries {
        let pts: Vec<(f64, f64)> = outcomes
            .iter()
            .filter(|o| o.thickness == s.thickness)
            .filter_map(|o| o.failure.map(|f| (o.dp, f)))
            .collect();
        all_dp.extend(pts.iter().map(|p| p.0));
        if pts.is_empty() {
            continue;
        }
        let (lo, hi) = span(&pts);
        series.push(Series {
            label: mm(s.thickness),
            points: pts,
            style: SeriesStyle::Markers,
        });
        if s.power.1.is_finite() {
            let n = 16;
            series.push(Series {
                label: format!("{:.3e} Δp^{:.3}", s.power.0, s.power.1),
                points: (0..=n)
                    .map(|k| {
                        let x = lo * (hi / lo).powf(k as f64 / n as f64);
                        (x, s.power.0 * x.powf(s.power.1))
                    })
                    .collect(),
                style: SeriesStyle::Line,
            });
        }
    }
    let critical = summaries
        .iter()
        .filter_map(|s| s.critical_time)
        .reduce(f64::max);
    if let (Some(tc), false) = (critical, all_dp.is_empty()) {
        let lo = all_dp.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = all_dp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        series.push(Series {
            label: format!("critical time {tc:.3e} s"),
            points: vec![(lo, tc), (hi, tc)],
            style: SeriesStyle::Line,
        });
    }
    plot_png(
        &out.join("study_failure_time.png"),
        &PlotSpec {
            title: "time of first failure (lines: power laws)".into(),
            x_label: "Δp [Pa]".into(),
            y_label: "first failure [s]".into(),
            log_x: true,
            log_y: true,
            series,
        },
        900,
        600,
    )?;

    // The smallest Δp that ruptured and the largest that did not, per thickness.
    let pick = |f: fn(&Summary) -> Option<f64>| -> Vec<(f64, f64)> {
        summaries
            .iter()
            .filter_map(|s| f(s).map(|v| (s.thickness, v)))
            .collect()
    };
    plot_png(
        &out.join("study_min_pressure.png"),
        &PlotSpec {
            title: "rupture threshold (between the two curves)".into(),
            x_label: "thickness [m]".into(),
            y_label: "Δp [Pa]".into(),
            log_x: false,
            log_y: false,
            series: vec![
                Series {
                    label: "smallest Δp that ruptured".into(),
                    points: pick(|s| s.min_rupture_dp),
                    style: SeriesStyle::LineMarkers,
                },
                Series {
                    label: "largest Δp that did not".into(),
                    points: pick(|s| s.max_intact_dp),
                    style: SeriesStyle::LineMarkers,
                },
            ],
        },
        900,
        600,
    )?;
    plot_png(
        &out.join("study_critical_time.png"),
        &PlotSpec {
            title: "critical time: latest first failure".into(),
            x_label: "thickness [m]".into(),
            y_label: "time [s]".into(),
            log_x: false,
            log_y: false,
            series: vec![Series {
                label: "latest first failure".into(),
                points: pick(|s| s.critical_time),
                style: SeriesStyle::LineMarkers,
            }],
        },
        900,
        600,
    )?;
    Ok(summaries)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthetic outcomes with a known line and power law come back from the fits.
    #[test]
    fn summaries_recover_the_laws() {
        let mut o = Vec::new();
        for &t in &[1e-3, 2e-3] {
            for k in 1..=6 {
                let dp = 1e8 * k as f64;
                let failure = (dp > 3.5e8 * t / 1e-3).then(|| 2e3 * dp.powf(-0.5) * t / 1e-3);
                o.push(Outcome {
                    dp,
                    thickness: t,
                    peak: 1e-10 * dp / (t / 1e-3),
                    failure,
                });
            }
        }
        let s = summarise(&o);
        assert_eq!(s.len(), 2);
        assert!((s[0].linear.0 - 1e-10).abs() < 1e-22 && s[0].linear.2 > 0.999999);
        assert!((s[0].power.1 + 0.5).abs() < 1e-9);
        assert_eq!(s[0].min_rupture_dp, Some(4e8));
        assert_eq!(s[0].max_intact_dp, Some(3e8));
        assert_eq!(s[1].min_rupture_dp, None);
        assert_eq!(s[1].critical_time, None);
        assert!((s[0].critical_time.unwrap() - 2e3 * 4e8f64.powf(-0.5)).abs() < 1e-15);
        // Thickness 2 mm ruptured nowhere: no power law; 1 mm has 3 intact points.
        assert!(s[1].power.1.is_nan() && s[0].linear.0.is_finite());
    }

    /// Two intact points give no line (an exact fit with R² = 1 means nothing).
    #[test]
    fn two_points_are_not_fitted() {
        let o: Vec<Outcome> = [1e8, 2e8]
            .iter()
            .map(|&dp| Outcome {
                dp,
                thickness: 1e-3,
                peak: 1e-11 * dp,
                failure: None,
            })
            .collect();
        let s = summarise(&o);
        assert!(s[0].linear.0.is_nan() && s[0].linear.2.is_nan());
    }
}
