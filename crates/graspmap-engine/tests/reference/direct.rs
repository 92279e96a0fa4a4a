//! The direct evaluation, written separately and literally from docs/model.md §2–§3:
//! for every configuration it builds the grasp matrix `G` and each arm's
//! `J*` at every sample, takes SVDs and pseudo-inverses, gets the torques
//! from the model's closed-form mass matrix (Christoffel symbols by finite
//! differences, gravity as the gradient of the potential), normalises over
//! the explicit list of feasible configurations and integrates the whole
//! integrand with the trapezoid rule. It reads the model through its public
//! accessors and calls nothing of the fast path.

use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};

use graspmap_engine::model::{Arm, Axis, Branch, Dexterity, Normalization, Power, Scenario};

/// Per-sample values of one configuration.
pub struct Direct {
    pub c: f64,
    /// `D_i(t_k)` per slot.
    pub dex: Vec<Vec<f64>>,
    /// `P_i(t_k)` per slot.
    pub pow: Vec<Vec<f64>>,
    /// Per slot, `[max |qdot_j| / velocity_limit_j, max |tau_j| / torque_limit_j]`
    /// over the samples and the limited joints (`None`: no joint limited).
    pub peaks: Vec<[Option<f64>; 2]>,
}

fn rot(a: f64) -> nalgebra::Matrix2<f64> {
    nalgebra::Matrix2::new(a.cos(), -a.sin(), a.sin(), a.cos())
}

/// The object's pose, velocity, acceleration at time t (docs/scenario.md axes).
fn object_at(sc: &Scenario, t: f64) -> [Vector3<f64>; 3] {
    let (t0, tf) = sc.trajectory().span();
    let s = t - t0;
    let span = tf - t0;
    let axis = |a: &Axis| -> [f64; 3] {
        let c = match *a {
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
        let p: f64 = (0..6).map(|i| c[i] * s.powi(i as i32)).sum();
        let v: f64 = (1..6).map(|i| i as f64 * c[i] * s.powi(i as i32 - 1)).sum();
        let a: f64 = (2..6)
            .map(|i| (i * (i - 1)) as f64 * c[i] * s.powi(i as i32 - 2))
            .sum();
        [p, v, a]
    };
    let [x, y, p] = sc.trajectory().axes().map(|a| axis(&a));
    [0, 1, 2].map(|d| Vector3::new(x[d], y[d], p[d]))
}

/// The augmented last link: (m3, I3, r3, delta) per docs/model.md §2.
fn augmented(arm: &Arm, share_m: f64, share_i: f64, p: Vector2<f64>) -> (f64, f64, f64, f64) {
    let l3 = &arm.links()[2];
    let obj = Vector2::new(l3.length(), 0.0) - rot(-arm.grasp_angle()) * p;
    let own = Vector2::new(l3.com(), 0.0);
    let m = l3.mass() + share_m;
    let com = (own * l3.mass() + obj * share_m) / m;
    let i = l3.inertia()
        + l3.mass() * (own - com).norm_squared()
        + share_i
        + share_m * (obj - com).norm_squared();
    (m, i, com.norm(), com.y.atan2(com.x))
}

/// docs/model.md §2's closed-form mass matrix of an arm (its first two links).
fn mass(arm: &Arm, aug: (f64, f64, f64, f64), q: &Vector3<f64>) -> Matrix3<f64> {
    let l = |i: usize| {
        let link = &arm.links()[i];
        (link.length(), link.mass(), link.com(), link.inertia())
    };
    closed_form_mass([l(0), l(1)], aug, q.as_slice())
}

/// docs/model.md §2's corrected closed-form 3R mass matrix: `first` holds
/// `(L, m, r, I)` of links 1 and 2, `aug` holds `(m3, I3, r3, delta)` of the
/// (augmented) last link.
pub fn closed_form_mass(
    first: [(f64, f64, f64, f64); 2],
    aug: (f64, f64, f64, f64),
    q: &[f64],
) -> Matrix3<f64> {
    let [(l1, m1, r1, i1), (l2, m2, r2, i2)] = first;
    let (m3, i3, r3, delta) = aug;
    let c2 = q[1].cos();
    let c3 = (q[2] + delta).cos();
    let c23 = (q[1] + q[2] + delta).cos();
    let m11 = i1
        + i2
        + i3
        + m1 * r1 * r1
        + m2 * (l1 * l1 + r2 * r2 + 2.0 * l1 * r2 * c2)
        + m3 * (l1 * l1
            + l2 * l2
            + r3 * r3
            + 2.0 * l1 * l2 * c2
            + 2.0 * l1 * r3 * c23
            + 2.0 * l2 * r3 * c3);
    let m12 = i2
        + i3
        + m2 * (r2 * r2 + l1 * r2 * c2)
        + m3 * (l2 * l2 + r3 * r3 + l1 * l2 * c2 + l1 * r3 * c23 + 2.0 * l2 * r3 * c3);
    let m13 = i3 + m3 * (r3 * r3 + l1 * r3 * c23 + l2 * r3 * c3);
    let m22 = i2 + i3 + m2 * r2 * r2 + m3 * (l2 * l2 + r3 * r3 + 2.0 * l2 * r3 * c3);
    let m23 = i3 + m3 * (r3 * r3 + l2 * r3 * c3);
    let m33 = i3 + m3 * r3 * r3;
    Matrix3::new(m11, m12, m13, m12, m22, m23, m13, m23, m33)
}

/// Potential energy `-Σ m g · p_c` from the CoM positions.
fn potential(arm: &Arm, aug: (f64, f64, f64, f64), q: &Vector3<f64>, g: Vector2<f64>) -> f64 {
    let e = |a: f64| Vector2::new(a.cos(), a.sin());
    let (a1, a12, a123) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let l = arm.links();
    let b = arm.base_in_world();
    let p1 = b + e(a1) * l[0].com();
    let p2 = b + e(a1) * l[0].length() + e(a12) * l[1].com();
    let p3 = b + e(a1) * l[0].length() + e(a12) * l[1].length() + e(a123 + aug.3) * aug.2;
    -(l[0].mass() * g.dot(&p1) + l[1].mass() * g.dot(&p2) + aug.0 * g.dot(&p3))
}

/// `tau = M qdd + C(q, qd) + g(q)` with Christoffel symbols of the first
/// kind and the gradient of the potential, both by central differences.
fn torques(
    arm: &Arm,
    aug: (f64, f64, f64, f64),
    q: &Vector3<f64>,
    qd: &Vector3<f64>,
    qdd: &Vector3<f64>,
    g: Vector2<f64>,
) -> Vector3<f64> {
    let h = 1e-6;
    let dm: Vec<Matrix3<f64>> = (0..3)
        .map(|k| {
            let mut qp = *q;
            qp[k] += h;
            let mut qm = *q;
            qm[k] -= h;
            (mass(arm, aug, &qp) - mass(arm, aug, &qm)) / (2.0 * h)
        })
        .collect();
    let mut tau = mass(arm, aug, q) * qdd;
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                tau[i] += (dm[k][(i, j)] - 0.5 * dm[i][(j, k)]) * qd[j] * qd[k];
            }
        }
        let mut qp = *q;
        qp[i] += h;
        let mut qm = *q;
        qm[i] -= h;
        tau[i] += (potential(arm, aug, &qp, g) - potential(arm, aug, &qm, g)) / (2.0 * h);
    }
    tau
}

