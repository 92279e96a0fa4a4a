//! The direct spatial evaluation, written separately and literally from the
//! model (docs/model.md §6 and §3): the object's motion
//! from its polynomials and the angular velocity as the sum of the three
//! Euler axes' rates; each listed solution tracked by its own Newton loop
//! with the reasons in their order; for every configuration and sample the
//! 6 × 6n `G` (and `diag(I3, (R S_obj)ᵀ) G` in the Euler reading), `C` by its
//! SVD, each `J*` with the pseudo-inverse (`contact`) or `(G Gᵀ)⁻¹ G_i J_i`
//! (`grasp`), `D = det(J* J*ᵀ)`, torques from the Newton–Euler algorithm with
//! the object's share placed by the chain's payload rule, the explicit
//! normalisation over the list of feasible configurations and the trapezoid
//! integral of the whole integrand. It reads the set through its public
//! fields and shares with the fast path only the primitives checked in the
//! engine's unit tests against finite differences and Pinocchio (forward
//! kinematics, the Jacobian, its drift, Newton–Euler) and the IK solutions
//! at t0 (the definition of the listed set).

use nalgebra::{DMatrix, Isometry3, Matrix3, Matrix6, Rotation3, Vector3, Vector6};

use graspmap_engine::model::{Axis, Dexterity, Normalization, Power};
use graspmap_engine::spatial::chain::Chain;
use graspmap_engine::spatial::dynamics::inverse_dynamics;
use graspmap_engine::spatial::ik::{Solutions, Solver};
use graspmap_engine::spatial::kinematics::{drift, jacobian, world_from_tool, Joints};
use graspmap_engine::spatial::plan::SetSpec;
use graspmap_engine::spatial::track::AngularRates;
use graspmap_engine::track::Reason;

/// The object's state at one time.
struct Object {
    p: Vector3<f64>,
    v: Vector3<f64>,
    a: Vector3<f64>,
    rot: Matrix3<f64>,
    omega: Vector3<f64>,
    alpha: Vector3<f64>,
    /// roll, pitch.
    roll: f64,
    pitch: f64,
}

fn axis_at(axis: &Axis, s: f64, span: f64) -> [f64; 3] {
    let c = match *axis {
        Axis::Constant(v) => [v, 0.0, 0.0, 0.0, 0.0, 0.0],
        Axis::Quintic(c) => c,
        Axis::RestToRest { from, to } => {
            let h = to - from;
            [
                from,
                0.0,
                0.0,
                10.0 * h / span.powi(3),
                -15.0 * h / span.powi(4),
                6.0 * h / span.powi(5),
            ]
        }
    };
    let p = (0..6).map(|i| c[i] * s.powi(i as i32)).sum();
    let v = (1..6).map(|i| i as f64 * c[i] * s.powi(i as i32 - 1)).sum();
    let a = (2..6)
        .map(|i| (i * (i - 1)) as f64 * c[i] * s.powi(i as i32 - 2))
        .sum();
    [p, v, a]
}

fn object_at(spec: &SetSpec, t: f64) -> Object {
    let tr = spec.trajectory;
    let ax: Vec<[f64; 3]> = tr
        .axes
        .iter()
        .map(|a| axis_at(a, t - tr.t0, tr.tf - tr.t0))
        .collect();
    let [roll, pitch, yaw] = [ax[3], ax[4], ax[5]];
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw[0]).into_inner();
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), pitch[0]).into_inner();
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), roll[0]).into_inner();
    // omega = yawdot z + pitchdot Rz y + rolldot Rz Ry x.
    let (ez, ey, ex) = (Vector3::z(), rz * Vector3::y(), rz * ry * Vector3::x());
    let w_zy = ez * yaw[1] + ey * pitch[1];
    let omega = w_zy + ex * roll[1];
    let alpha = ez * yaw[2]
        + ey * pitch[2]
        + (ez * yaw[1]).cross(&ey) * pitch[1]
        + ex * roll[2]
        + w_zy.cross(&ex) * roll[1];
    Object {
        p: Vector3::new(ax[0][0], ax[1][0], ax[2][0]),
        v: Vector3::new(ax[0][1], ax[1][1], ax[2][1]),
        a: Vector3::new(ax[0][2], ax[1][2], ax[2][2]),
        rot: rz * ry * rx,
        omega,
        alpha,
        roll: roll[0],
        pitch: pitch[0],
    }
}

