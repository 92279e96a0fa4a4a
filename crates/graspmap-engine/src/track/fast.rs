//! The fast path ([`follow`] and [`ArmConfig::state`], module `rrr`)
//! against the straightforward one ([`follow_reference`],
//! [`ArmConfig::state_reference`]: `sin`/`cos` of the IK's angles, `J`'s
//! inverse, the general Newton–Euler recursion) on random arms, grasps and
//! tasks: the same verdicts (reason and time exactly), the same angles, and
//! the same rates, torques and terms to `1e-12` relative away from the
//! elbow's singularity (`WELL_CONDITIONED`).

use nalgebra::Vector2;
use proptest::prelude::*;

use super::*;
use crate::model::{Axis, JointLimit, Link, LinkSpec, ObjectSpec};
use crate::testing::{limit, trajectory};
use crate::trajectory::Sample;

/// The agreement promised: both paths round differently (a few units in
/// the last place of each direction), nothing more.
const RELATIVE: f64 = 1e-12;

/// Where the elbow is this close to straight (`|sin q2|` below it), both
/// paths' rounding grows as `1 / sin² q2` (the accelerations pass through
/// `J⁻¹` twice, `det J = L1 L2 sin q2`, and the rates' squares cancel in
/// `Jdot qdot`), and the tolerance with it: the promise is `RELATIVE` for
/// `|sin q2| >= 0.1` (the elbow 5.7° or more from straight),
/// `RELATIVE (0.1 / sin q2)²` closer to the singularity. (A random task
/// drove an arm at 150 rad/s with `sin q2 = 0.024`: its accelerations of
/// 1e6 rad/s² differed by 2.6e-12 relative.)
const WELL_CONDITIONED: f64 = 0.1;

/// The tolerance for a track whose least `|sin q2|` is `sin_q2`.
fn tolerance(sin_q2: f64) -> f64 {
    RELATIVE * (WELL_CONDITIONED / sin_q2).powi(2).max(1.0)
}

fn close_to(tol: f64, a: f64, b: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs())
}

fn close_option(tol: f64, a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => close_to(tol, a, b),
        (a, b) => a == b,
    }
}

/// The means and maxima to [`RELATIVE`]; the series' samples to
/// [`RELATIVE`] of the series' largest: the net power `|qdot · tau|` passes
/// through zero, where a sum of terms of either sign keeps only its terms'
/// absolute rounding (and per-instant normalisation divides each sample by
/// the largest at that instant, so that is the error that reaches an
/// answer).
fn same_profile(tol: f64, a: &Profile, b: &Profile) -> bool {
    close_to(tol, a.mean, b.mean)
        && close_to(tol, a.max, b.max)
        && match (&a.series, &b.series) {
            (Some(a), Some(b)) => {
                let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
                a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale)
            }
            (a, b) => a.is_none() && b.is_none(),
        }
}

/// A link: length, mass, CoM as a fraction of the length, inertia, and
/// optional velocity and torque limits.
fn any_link(length: std::ops::Range<f64>) -> impl Strategy<Value = Link> {
    (
        length,
        0.3f64..4.0,
        0.1f64..0.9,
        0.005f64..0.3,
        prop::option::of(0.5f64..20.0),
        prop::option::of(5.0f64..200.0),
    )
        .prop_map(
            |(length, mass, com, inertia, velocity_limit, torque_limit)| {
                Link::new(LinkSpec {
                    length,
                    mass,
                    com: com * length,
                    inertia,
                    velocity_limit,
                    torque_limit,
                })
                .expect("a valid link")
            },
        )
}

fn any_limits() -> impl Strategy<Value = Option<Vec<JointLimit>>> {
    prop::option::of(prop::collection::vec(
        (-3.2f64..0.0, 0.0f64..3.2).prop_map(|(lo, hi)| limit(lo, hi)),
        3,
    ))
}

fn any_arm() -> impl Strategy<Value = Arm> {
    (
        prop::array::uniform2(-0.3f64..0.3),
        -3.2f64..3.2,
        any_link(0.5..1.0),
        any_link(0.5..1.0),
        any_link(0.1..0.5),
        any_limits(),
    )
        .prop_map(|(base, grasp, l1, l2, l3, limits)| {
            crate::testing::arm(Vector2::from(base), grasp, vec![l1, l2, l3], limits)
        })
}

/// A quintic axis about `around` with moderate rates.
fn any_axis(around: std::ops::Range<f64>) -> impl Strategy<Value = Axis> {
    (around, prop::array::uniform5(-0.4f64..0.4))
        .prop_map(|(a0, a)| Axis::Quintic([a0, a[0], a[1], a[2] * 0.5, a[3] * 0.2, a[4] * 0.1]))
}

fn any_trajectory() -> impl Strategy<Value = crate::model::Trajectory> {
    (
        1.0f64..3.0,
        2usize..60,
        any_axis(0.1..1.0),
        any_axis(-0.4..0.8),
        any_axis(-1.5..1.5),
    )
        .prop_map(|(tf, samples, x, y, psi)| trajectory(0.0, tf, samples, [x, y, psi]))
}

fn any_object() -> impl Strategy<Value = Object> {
    (0.2f64..8.0, 0.02f64..0.5).prop_map(|(mass, izz)| {
        Object::new(ObjectSpec {
            mass,
            ixx: izz / 2.0,
            iyy: izz / 2.0,
            izz,
            outline: None,
            holes: vec![],
        })
        .expect("a valid object")
    })
}

fn any_checks() -> impl Strategy<Value = LimitChecks> {
    (any::<bool>(), any::<bool>(), any::<bool>()).prop_map(|(position, velocity, torque)| {
        LimitChecks {
            position,
            velocity,
            torque,
        }
    })
}