/// `None` when infeasible at some sample; else every sample's terms.
pub fn direct(
    sc: &Scenario,
    arms: &[usize],
    cands: &[usize],
    branches: &[Branch],
) -> Option<Direct> {
    let n = arms.len();
    let st = sc.settings();
    let samples = sc.trajectory().samples();
    let (t0, tf) = sc.trajectory().span();
    let (mut dex, mut pow) = (vec![vec![]; n], vec![vec![]; n]);
    let mut peaks = vec![[None; 2]; n];
    let mut c = 0.0;
    for k in 0..samples {
        let t = t0 + k as f64 * (tf - t0) / (samples - 1) as f64;
        let [x, v, a] = object_at(sc, t);
        let r: Vec<Vector2<f64>> = cands
            .iter()
            .map(|&j| rot(x[2]) * sc.candidates()[j].point_in_object())
            .collect();
        let mut g = DMatrix::zeros(3, 3 * n);
        let block = |r: Vector2<f64>| Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -r.y, r.x, 1.0);
        for (j, rj) in r.iter().enumerate() {
            g.view_mut((0, 3 * j), (3, 3))
                .copy_from(&block(rj / st.length_scale()));
        }
        let sv = g.clone().svd(false, false).singular_values;
        c = sv.min() / sv.max();
        let ggt = &g * g.transpose();
        for (slot, &ai) in arms.iter().enumerate() {
            let arm = &sc.arms()[ai];
            let [l1, l2, l3] = [0, 1, 2].map(|i| arm.links()[i].length());
            let rj = r[slot];
            let ee = x.xy() + rj;
            let orient = x[2] + arm.grasp_angle();
            let w = ee - Vector2::new(orient.cos(), orient.sin()) * l3 - arm.base_in_world();
            let cc = (w.x * w.x + w.y * w.y + l1 * l1 - l2 * l2) / (2.0 * l1);
            let disc = w.x * w.x + w.y * w.y - cc * cc;
            if disc < 0.0 {
                return None;
            }
            let sign = if branches[slot] == Branch::Positive {
                1.0
            } else {
                -1.0
            };
            let t1 = w.y.atan2(w.x) + sign * disc.sqrt().atan2(cc);
            let t2 = (w.y - l1 * t1.sin()).atan2(w.x - l1 * t1.cos()) - t1;
            let q = Vector3::new(t1, t2, orient - t1 - t2);
            let (s1, s12, s123) = (t1.sin(), (t1 + t2).sin(), (t1 + t2 + q[2]).sin());
            let (c1, c12, c123) = (t1.cos(), (t1 + t2).cos(), (t1 + t2 + q[2]).cos());
            let jac = Matrix3::new(
                -(l1 * s1 + l2 * s12 + l3 * s123),
                -(l2 * s12 + l3 * s123),
                -l3 * s123,
                l1 * c1 + l2 * c12 + l3 * c123,
                l2 * c12 + l3 * c123,
                l3 * c123,
                1.0,
                1.0,
                1.0,
            );
            let jsv = jac.svd(false, false).singular_values;
            if jsv.min() / jsv.max() < 1e-9 {
                return None;
            }
            if let (true, Some(lim)) = (st.limits().position, arm.joint_limits()) {
                let wrap = |a: f64| {
                    let mut y = a % (2.0 * std::f64::consts::PI);
                    if y <= -std::f64::consts::PI {
                        y += 2.0 * std::f64::consts::PI
                    }
                    if y > std::f64::consts::PI {
                        y -= 2.0 * std::f64::consts::PI
                    }
                    y
                };
                if (0..3).any(|i| !(lim[i].min()..=lim[i].max()).contains(&wrap(q[i]))) {
                    return None;
                }
            }
            let gi = block(rj / st.length_scale());
            let jstar = match st.dexterity() {
                Dexterity::Contact => gi.transpose().pseudo_inverse(1e-15).expect("svd") * jac,
                Dexterity::Grasp => {
                    let gg: DMatrix<f64> = ggt.clone();
                    let inv = gg.try_inverse().expect("G G^T invertible");
                    let m3 = Matrix3::from_iterator(inv.iter().copied());
                    m3 * gi * jac
                }
            };
            dex[slot].push((jstar * jstar.transpose()).determinant());
            // Contact twist and its derivative.
            let vc = Vector3::new(v.x - v.z * rj.y, v.y + v.z * rj.x, v.z);
            let ac = Vector3::new(
                a.x - a.z * rj.y - v.z * v.z * rj.x,
                a.y + a.z * rj.x - v.z * v.z * rj.y,
                a.z,
            );
            let jinv = jac.try_inverse().expect("regular");
            let qd = jinv * vc;
            // docs/model.md: `|thetadot_j| > velocity_limit_j` fails.
            let velocity = |i: usize| arm.links()[i].velocity_limit();
            if st.limits().velocity && (0..3).any(|i| velocity(i).is_some_and(|l| qd[i].abs() > l))
            {
                return None;
            }
            let (w1, w12, w123) = (qd[0], qd[0] + qd[1], qd[0] + qd[1] + qd[2]);
            let jdot = Matrix3::new(
                -(l1 * c1 * w1 + l2 * c12 * w12 + l3 * c123 * w123),
                -(l2 * c12 * w12 + l3 * c123 * w123),
                -l3 * c123 * w123,
                -(l1 * s1 * w1 + l2 * s12 * w12 + l3 * s123 * w123),
                -(l2 * s12 * w12 + l3 * s123 * w123),
                -l3 * s123 * w123,
                0.0,
                0.0,
                0.0,
            );
            let qdd = jinv * (ac - jdot * qd);
            let aug = augmented(
                arm,
                sc.object().mass() / n as f64,
                sc.object().izz() / n as f64,
                sc.candidates()[cands[slot]].point_in_object(),
            );
            let tau = torques(arm, aug, &q, &qd, &qdd, st.gravity());
            let torque = |i: usize| arm.links()[i].torque_limit();
            if st.limits().torque && (0..3).any(|i| torque(i).is_some_and(|l| tau[i].abs() > l)) {
                return None;
            }
            for i in 0..3 {
                let [pv, pt] = &mut peaks[slot];
                if let Some(l) = velocity(i) {
                    *pv = Some(pv.map_or(qd[i].abs() / l, |p: f64| p.max(qd[i].abs() / l)));
                }
                if let Some(l) = torque(i) {
                    *pt = Some(pt.map_or(tau[i].abs() / l, |p: f64| p.max(tau[i].abs() / l)));
                }
            }
            pow[slot].push(match st.power() {
                Power::Net => qd.dot(&tau).abs(),
                Power::Absolute => (0..3).map(|i| (qd[i] * tau[i]).abs()).sum(),
            });
        }
    }
    Some(Direct { c, dex, pow, peaks })
}