fn times(spec: &SetSpec) -> Vec<f64> {
    let tr = spec.trajectory;
    let n = tr.samples - 1;
    (0..tr.samples)
        .map(|k| tr.t0 + k as f64 * (tr.tf - tr.t0) / n as f64)
        .collect()
}

/// One feasible sample of an arm configuration.
#[derive(Clone)]
struct ArmSample {
    jac: Matrix6<f64>,
    qdot: Joints,
    tau: Joints,
}

/// The rotation vector of a rotation matrix away from a half turn: the
/// axis from the antisymmetric part `v = (m32 − m23, m13 − m31, m21 − m12)
/// = 2 sin θ u`, the angle `atan2(|v|/2, (tr − 1)/2)`.
fn rotation_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    );
    let s = 0.5 * v.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    let angle = s.atan2(0.5 * (m.trace() - 1.0));
    v * (0.5 * angle / s)
}

/// Newton's method to 1e-11 m and rad in at most 50 steps.
fn converge(chain: &Chain, target: &(Vector3<f64>, Matrix3<f64>), mut q: Joints) -> Option<Joints> {
    for step in 0..=50 {
        let at = world_from_tool(chain, &q);
        let ep = target.0 - at.translation.vector;
        let er = rotation_vector(&(target.1 * at.rotation.matrix().transpose()));
        if ep.norm() <= 1e-11 && er.norm() <= 1e-11 {
            return Some(q);
        }
        if step == 50 {
            return None;
        }
        let mut e = Vector6::zeros();
        e.fixed_rows_mut::<3>(0).copy_from(&ep);
        e.fixed_rows_mut::<3>(3).copy_from(&er);
        q += jacobian(chain, &q).try_inverse()? * e;
    }
    None
}

