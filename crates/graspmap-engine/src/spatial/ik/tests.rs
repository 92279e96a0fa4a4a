//! Checks of the solver derived independently of it: forward kinematics of
//! every solution, known joint vectors recovered, a separately written UR
//! closed form, and a brute-force multi-start reference.

use super::*;
use crate::spatial::fixtures;
use crate::spatial::kinematics::world_from_tool;

fn never() -> AtomicBool {
    AtomicBool::new(false)
}

#[test]
fn each_fixture_arm_takes_the_route_its_geometry_admits() {
    let routes: Vec<(&str, Method)> = fixtures::all()
        .iter()
        .map(|(n, c)| (*n, Solver::new(c).method()))
        .collect();
    println!("{routes:?}");
    let analytic = |family, reversed| Method::Analytic { family, reversed };
    assert_eq!(routes[0], ("ur5", analytic(Family::ThreeParallel, false)));
    assert_eq!(routes[3], ("z1", analytic(Family::ThreeParallel, false)));
}

/// A small deterministic generator for test inputs (xorshift64*).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    fn joints(&mut self) -> Joints {
        Joints::from_fn(|_, _| self.uniform(-PI, PI))
    }
}

/// `σmin/σmax` of the Jacobian at `q`, by the SVD.
fn ratio(chain: &Chain, q: &Joints) -> f64 {
    let sv = crate::spatial::kinematics::jacobian(chain, q)
        .svd(false, false)
        .singular_values;
    sv.min() / sv.max()
}

/// Whether `a` and `b` are the same configuration (angles modulo 2π).
fn same_angles(a: &Joints, b: &Joints, tol: f64) -> bool {
    (0..6).all(|i| ((a[i] - b[i] + PI).rem_euclid(2.0 * PI) - PI).abs() < tol)
}

fn found(s: Solutions) -> Vec<Solution> {
    match s {
        Solutions::Found(v) => v,
        other => panic!("expected solutions, got {other:?}"),
    }
}

#[test]
fn every_solution_meets_the_target_and_the_known_joint_vector_is_among_them() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for (name, chain) in fixtures::all() {
        let solver = Solver::new(&chain);
        let mut tried = 0;
        while tried < 150 {
            let q = rng.joints();
            // Keep away from singular poses, where solutions merge.
            if ratio(&chain, &q) < 1e-4 {
                continue;
            }
            tried += 1;
            let target = world_from_tool(&chain, &q);
            let sols = found(solver.solve(&target, &[], &never()).expect("not cancelled"));
            assert!(sols.len() <= MAX_SOLUTIONS);
            for s in &sols {
                let at = world_from_tool(&chain, &s.q0);
                assert!(
                    (at.translation.vector - target.translation.vector).norm() <= 1e-10,
                    "{name}"
                );
                let dr = at.rotation * target.rotation.inverse();
                assert!(log3(&dr).norm() <= 1e-10, "{name}");
            }
            assert!(
                sols.iter().any(|s| same_angles(&s.q0, &q, 1e-7)),
                "{name}: {q} not among {:?}",
                sols.iter().map(|s| s.q0).collect::<Vec<_>>()
            );
        }
    }
}

/// Newton's method from thousands of starts, written apart from the solver:
/// a plain damped step `J⁻¹ e` clamped to 0.3 rad per joint, accepted at
/// 1e-10, non-singular solutions only.
fn brute_force(
    chain: &Chain,
    target: &IsometryMatrix3<f64>,
    starts: usize,
    rng: &mut Rng,
) -> Vec<Joints> {
    let mut out: Vec<Joints> = Vec::new();
    for _ in 0..starts {
        let mut q = rng.joints();
        for _ in 0..80 {
            let f = frames(chain, &q);
            let e = pose_error(target, &f.tool);
            if e.norm() < 1e-12 {
                break;
            }
            let Some(dq) = jacobian_of(chain, &f).lu().solve(&e) else {
                break;
            };
            let m = dq.amax();
            q += if m > 0.3 { dq * (0.3 / m) } else { dq };
        }
        let e = pose_error(target, &world_from_tool(chain, &q));
        if e.norm() < 1e-10
            && ratio(chain, &q) > 1e-6
            && !out.iter().any(|x| same_angles(x, &q, 1e-6))
        {
            out.push(q);
        }
    }
    out
}