/// A configuration: each slot's candidate and branch.
pub type Key = (Vec<usize>, Vec<Branch>);

/// Every configuration of the set, in lexicographic (candidates, branches)
/// order, with its `(mag, c, d, r)` or `None` when infeasible.
pub fn all_scores(sc: &Scenario, arms: &[usize]) -> Vec<(Key, Option<[f64; 4]>)> {
    let n = arms.len();
    let k = sc.candidates().len();
    let br = sc.settings().branches();
    let mut configs = vec![];
    let mut stack: Vec<Vec<usize>> = vec![vec![]];
    while let Some(prefix) = stack.pop() {
        if prefix.len() == n {
            configs.push(prefix);
            continue;
        }
        for c in (0..k).rev() {
            if !prefix.contains(&c) {
                let mut p = prefix.clone();
                p.push(c);
                stack.push(p);
            }
        }
    }
    let mut all = vec![];
    for cands in configs {
        let combos = br.len().pow(n as u32);
        for combo in 0..combos {
            let bs: Vec<Branch> = (0..n)
                .map(|i| br[(combo / br.len().pow((n - 1 - i) as u32)) % br.len()])
                .collect();
            all.push(((cands.clone(), bs.clone()), direct(sc, arms, &cands, &bs)));
        }
    }
    let t = sc.trajectory().samples();
    let w: Vec<f64> = (0..t)
        .map(|k| if k == 0 || k == t - 1 { 0.5 } else { 1.0 } / (t - 1) as f64)
        .collect();
    let feasible: Vec<&Direct> = all.iter().filter_map(|(_, d)| d.as_ref()).collect();
    let max_at = |f: &dyn Fn(&Direct) -> f64| feasible.iter().map(|d| f(d)).fold(0.0_f64, f64::max);
    let mut dmax = vec![vec![0.0; t]; n];
    let mut pmax = vec![vec![0.0; t]; n];
    for i in 0..n {
        for s in 0..t {
            match sc.settings().normalization() {
                Normalization::Global => {
                    dmax[i][s] = max_at(&|d| d.dex[i].iter().copied().fold(0.0, f64::max));
                    pmax[i][s] = max_at(&|d| d.pow[i].iter().copied().fold(0.0, f64::max));
                }
                Normalization::PerInstant => {
                    dmax[i][s] = max_at(&|d| d.dex[i][s]);
                    pmax[i][s] = max_at(&|d| d.pow[i][s]);
                }
            }
        }
        for m in [&mut dmax[i], &mut pmax[i]] {
            let top = m.iter().copied().fold(0.0, f64::max);
            for v in m.iter_mut() {
                if *v < 1e-12 * top {
                    *v = 0.0;
                }
            }
        }
    }
    let wt = sc.settings().weights();
    all.into_iter()
        .map(|(key, d)| {
            let scores = d.map(|d| {
                let mut acc = [0.0; 4];
                for s in 0..t {
                    let div = |x: f64, m: f64| if m == 0.0 { 0.0 } else { x / m };
                    let di: f64 =
                        (0..n).map(|i| div(d.dex[i][s], dmax[i][s])).sum::<f64>() / n as f64;
                    let ri: f64 = (0..n)
                        .map(|i| 1.0 - div(d.pow[i][s], pmax[i][s]))
                        .sum::<f64>()
                        / n as f64;
                    let integrand = wt.c() * d.c + wt.d() * di + wt.r() * ri;
                    acc[0] += w[s] * integrand;
                    acc[1] += w[s] * d.c;
                    acc[2] += w[s] * di;
                    acc[3] += w[s] * ri;
                }
                acc
            });
            (key, scores)
        })
        .collect()
}
