//! The trajectory's rules: its span, its samples and its axes (the list is
//! in `validate.rs`). Times s; axis values m for `x`, `y` and rad for `psi`.

use super::validate::{show, Report};
use super::wire::{WireAxis, WireTrajectory};
use super::Limits;
use graspmap_engine::model::{Axis, Trajectory, TrajectorySpec, MIN_DURATION};

/// The planar trajectory: its span, its samples and its three axes.
pub(super) fn trajectory(
    report: &mut Report,
    wire: &WireTrajectory,
    base: &str,
    limits: &Limits,
) -> Option<Trajectory> {
    let pointer = format!("{base}/trajectory");
    let (span, samples) = span_and_samples(report, wire, &pointer, limits);
    let x = axis(report, &wire.x, &format!("{pointer}/x"));
    let y = axis(report, &wire.y, &format!("{pointer}/y"));
    let psi_pointer = format!("{pointer}/psi");
    let psi = match &wire.psi {
        Some(psi) => axis(report, psi, &psi_pointer),
        None => report.required(&psi_pointer),
    };
    let (t0, tf) = span?;
    let spec = TrajectorySpec {
        t0,
        tf,
        samples: samples?,
        x: x?,
        y: y?,
        psi: psi?,
    };
    report.built(&pointer, Trajectory::new(spec))
}

/// The span `(t0, tf)` and the number of samples of the trajectory at
/// `pointer`, each `None` after its problem is reported.
pub(super) fn span_and_samples(
    report: &mut Report,
    wire: &WireTrajectory,
    pointer: &str,
    limits: &Limits,
) -> (Option<(f64, f64)>, Option<usize>) {
    let t0 = report.number(&format!("{pointer}/t0"), wire.t0);
    let tf = report.number(&format!("{pointer}/tf"), wire.tf);
    let span = match (t0, tf) {
        (Some(t0), Some(tf)) if tf - t0 >= MIN_DURATION => Some((t0, tf)),
        (Some(t0), Some(tf)) if tf > t0 => {
            report.push(
                &format!("{pointer}/tf"),
                format!(
                    "must be at least {MIN_DURATION:e} s after t0 (got tf - t0 = {} s)",
                    show(tf - t0)
                ),
            );
            None
        }
        (Some(t0), Some(tf)) => {
            report.push(
                &format!("{pointer}/tf"),
                format!(
                    "must be greater than t0 (got tf = {} and t0 = {})",
                    show(tf),
                    show(t0)
                ),
            );
            None
        }
        _ => None,
    };
    let samples_pointer = format!("{pointer}/samples");
    let samples = match usize::try_from(wire.samples) {
        Ok(n) if (2..=limits.max_samples).contains(&n) => Some(n),
        Ok(n) if n < 2 => {
            report.push(&samples_pointer, format!("must be at least 2 (got {n})"));
            None
        }
        Ok(_) | Err(_) => {
            report.push(
                &samples_pointer,
                format!(
                    "must be at most {}, the service's limit (got {})",
                    limits.max_samples, wire.samples
                ),
            );
            None
        }
    };
    (span, samples)
}

/// One trajectory axis, at `pointer` (`/trajectory/x` and so on).
pub(super) fn axis(report: &mut Report, wire: &WireAxis, pointer: &str) -> Option<Axis> {
    match wire {
        WireAxis::Constant(value) => report
            .number(&format!("{pointer}/constant"), *value)
            .map(Axis::Constant),
        WireAxis::Quintic(coefficients) => {
            let quintic_pointer = format!("{pointer}/quintic");
            let checked: Vec<Option<f64>> = coefficients
                .iter()
                .enumerate()
                .map(|(k, &a)| report.number(&format!("{quintic_pointer}/{k}"), a))
                .collect();
            let six: Result<[f64; 6], Vec<f64>> = checked
                .into_iter()
                .collect::<Option<Vec<f64>>>()?
                .try_into();
            match six {
                Ok(six) => Some(Axis::Quintic(six)),
                Err(other) => {
                    report.push(
                        &quintic_pointer,
                        format!(
                            "must have exactly 6 coefficients a0..a5 (got {})",
                            other.len()
                        ),
                    );
                    None
                }
            }
        }
        WireAxis::RestToRest(rest) => {
            let from = report.number(&format!("{pointer}/rest_to_rest/from"), rest.from);
            let to = report.number(&format!("{pointer}/rest_to_rest/to"), rest.to);
            Some(Axis::RestToRest {
                from: from?,
                to: to?,
            })
        }
    }
}