#[test]
fn a_brute_force_search_finds_no_solution_the_solver_misses() {
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    for (name, chain) in fixtures::all() {
        let solver = Solver::new(&chain);
        for _ in 0..4 {
            let q = rng.joints();
            if ratio(&chain, &q) < 1e-3 {
                continue;
            }
            let target = world_from_tool(&chain, &q);
            let sols = found(solver.solve(&target, &[], &never()).expect("not cancelled"));
            let brute = brute_force(&chain, &target, 3000, &mut rng);
            for b in &brute {
                assert!(
                    sols.iter().any(|s| same_angles(&s.q0, b, 1e-6)),
                    "{name}: the brute force found {b}, the solver {} solutions",
                    sols.len()
                );
            }
            println!("{name}: solver {} brute force {}", sols.len(), brute.len());
        }
    }
}

/// The Kinova arm with offsets that break every closed-form family: a
/// general 6R chain.
fn general_6r() -> Chain {
    let mut spec = fixtures::kinova();
    let shift = |j: &mut crate::spatial::chain::JointSpec, d: [f64; 3]| {
        j.parent_from_joint.translation.vector += Vector3::from(d);
    };
    shift(&mut spec.joints[2], [0.03, 0.0, 0.02]);
    shift(&mut spec.joints[4], [0.02, 0.015, 0.0]);
    shift(&mut spec.joints[5], [0.0, 0.0, 0.025]);
    spec.joints[3].axis = Vector3::new(0.1, 0.0, 1.0);
    Chain::new(&spec).expect("valid")
}

#[test]
fn a_general_arm_is_searched_and_the_search_finds_what_brute_force_finds() {
    let chain = general_6r();
    let solver = Solver::new(&chain);
    assert_eq!(solver.method(), Method::Numerical);
    let mut rng = Rng(0x1234_5678_9ABC_DEF1);
    for _ in 0..3 {
        let q = rng.joints();
        if ratio(&chain, &q) < 1e-3 {
            continue;
        }
        let target = world_from_tool(&chain, &q);
        let sols = found(solver.solve(&target, &[], &never()).expect("not cancelled"));
        assert!(sols.iter().any(|s| same_angles(&s.q0, &q, 1e-7)));
        let brute = brute_force(&chain, &target, 4000, &mut rng);
        for b in &brute {
            assert!(
                sols.iter().any(|s| same_angles(&s.q0, b, 1e-6)),
                "missed {b}"
            );
        }
        println!("general: solver {} brute force {}", sols.len(), brute.len());
    }
}

#[test]
fn a_raised_stop_flag_ends_the_search() {
    let chain = general_6r();
    let target = world_from_tool(&chain, &Joints::from([0.1, 2.0, 1.0, 0.3, 2.0, 0.5]));
    let stop = AtomicBool::new(true);
    assert_eq!(
        Solver::new(&chain).solve(&target, &[], &stop),
        Err(Error::Cancelled)
    );
}

#[test]
fn a_pose_out_of_reach_is_unreachable() {
    for (name, chain) in fixtures::all() {
        let mut target = world_from_tool(&chain, &Joints::zeros());
        target.translation.vector = Vector3::new(5.0, 0.0, 0.0);
        let s = Solver::new(&chain)
            .solve(&target, &[], &never())
            .expect("not cancelled");
        assert_eq!(s, Solutions::Unreachable, "{name}");
    }
}