/// One random arm configuration and its task.
#[derive(Debug, Clone)]
struct Case {
    arm: Arm,
    object: Object,
    traj: crate::model::Trajectory,
    p: [f64; 2],
    positive: bool,
    arms_sharing: usize,
    gravity: (f64, f64),
    absolute: bool,
    limits: LimitChecks,
    keep_series: bool,
}

impl Case {
    fn config(&self) -> ArmConfig<'_> {
        ArmConfig::new(ArmConfigSpec {
            arm: &self.arm,
            p_contact_obj: Vector2::from(self.p),
            branch: if self.positive {
                Branch::Positive
            } else {
                Branch::Negative
            },
            object: &self.object,
            arms_sharing: self.arms_sharing,
            gravity: Vector2::new(self.gravity.0, self.gravity.1),
            power: if self.absolute {
                Power::Absolute
            } else {
                Power::Net
            },
            limits: self.limits,
        })
    }
}

fn any_case() -> impl Strategy<Value = Case> {
    (
        (any_arm(), any_object(), any_trajectory()),
        prop::array::uniform2(-0.4f64..0.4),
        any::<bool>(),
        1usize..4,
        (-3.0f64..3.0, -12.0f64..0.0),
        any::<bool>(),
        any_checks(),
        any::<bool>(),
    )
        .prop_map(
            |(
                (arm, object, traj),
                p,
                positive,
                arms_sharing,
                gravity,
                absolute,
                limits,
                keep_series,
            )| {
                Case {
                    arm,
                    object,
                    traj,
                    p,
                    positive,
                    arms_sharing,
                    gravity,
                    absolute,
                    limits,
                    keep_series,
                }
            },
        )
}

/// A track's verdict, and its numbers as bits.
fn bits(track: &Result<Track, Infeasible>) -> Result<Vec<u64>, Infeasible> {
    let t = track.as_ref().map_err(|e| *e)?;
    let mut out = vec![];
    for p in [&t.dexterity, &t.power] {
        out.extend([p.mean, p.max].map(f64::to_bits));
        out.extend(p.series.iter().flatten().map(|v| v.to_bits()));
        out.push(p.series.as_ref().map_or(u64::MAX, |s| s.len() as u64));
    }
    for peak in [t.peaks.velocity, t.peaks.torque] {
        out.push(peak.map_or(u64::MAX, f64::to_bits));
    }
    Ok(out)
}

/// No blocks: every sample by the per-sample path.
fn no_blocks(
    _: &rrr::Constants,
    _: &ArmConfig,
    _: &[Sample],
    _: &[f64],
    _: &mut TrackSums,
) -> Result<usize, Infeasible> {
    Ok(0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn the_fast_path_gives_the_straightforward_paths_answers(case in any_case()) {
        let (cfg, arm, traj, keep_series) = (case.config(), &case.arm, &case.traj, case.keep_series);
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        let fast = follow(&cfg, &samples, &w, keep_series);
        let direct = follow_reference(&cfg, &samples, &w, keep_series);
        let links = arm.links();
        let sin_q2 = |det: f64| (det / (links[0].length * links[1].length)).abs();
        let mut least = 1.0f64;
        for s in &samples {
            match (cfg.state(s), cfg.state_reference(s)) {
                (Ok(a), Ok(b)) => {
                    least = least.min(sin_q2(b.det_jacobian));
                    let tol = tolerance(sin_q2(b.det_jacobian));
                    prop_assert_eq!(a.q, b.q);
                    prop_assert!(close_to(tol, a.det_jacobian, b.det_jacobian));
                    for (x, y) in [(a.qdot, b.qdot), (a.qddot, b.qddot), (a.tau, b.tau)] {
                        // Each vector to RELATIVE of its largest component.
                        let scale = x.amax().max(y.amax());
                        prop_assert!((x - y).amax() <= tol * scale, "{x} vs {y} sin_q2 {} det {} qdot {}", sin_q2(b.det_jacobian), b.det_jacobian, b.qdot);
                    }
                }
                (a, b) => {
                    prop_assert_eq!(a.err(), b.err());
                    break;
                }
            }
        }
        let tol = tolerance(least);
        match (fast, direct) {
            (Ok(a), Ok(b)) => {
                prop_assert!(same_profile(tol, &a.dexterity, &b.dexterity), "D: {:?} vs {:?}", a.dexterity, b.dexterity);
                prop_assert!(same_profile(tol, &a.power, &b.power), "P: {:?} vs {:?}", a.power, b.power);
                prop_assert!(close_option(tol, a.peaks.velocity, b.peaks.velocity), "{:?} vs {:?}", a.peaks, b.peaks);
                prop_assert!(close_option(tol, a.peaks.torque, b.peaks.torque), "{:?} vs {:?}", a.peaks, b.peaks);
            }
            (a, b) => prop_assert_eq!(a, b),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The blocks (as this CPU runs them, and compiled for the baseline)
    /// give every number of the per-sample path bit for bit, and the same
    /// verdict.
    #[test]
    fn blocks_are_the_per_sample_path_bit_for_bit(case in any_case()) {
        let cfg = case.config();
        let samples = case.traj.all_samples();
        let w = case.traj.trapezoid_weights();
        let per_sample = bits(&rrr::follow_with(no_blocks, &cfg, &samples, &w, case.keep_series));
        for blocks in [rrr::blocks as rrr::Blocks, rrr::blocks_portable] {
            let got = bits(&rrr::follow_with(blocks, &cfg, &samples, &w, case.keep_series));
            prop_assert_eq!(&got, &per_sample);
        }
    }
}