/// The arm configuration (slot, contact, solution from `q0`) along the
/// task, or its first failure `(reason, t)`.
fn follow(
    spec: &SetSpec,
    slot: usize,
    contact: &nalgebra::IsometryMatrix3<f64>,
    tip_from_tool: &Isometry3<f64>,
    q0: Joints,
) -> Result<Vec<ArmSample>, (Reason, f64)> {
    let chain = &spec.arms[slot].chain;
    let c = Isometry3::from_parts(
        contact.translation,
        nalgebra::UnitQuaternion::from_rotation_matrix(&contact.rotation),
    );
    let bodies = chain.bodies_with_payload(
        &spec.object.share(spec.arms.len()),
        &(tip_from_tool * c.inverse()),
    );
    let mut out = Vec::new();
    // (t, q, qdot, qddot, det J) of the previous sample.
    let mut prev: Option<(f64, Joints, Joints, Joints, f64)> = None;
    for t in times(spec) {
        let o = object_at(spec, t);
        let r = o.rot * contact.translation.vector;
        let target = (o.p + r, o.rot * contact.rotation.matrix());
        let mut twist = Vector6::zeros();
        twist
            .fixed_rows_mut::<3>(0)
            .copy_from(&(o.v + o.omega.cross(&r)));
        twist.fixed_rows_mut::<3>(3).copy_from(&o.omega);
        let mut acc = Vector6::zeros();
        acc.fixed_rows_mut::<3>(0)
            .copy_from(&(o.a + o.alpha.cross(&r) + o.omega.cross(&o.omega.cross(&r))));
        acc.fixed_rows_mut::<3>(3).copy_from(&o.alpha);
        let start = match prev {
            None => q0,
            Some((t1, q, qd, qdd, _)) => q + qd * (t - t1) + qdd * (0.5 * (t - t1) * (t - t1)),
        };
        let q = converge(chain, &target, start).ok_or((Reason::Unreachable, t))?;
        if prev.is_some() && (q - start).amax() > 0.5 {
            return Err((Reason::Unreachable, t));
        }
        if spec.angular_rates == AngularRates::Euler && o.pitch.cos().abs() < 1e-6 {
            return Err((Reason::Singular, t));
        }
        let jac = jacobian(chain, &q);
        let det = jac.determinant();
        let sv = jac.svd(false, false).singular_values;
        if prev.is_some_and(|p| p.4 * det < 0.0) || sv.min() / sv.max() < 1e-9 {
            return Err((Reason::Singular, t));
        }
        let joints = chain.joints();
        if spec.limits.position
            && (0..6).any(|j| {
                joints[j]
                    .motion
                    .bounds()
                    .is_some_and(|(lo, hi)| q[j] < lo - 1e-9 || q[j] > hi + 1e-9)
            })
        {
            return Err((Reason::JointLimit, t));
        }
        let inv = jac.try_inverse().ok_or((Reason::Singular, t))?;
        let qdot = inv * twist;
        let qddot = inv * (acc - drift(chain, &q, &qdot));
        let over = |v: &Joints, limit: &dyn Fn(usize) -> Option<f64>| {
            (0..6).any(|j| limit(j).is_some_and(|l| v[j].abs() > l))
        };
        if spec.limits.velocity && over(&qdot, &|j| joints[j].velocity_limit) {
            return Err((Reason::VelocityLimit, t));
        }
        let tau = inverse_dynamics(chain, &bodies, &q, &qdot, &qddot, &spec.gravity);
        if spec.limits.torque && over(&tau, &|j| joints[j].torque_limit) {
            return Err((Reason::TorqueLimit, t));
        }
        out.push(ArmSample { jac, qdot, tau });
        prev = Some((t, q, qdot, qddot, det));
    }
    Ok(out)
}

fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// A configuration: its candidates and solution numbers, slot by slot.
pub type Key = (Vec<usize>, Vec<usize>);

/// A feasible configuration's `C(t_k)` and each arm's `D_i(t_k)`, `P_i(t_k)`.
struct Series {
    c: Vec<f64>,
    dex: Vec<Vec<f64>>,
    pow: Vec<Vec<f64>>,
}

/// The reference's answer for a set.
pub struct Reference {
    /// Every configuration in lexicographic order, with `[mag, c, d, r]`
    /// when feasible.
    pub configurations: Vec<(Key, Option<[f64; 4]>)>,
    /// Every infeasible arm configuration `(slot, candidate, number)` once
    /// (`None`: no listed solution), with its reason and time.
    pub infeasible: Vec<(usize, usize, Option<usize>, Reason, f64)>,
    /// Every feasible arm configuration `(slot, candidate, number)` with its
    /// peak velocity and torque ratios.
    pub peaks: Vec<(ArmKey, [Option<f64>; 2])>,
}

/// An arm configuration: slot, candidate, solution number.
pub type ArmKey = (usize, usize, usize);

/// The largest `|v_j| / limit_j` over the samples and the joints that have
/// a limit (`None` when none has one).
fn peak(
    samples: &[ArmSample],
    value: impl Fn(&ArmSample) -> Joints,
    limit: impl Fn(usize) -> Option<f64>,
) -> Option<f64> {
    let mut out: Option<f64> = None;
    for s in samples {
        let v = value(s);
        for j in 0..6 {
            if let Some(l) = limit(j) {
                let ratio = v[j].abs() / l;
                out = Some(out.map_or(ratio, |o| o.max(ratio)));
            }
        }
    }
    out
}