#[test]
fn representatives_centre_on_the_limits_midpoint_and_half_a_turn_goes_down() {
    // Kinova joint 2: limits [0.8203, 5.4629], mid 3.1416: an angle of
    // −0.1 is represented as 2π − 0.1 = 6.1832 (w = 3.0416 in [−π, π)),
    // which lies above the upper limit; 0.1 stays 0.1 (w = −3.0416), below
    // the lower one.
    let chain = Chain::new(&fixtures::kinova()).expect("valid");
    let m = mid(chain.joints()[1].motion);
    assert!((m - 0.5 * (0.820304748437 + 5.46288055874)).abs() < 1e-15);
    let rep = representative(&chain, &Joints::from([0.0, -0.1, 0.0, 0.0, 0.0, 0.0]));
    assert!((rep[1] - (2.0 * PI - 0.1)).abs() < 1e-12, "{}", rep[1]);
    assert!(outside_limits(&chain, &rep));
    let rep = representative(&chain, &Joints::from([0.0, 0.1, 0.0, 0.0, 0.0, 0.0]));
    assert!((rep[1] - 0.1).abs() < 1e-12, "{}", rep[1]);
    let inside = representative(&chain, &Joints::from([0.0, 2.0, 1.0, 0.0, 3.0, 0.0]));
    assert!(!outside_limits(&chain, &inside));
    // Continuous joints centre on 0; exactly mid + π goes to mid − π.
    assert!((offset(PI, 0.0) + PI).abs() < 1e-15);
    assert!((offset(-PI, 0.0) + PI).abs() < 1e-15);
    assert!((offset(PI - 2e-9, 0.0) - (PI - 2e-9)).abs() < 1e-15);
    assert!((offset(PI - 5e-10, 0.0) - (-PI - 5e-10)).abs() < 1e-15);
    assert!((offset(7.0, 0.0) - (7.0 - 2.0 * PI)).abs() < 1e-15);
}

#[test]
fn solutions_are_ordered_lexicographically_and_labelled_by_their_branch_joints() {
    let chain = Chain::new(&fixtures::ur5()).expect("valid");
    let q = Joints::from([0.4, -1.2, 1.5, -1.9, -1.4, 0.7]);
    let target = world_from_tool(&chain, &q);
    let sols = found(
        Solver::new(&chain)
            .solve(&target, &[2, 4], &never())
            .expect("not cancelled"),
    );
    assert_eq!(sols.len(), 8);
    for w in sols.windows(2) {
        assert_eq!(lexicographic(&w[0].q0, &w[1].q0), std::cmp::Ordering::Less);
    }
    for s in &sols {
        let sign = |v: f64| if v > -1e-9 { '+' } else { '-' };
        let expected: String = [sign(s.q0[2]), sign(s.q0[4])].iter().collect();
        assert_eq!(s.branch, expected);
        assert!(!s.outside_limits);
    }
    // The elbow and the wrist each flip between solution pairs: all four labels occur.
    let mut labels: Vec<&str> = sols.iter().map(|s| s.branch.as_str()).collect();
    labels.sort();
    labels.dedup();
    assert_eq!(labels, ["++", "+-", "-+", "--"]);
}

/// UR5's Denavit–Hartenberg table (Universal Robots' published parameters):
/// `T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`.
const UR5_D: [f64; 6] = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
const UR5_A: [f64; 6] = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
const UR5_ALPHA: [f64; 6] = [PI / 2.0, 0.0, 0.0, PI / 2.0, -PI / 2.0, 0.0];

fn dh(i: usize, theta: f64) -> nalgebra::Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = UR5_ALPHA[i].sin_cos();
    nalgebra::Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        UR5_A[i] * ct,
        st,
        ct * ca,
        -ct * sa,
        UR5_A[i] * st,
        0.0,
        sa,
        ca,
        UR5_D[i],
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn dh_forward(q: &Joints) -> nalgebra::Matrix4<f64> {
    (0..6).fold(nalgebra::Matrix4::identity(), |t, i| t * dh(i, q[i]))
}