/// The configurations of `spec` (`tools[i]` slot `i`'s `tip_from_tool`).
pub fn evaluate(spec: &SetSpec, tools: &[Isometry3<f64>]) -> Reference {
    let n = spec.arms.len();
    let k = spec.candidates.len();
    let t0 = object_at(spec, spec.trajectory.t0);
    // Per slot and candidate: the listed numbers and their tracks.
    type Listed = Vec<(usize, Result<Vec<ArmSample>, (Reason, f64)>)>;
    let mut listed: Vec<Vec<Listed>> = vec![];
    let mut infeasible = vec![];
    let mut peaks = vec![];
    for (slot, (arm, tool)) in spec.arms.iter().zip(tools).enumerate() {
        let mut row = vec![];
        for (cand, contact) in spec.candidates.iter().enumerate() {
            let target = nalgebra::IsometryMatrix3::from_parts(
                (t0.p + t0.rot * contact.translation.vector).into(),
                Rotation3::from_matrix_unchecked(t0.rot * contact.rotation.matrix()),
            );
            let never = std::sync::atomic::AtomicBool::new(false);
            let found = match Solver::new(&arm.chain)
                .solve(&target, &arm.branch_joints, &never)
                .expect("not stopped")
            {
                Solutions::Found(v) => v,
                Solutions::Unreachable => {
                    infeasible.push((slot, cand, None, Reason::Unreachable, spec.trajectory.t0));
                    vec![]
                }
                Solutions::Singular => {
                    infeasible.push((slot, cand, None, Reason::Singular, spec.trajectory.t0));
                    vec![]
                }
            };
            let mut here = vec![];
            for (number, s) in found.iter().enumerate() {
                if arm
                    .branches
                    .as_ref()
                    .is_some_and(|b| !b.contains(&s.branch))
                {
                    continue;
                }
                let track = follow(spec, slot, contact, tool, s.q0);
                match &track {
                    Err((reason, t)) => infeasible.push((slot, cand, Some(number), *reason, *t)),
                    Ok(samples) => {
                        let joints = arm.chain.joints();
                        peaks.push((
                            (slot, cand, number),
                            [
                                peak(samples, |s| s.qdot, |j| joints[j].velocity_limit),
                                peak(samples, |s| s.tau, |j| joints[j].torque_limit),
                            ],
                        ));
                    }
                }
                here.push((number, track));
            }
            row.push(here);
        }
        listed.push(row);
    }
    // Every assignment of distinct candidates, then every solution combination.
    let mut configs: Vec<Vec<usize>> = vec![vec![]];
    for _ in 0..n {
        configs = configs
            .into_iter()
            .flat_map(|p| {
                (0..k)
                    .filter(|c| !p.contains(c))
                    .map(|c| [p.clone(), vec![c]].concat())
                    .collect::<Vec<_>>()
            })
            .collect();
    }
    let times = times(spec);
    let tcount = times.len();
    // Per configuration: C(t) and each arm's D(t), P(t), or None.
    let mut all: Vec<(Key, Option<Series>)> = vec![];
    for cands in &configs {
        let mut combos: Vec<Vec<usize>> = vec![vec![]];
        for (slot, &c) in cands.iter().enumerate() {
            combos = combos
                .into_iter()
                .flat_map(|p| {
                    (0..listed[slot][c].len()).map(move |i| [p.clone(), vec![i]].concat())
                })
                .collect();
        }
        for combo in combos {
            let numbers: Vec<usize> = (0..n).map(|s| listed[s][cands[s]][combo[s]].0).collect();
            let tracks: Option<Vec<&Vec<ArmSample>>> = (0..n)
                .map(|s| listed[s][cands[s]][combo[s]].1.as_ref().ok())
                .collect();
            let terms = tracks.map(|tracks| {
                let (mut c, mut dex, mut pow) = (vec![], vec![vec![]; n], vec![vec![]; n]);
                for (i, &t) in times.iter().enumerate() {
                    let o = object_at(spec, t);
                    let mut g = DMatrix::zeros(6, 6 * n);
                    for (j, &cand) in cands.iter().enumerate() {
                        let r =
                            o.rot * spec.candidates[cand].translation.vector / spec.length_scale;
                        let mut b = Matrix6::identity();
                        b.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&r));
                        g.view_mut((0, 6 * j), (6, 6)).copy_from(&b);
                    }
                    if spec.angular_rates == AngularRates::Euler {
                        let (sr, cr) = o.roll.sin_cos();
                        let (sp, cp) = o.pitch.sin_cos();
                        let s_obj =
                            Matrix3::new(1.0, 0.0, -sp, 0.0, cr, cp * sr, 0.0, -sr, cp * cr);
                        let mut left = DMatrix::identity(6, 6);
                        left.view_mut((3, 3), (3, 3))
                            .copy_from(&(o.rot * s_obj).transpose());
                        g = left * g;
                    }
                    let sv = g.clone().svd(false, false).singular_values;
                    c.push(sv.min() / sv.max());
                    let ggt = &g * g.transpose();
                    for s in 0..n {
                        let jac = DMatrix::from_column_slice(6, 6, tracks[s][i].jac.as_slice());
                        let gi = g.view((0, 6 * s), (6, 6)).into_owned();
                        let jstar = match spec.dexterity {
                            Dexterity::Contact => {
                                gi.transpose().pseudo_inverse(1e-15).expect("svd") * jac
                            }
                            Dexterity::Grasp => {
                                ggt.clone().try_inverse().expect("invertible") * gi * jac
                            }
                        };
                        dex[s].push((&jstar * jstar.transpose()).determinant());
                        let (qd, tau) = (tracks[s][i].qdot, tracks[s][i].tau);
                        pow[s].push(match spec.power {
                            Power::Net => qd.dot(&tau).abs(),
                            Power::Absolute => (0..6).map(|j| (qd[j] * tau[j]).abs()).sum(),
                        });
                    }
                }
                Series { c, dex, pow }
            });
            all.push(((cands.clone(), numbers), terms));
        }
    }
    // The maxima over the feasible configurations.
    let feasible: Vec<&Series> = all.iter().filter_map(|(_, t)| t.as_ref()).collect();
    let mut dmax = vec![vec![0.0; tcount]; n];
    let mut pmax = vec![vec![0.0; tcount]; n];
    for s in 0..n {
        for i in 0..tcount {
            for f in &feasible {
                let (d, p) = match spec.normalization {
                    Normalization::Global => (
                        f.dex[s].iter().copied().fold(0.0, f64::max),
                        f.pow[s].iter().copied().fold(0.0, f64::max),
                    ),
                    Normalization::PerInstant => (f.dex[s][i], f.pow[s][i]),
                };
                dmax[s][i] = f64::max(dmax[s][i], d);
                pmax[s][i] = f64::max(pmax[s][i], p);
            }
        }
        for m in [&mut dmax[s], &mut pmax[s]] {
            let top = m.iter().copied().fold(0.0, f64::max);
            for v in m.iter_mut() {
                if *v < 1e-12 * top {
                    *v = 0.0;
                }
            }
        }
    }
    let w: Vec<f64> = (0..tcount)
        .map(|i| if i == 0 || i == tcount - 1 { 0.5 } else { 1.0 } / (tcount - 1) as f64)
        .collect();
    let wt = spec.weights;
    let div = |x: f64, m: f64| if m == 0.0 { 0.0 } else { x / m };
    let configurations = all
        .into_iter()
        .map(|(key, terms)| {
            let scores = terms.map(|Series { c, dex, pow }| {
                let mut acc = [0.0; 4];
                for i in 0..tcount {
                    let d = (0..n).map(|s| div(dex[s][i], dmax[s][i])).sum::<f64>() / n as f64;
                    let r = (0..n)
                        .map(|s| 1.0 - div(pow[s][i], pmax[s][i]))
                        .sum::<f64>()
                        / n as f64;
                    acc[0] += w[i] * (wt.c() * c[i] + wt.d() * d + wt.r() * r);
                    acc[1] += w[i] * c[i];
                    acc[2] += w[i] * d;
                    acc[3] += w[i] * r;
                }
                acc
            });
            (key, scores)
        })
        .collect();
    Reference {
        configurations,
        infeasible,
        peaks,
    }
}