/// Hawkins' closed form (K. Hawkins, "Analytic inverse kinematics for the
/// Universal Robots UR-5/UR-10 arms", 2013) for the DH pose `t06`: up to 8.
fn hawkins(t06: &nalgebra::Matrix4<f64>) -> Vec<Joints> {
    let [_, _, _, d4, _, d6] = UR5_D;
    let (a2, a3) = (UR5_A[1], UR5_A[2]);
    let p05 = t06 * nalgebra::Vector4::new(0.0, 0.0, -d6, 1.0);
    let psi = p05.y.atan2(p05.x);
    let phi = (d4 / p05.x.hypot(p05.y)).acos();
    let t60 = t06.try_inverse().expect("a pose");
    let mut out = Vec::new();
    for s1 in [1.0, -1.0] {
        let q1 = psi + s1 * phi + PI / 2.0;
        let (sn1, cs1) = q1.sin_cos();
        let c5 = (t06[(0, 3)] * sn1 - t06[(1, 3)] * cs1 - d4) / d6;
        for s5 in [1.0, -1.0] {
            let q5 = s5 * c5.clamp(-1.0, 1.0).acos();
            let sn5 = q5.sin();
            // X60, Y60: the first two columns of T60's rotation.
            let q6 = ((-t60[(1, 0)] * sn1 + t60[(1, 1)] * cs1) / sn5)
                .atan2((t60[(0, 0)] * sn1 - t60[(0, 1)] * cs1) / sn5);
            let t01 = dh(0, q1);
            let t45 = dh(4, q5);
            let t56 = dh(5, q6);
            let t14 = t01.try_inverse().expect("rigid")
                * t06
                * t56.try_inverse().expect("rigid")
                * t45.try_inverse().expect("rigid");
            let p13 = t14 * nalgebra::Vector4::new(0.0, -d4, 0.0, 1.0)
                - nalgebra::Vector4::new(0.0, 0.0, 0.0, 1.0);
            let n = p13.xyz().norm();
            let c3 = (n * n - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
            if c3.abs() > 1.0 {
                continue;
            }
            for s3 in [1.0, -1.0] {
                let q3 = s3 * c3.acos();
                let q2 = -p13.y.atan2(-p13.x) + (a3 * q3.sin() / n).asin();
                let t13 = dh(1, q2) * dh(2, q3);
                let t34 = t13.try_inverse().expect("rigid") * t14;
                let q4 = t34[(1, 0)].atan2(t34[(0, 0)]);
                out.push(Joints::from([q1, q2, q3, q4, q5, q6]));
            }
        }
    }
    out
}

#[test]
fn a_ur5_has_exactly_the_eight_solutions_of_hawkins_closed_form() {
    let chain = Chain::new(&fixtures::ur5()).expect("valid");
    let solver = Solver::new(&chain);
    // The URDF's base_link is the DH base turned by π about z (its `base`
    // link says so), and tool0 is DH frame 6: T_urdf(q) = Rz(π) T_dh(q),
    // checked at every joint vector below, to the URDF's rounding of π/2
    // (1.57079632679).
    let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), PI).to_homogeneous();
    let urdf = |q: &Joints| world_from_tool(&chain, q).to_homogeneous();
    let mut rng = Rng(0x5151_7777_0000_1234);
    let mut poses = 0;
    while poses < 40 {
        // Well inside the workspace: elbow bent, wrist away from its singularities.
        let q = Joints::from([
            rng.uniform(-PI, PI),
            rng.uniform(-2.5, -0.6),
            rng.uniform(0.6, 2.3),
            rng.uniform(-PI, PI),
            rng.uniform(0.5, 2.6),
            rng.uniform(-PI, PI),
        ]);
        let gap = (rz * dh_forward(&q) - urdf(&q)).abs().max();
        assert!(gap < 1e-10, "the frames relate: {gap} at {q}");
        let target = world_from_tool(&chain, &q);
        let t06 = rz.try_inverse().expect("rigid") * target.to_homogeneous();
        let closed: Vec<Joints> = hawkins(&t06);
        // Keep the poses where every closed-form solution is well conditioned.
        if closed.len() != 8 || closed.iter().any(|c| ratio(&chain, c) < 1e-3) {
            continue;
        }
        poses += 1;
        let sols = found(solver.solve(&target, &[], &never()).expect("not cancelled"));
        assert_eq!(sols.len(), 8);
        for c in &closed {
            assert!((rz * dh_forward(c) - urdf(c)).abs().max() < 1e-10);
            assert!(
                (urdf(c) - target.to_homogeneous()).abs().max() < 1e-9,
                "Hawkins meets the target"
            );
            assert!(
                sols.iter().any(|s| same_angles(&s.q0, c, 1e-7)),
                "{c} missing"
            );
        }
    }
}

/// Panda and xArm7 with another joint than 7 locked (at a value within its
/// limits): outside the closed-form families, so searched.
fn other_locks() -> Vec<(&'static str, Chain)> {
    let mut out = Vec::new();
    for (name, lock, value) in [
        ("panda j3", 2, 0.4),
        ("panda j5", 4, -0.6),
        ("xarm7 j3", 2, 0.5),
        ("xarm7 j1", 0, 0.2),
    ] {
        let mut spec = if name.starts_with("panda") {
            fixtures::panda()
        } else {
            fixtures::xarm7()
        };
        spec.joints[6].locked = None;
        spec.joints[lock].locked = Some(value);
        out.push((name, Chain::new(&spec).expect("valid")));
    }
    out
}

#[test]
fn seven_joint_arms_with_another_joint_locked_are_searched_completely() {
    let mut rng = Rng(0x0BAD_CAFE_1234_5678);
    for (name, chain) in other_locks() {
        let solver = Solver::new(&chain);
        println!("{name}: {:?}", solver.method());
        for _ in 0..3 {
            let q = rng.joints();
            if ratio(&chain, &q) < 1e-3 {
                continue;
            }
            let target = world_from_tool(&chain, &q);
            let sols = found(solver.solve(&target, &[], &never()).expect("not cancelled"));
            assert!(
                sols.iter().any(|s| same_angles(&s.q0, &q, 1e-7)),
                "{name}: the known vector"
            );
            let brute = brute_force(&chain, &target, 4000, &mut rng);
            let missed = brute
                .iter()
                .filter(|b| !sols.iter().any(|s| same_angles(&s.q0, b, 1e-6)))
                .count();
            println!(
                "{name}: solver {} brute force {} missed {missed}",
                sols.len(),
                brute.len()
            );
            assert_eq!(missed, 0, "{name}");
        }
    }
}

#[test]
fn the_search_counts_each_solution_once_towards_its_early_stop() {
    // xArm7 with joint 3 locked at this pose: rough ends of the same few
    // solutions once filled the 16 places of the early stop and hid the
    // eighth solution, b, which a brute-force search found (its Jacobian is
    // well conditioned: σmin/σmax = 0.027).
    let chain = other_locks().remove(2).1;
    let b = Joints::from([
        -0.01306064811496017,
        3.987370703410418,
        -0.12623751469497113,
        6.342051030919572,
        3.3036236887088295,
        3.717846914987061,
    ]);
    let target = world_from_tool(&chain, &b);
    let sols = found(
        Solver::new(&chain)
            .solve(&target, &[], &never())
            .expect("not cancelled"),
    );
    assert!(sols.iter().any(|s| same_angles(&s.q0, &b, 1e-7)));
    let mut rng = Rng(0x0123_4567_89AB_CDEF);
    let brute = brute_force(&chain, &target, 4000, &mut rng);
    assert_eq!(sols.len(), brute.len());
}
