//! Rotation-minimizing frames along a yarn curve.
//!
//! How it works: seed §6 propagates a first frame along the curve by rotating it from tangent to
//! tangent (parallel transport). The accurate modern form of that idea is the *double reflection*
//! method of Wang, Jüttler, Zheng & Liu, "Computation of Rotation Minimizing Frames", ACM TOG
//! 27(1), 2008, Algorithm 1: reflect the frame in the bisector plane of the chord `x_{i+1} − x_i`,
//! then in the plane that takes the reflected tangent to `t_{i+1}`. It is exact for circles and
//! has fourth-order accuracy in general. The first normal is the Frenet normal where curvature
//! exists, else any unit vector ⟂ T. Zero-length chords copy the frame. For a closed loop the
//! frame that comes back to the start differs from the first by the holonomy angle φ; each frame
//! i is turned by −φ·s_i/L about its tangent so the loop closes without a seam.
//! Inside a segment the GPU and CPU both use [`frame_normal`].
//!
//! Over an animation (reference §3.6 and §6 pitfall 1) the frames of a moved curve are not
//! rebuilt along the curve, which would start again from a Frenet normal that flips where the
//! curvature changes sign: each control point's normal is carried from the pose before
//! ([`transport_normals`]). The rotation that carries it is the one that best moves the point's
//! neighbourhood (its control points `i−2 … i+2` about their centroid, and its tangent) from the
//! old pose onto the new, in closed form (Horn 1987, [`fit_rotation`]); the carried normal is
//! then made ⟂ to the new tangent. A rigid motion is recovered exactly (so every fiber moves
//! rigidly with it); where the neighbourhood is a straight line the rotation about it is unseen
//! and the fit adds none of it (the smallest rotation: parallel transport in time). Frames never
//! flip: each step turns them by the neighbourhood's own rotation since the pose before.

use glam::{DQuat, DVec3, Quat, Vec3};

/// Any unit vector perpendicular to the unit vector `t`.
pub fn any_perpendicular(t: Vec3) -> Vec3 {
    let helper = if t.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    t.cross(helper).normalize()
}

/// The normal to start a frame with: Frenet `N = (V×Q)×V / |…|` where the curve bends
/// (seed §6), else any perpendicular.
pub fn initial_normal(velocity: Vec3, acceleration: Vec3) -> Vec3 {
    let t = velocity.normalize_or_zero();
    if t == Vec3::ZERO {
        return Vec3::X;
    }
    let n = velocity.cross(acceleration).cross(velocity);
    if n.length_squared() > 1e-12 * velocity.length_squared().powi(3).max(1e-30) {
        let n = n.normalize();
        if n.is_finite() {
            return n;
        }
    }
    any_perpendicular(t)
}

/// One double-reflection step (Wang et al. 2008, Alg. 1): the normal at `x1` with tangent `t1`,
/// given the normal `r0` at `x0` with tangent `t0`. All tangents are unit.
pub fn double_reflection(x0: Vec3, t0: Vec3, r0: Vec3, x1: Vec3, t1: Vec3) -> Vec3 {
    let v1 = (x1 - x0).as_dvec3();
    let c1 = v1.length_squared();
    let (r0d, t0d, t1d) = (r0.as_dvec3(), t0.as_dvec3(), t1.as_dvec3());
    let (r_l, t_l) = if c1 > 1e-24 {
        (
            r0d - (2.0 / c1) * v1.dot(r0d) * v1,
            t0d - (2.0 / c1) * v1.dot(t0d) * v1,
        )
    } else {
        (r0d, t0d)
    };
    let v2 = t1d - t_l;
    let c2 = v2.length_squared();
    let r1 = if c2 > 1e-24 {
        r_l - (2.0 / c2) * v2.dot(r_l) * v2
    } else {
        r_l
    };
    orthonormalize(r1.as_vec3(), t1)
}

/// `r` made unit and perpendicular to the unit `t` (any perpendicular if `r` ∥ `t`).
pub fn orthonormalize(r: Vec3, t: Vec3) -> Vec3 {
    let n = r - r.dot(t) * t;
    let len = n.length();
    if len > 1e-6 && len.is_finite() {
        n / len
    } else {
        any_perpendicular(t)
    }
}

/// Rotation-minimizing normals at every point. `tangents` are unit. For `closed` curves the
/// segment from the last point back to the first is included and the holonomy is spread by
/// arc length `s` (one entry per point, `s[0] = 0`, `total` = loop length).
pub fn rotation_minimizing_normals(
    points: &[Vec3],
    tangents: &[Vec3],
    first_normal: Vec3,
    closed: bool,
    s: &[f32],
    total: f32,
) -> Vec<Vec3> {
    let n = points.len();
    let mut normals = Vec::with_capacity(n);
    if n == 0 {
        return normals;
    }
    normals.push(orthonormalize(first_normal, tangents[0]));
    for i in 1..n {
        let r = double_reflection(
            points[i - 1],
            tangents[i - 1],
            normals[i - 1],
            points[i],
            tangents[i],
        );
        normals.push(r);
    }
    if closed && n > 1 && total > 0.0 {
        let back = double_reflection(
            points[n - 1],
            tangents[n - 1],
            normals[n - 1],
            points[0],
            tangents[0],
        );
        let phi = holonomy_angle(back, normals[0], tangents[0]);
        for i in 0..n {
            let q = Quat::from_axis_angle(tangents[i], phi * s[i] / total);
            normals[i] = orthonormalize(q * normals[i], tangents[i]);
        }
    }
    normals
}

/// The signed angle about `t` that turns `from` onto `to` (both ⟂ `t`).
pub fn holonomy_angle(from: Vec3, to: Vec3, t: Vec3) -> f32 {
    from.cross(to).dot(t).atan2(from.dot(to))
}

/// The frame normal inside a segment: the end normals blended by `t` and made ⟂ to the
/// segment's unit tangent `tangent` there. Twin: `shaders/curve/frame.glsl frame_normal`.
pub fn frame_normal(n0: Vec3, n1: Vec3, tangent: Vec3, t: f32) -> Vec3 {
    orthonormalize(n0.lerp(n1, t), tangent)
}

/// The rotation that best takes the points `from` onto `to` in the least-squares sense, each
/// set about its own centroid, with the unit tangents `t_from → t_to` as one more pair weighted
/// by the points' spread. Horn, "Closed-form solution of absolute orientation using unit
/// quaternions", JOSA A 4(4), 1987, §4: the unit quaternion is the eigenvector of the largest
/// eigenvalue of the symmetric 4×4 matrix `N` built from `S_ab = Σ from_a · to_b` (eq. in §4.A).
/// `N + μ e₀e₀ᵀ` (μ = 1e-9·trace scale, e₀ the identity quaternion) breaks the tie where the
/// neighbourhood is a straight line (the rotation about it is unseen) towards the smallest
/// rotation, and moves a well-posed answer by ~1e-9 only. In f64: the eigenvector in closed
/// form ([`dominant_eigenvector`], QCP), by Jacobi sweeps where the largest eigenvalue is
/// (nearly) double.
pub fn fit_rotation(from: &[Vec3], to: &[Vec3], t_from: Vec3, t_to: Vec3) -> DQuat {
    let mut basis = IDENTITY4;
    fit_rotation_from(from, to, t_from, t_to, &mut basis)
}

const IDENTITY4: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Horn's symmetric 4×4 matrix `N` (§4.A) of the pairs `from → to` about their centroids plus
/// the tangent pair, with the identity tie-break of [`fit_rotation`].
fn horn_matrix(from: &[Vec3], to: &[Vec3], t_from: Vec3, t_to: Vec3) -> [[f64; 4]; 4] {
    let k = from.len().min(to.len());
    let mean = |v: &[Vec3]| v[..k].iter().map(|p| p.as_dvec3()).sum::<DVec3>() / k.max(1) as f64;
    let (cf, ct) = (mean(from), mean(to));
    let mut s = [[0.0f64; 3]; 3];
    let mut add = |p: DVec3, q: DVec3, w: f64| {
        for (a, row) in s.iter_mut().enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                *v += w * p[a] * q[b];
            }
        }
    };
    let mut spread = 0.0;
    for (p, q) in from[..k].iter().zip(&to[..k]) {
        let (p, q) = (p.as_dvec3() - cf, q.as_dvec3() - ct);
        spread += 0.5 * (p.length_squared() + q.length_squared());
        add(p, q, 1.0);
    }
    let w = (spread / k.max(1) as f64).max(1e-30);
    add(t_from.as_dvec3(), t_to.as_dvec3(), w);
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let mut n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    n[0][0] += 1e-9 * (spread + w);
    n
}

/// [`fit_rotation`] with the Jacobi sweeps (when they are needed) started from `basis` (rows: orthonormal vectors,
/// e.g. the eigenvectors of the neighbouring point's fit, which are close, so one or two sweeps
/// finish); `basis` is left holding this fit's eigenvectors. The answer is the same to ~1e-13.
pub fn fit_rotation_from(
    from: &[Vec3],
    to: &[Vec3],
    t_from: Vec3,
    t_to: Vec3,
    basis: &mut [[f64; 4]; 4],
) -> DQuat {
    let n = horn_matrix(from, to, t_from, t_to);
    let v = match dominant_eigenvector(&n) {
        Some(v) => v,
        None => {
            let (values, vectors) = jacobi_eigen4(n, *basis);
            *basis = vectors;
            let best = (0..4)
                .max_by(|&a, &b| values[a].total_cmp(&values[b]))
                .unwrap_or(0);
            vectors[best]
        }
    };
    let q = DQuat::from_xyzw(v[1], v[2], v[3], v[0]);
    let q = if q.w < 0.0 { -q } else { q };
    if q.is_finite() && q.length_squared() > 0.5 {
        q.normalize()
    } else {
        DQuat::IDENTITY
    }
}

/// The unit eigenvector of the largest eigenvalue of the symmetric 4×4 matrix `m` in closed
/// form, as Theobald's QCP does for Horn's matrix (Theobald, "Rapid calculation of RMSDs using a
/// quaternion-based characteristic polynomial", Acta Cryst. A61, 2005; Liu, Agrafiotis &
/// Theobald, J. Comput. Chem. 31, 2010): the largest root λ of the characteristic polynomial
/// det(m − λI) by Newton's method from above (Gershgorin's bound; with all roots real the
/// iterates fall monotonically onto the largest), then the eigenvector as a column of the
/// adjugate of m − λI, which is rank one when λ is simple. `None` where λ is (nearly) a double
/// root, e.g. a straight neighbourhood, whose rotation about itself is unseen: there the
/// adjugate vanishes and [`jacobi_eigen4`] decides, with its tie-break.
#[allow(clippy::needless_range_loop)] // cofactors read clearest as index arithmetic
fn dominant_eigenvector(m: &[[f64; 4]; 4]) -> Option<[f64; 4]> {
    let det3 = |a: &[[f64; 4]; 4], r: [usize; 3], c: [usize; 3]| {
        a[r[0]][c[0]] * (a[r[1]][c[1]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[1]])
            - a[r[0]][c[1]] * (a[r[1]][c[0]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[0]])
            + a[r[0]][c[2]] * (a[r[1]][c[0]] * a[r[2]][c[1]] - a[r[1]][c[1]] * a[r[2]][c[0]])
    };
    let others = |i: usize| -> [usize; 3] {
        match i {
            0 => [1, 2, 3],
            1 => [0, 2, 3],
            2 => [0, 1, 3],
            _ => [0, 1, 2],
        }
    };
    // det(m − λI) = λ⁴ + c3 λ³ + c2 λ² + c1 λ + c0, from the principal minors of m.
    let c3 = -(m[0][0] + m[1][1] + m[2][2] + m[3][3]);
    let mut c2 = 0.0;
    for i in 0..4 {
        for j in (i + 1)..4 {
            c2 += m[i][i] * m[j][j] - m[i][j] * m[j][i];
        }
    }
    let c1 = -(0..4).map(|i| det3(m, others(i), others(i))).sum::<f64>();
    let c0 = (0..4)
        .map(|j: usize| {
            let sign = if j.is_multiple_of(2) { 1.0 } else { -1.0 };
            sign * m[0][j] * det3(m, [1, 2, 3], others(j))
        })
        .sum::<f64>();
    let scale = m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let mut lambda = (0..4)
        .map(|i| {
            m[i][i]
                + (0..4)
                    .filter(|&j| j != i)
                    .map(|j| m[i][j].abs())
                    .sum::<f64>()
        })
        .fold(f64::MIN, f64::max);
    for _ in 0..60 {
        let p = (((lambda + c3) * lambda + c2) * lambda + c1) * lambda + c0;
        let dp = ((4.0 * lambda + 3.0 * c3) * lambda + 2.0 * c2) * lambda + c1;
        if dp == 0.0 {
            break;
        }
        let step = p / dp;
        lambda -= step;
        if step.abs() <= 1e-15 * scale {
            break;
        }
    }
    let mut a = *m;
    for (i, row) in a.iter_mut().enumerate() {
        row[i] -= lambda;
    }
    // adj(a)_ij = (−1)^(i+j) · minor_ji; for a simple λ, adj(a) = κ·v·vᵀ, so the column of the
    // largest diagonal entry is the best-conditioned copy of v.
    let cof = |i: usize, j: usize| {
        let sign = if (i + j).is_multiple_of(2) { 1.0 } else { -1.0 };
        sign * det3(&a, others(j), others(i))
    };
    let diag = [cof(0, 0), cof(1, 1), cof(2, 2), cof(3, 3)];
    let k = (0..4)
        .max_by(|&x, &y| diag[x].abs().total_cmp(&diag[y].abs()))
        .unwrap_or(0);
    // A gap to the next eigenvalue under 1e-6 of the matrix's scale: leave it to Jacobi.
    if diag[k].is_nan() || diag[k].abs() <= 1e-6 * scale * scale * scale {
        return None;
    }
    let v = [cof(0, k), cof(1, k), cof(2, k), cof(3, k)];
    let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    (len.is_finite() && len > 0.0).then(|| v.map(|x| x / len))
}

/// Eigenvalues and unit eigenvectors (`vectors[i]` belongs to `values[i]`) of a symmetric 4×4
/// matrix by cyclic Jacobi rotations (Golub & Van Loan, "Matrix Computations", §8.5), started
/// in the orthonormal basis `start` (rows): the sweeps diagonalize `start · m · startᵀ`.
#[allow(clippy::needless_range_loop)] // the (p, q) rotations read clearest as index arithmetic
fn jacobi_eigen4(m: [[f64; 4]; 4], start: [[f64; 4]; 4]) -> ([f64; 4], [[f64; 4]; 4]) {
    let mut v = start;
    let mut a = [[0.0f64; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            let mut sum = 0.0;
            for k in 0..4 {
                for l in 0..4 {
                    sum += v[i][k] * m[k][l] * v[j][l];
                }
            }
            a[i][j] = sum;
        }
    }
    for _ in 0..50 {
        let off: f64 = (0..4)
            .flat_map(|p| ((p + 1)..4).map(move |q| (p, q)))
            .map(|(p, q)| a[p][q] * a[p][q])
            .sum();
        let scale: f64 = (0..4).map(|i| a[i][i] * a[i][i]).sum::<f64>() + off;
        if off <= 1e-26 * scale || off == 0.0 {
            break;
        }
        for p in 0..4 {
            for q in (p + 1)..4 {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let sn = t * c;
                for k in 0..4 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - sn * akq;
                    a[k][q] = sn * akp + c * akq;
                }
                for k in 0..4 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - sn * aqk;
                    a[q][k] = sn * apk + c * aqk;
                }
                // v's rows are the eigenvectors.
                for k in 0..4 {
                    let (vp, vq) = (v[p][k], v[q][k]);
                    v[p][k] = c * vp - sn * vq;
                    v[q][k] = sn * vp + c * vq;
                }
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2], a[3][3]], v)
}

/// The normals of a curve moved from `prev` (points, unit tangents, normals) to `points` with
/// unit tangents `tangents`: each normal turned by [`fit_rotation`] of its neighbourhood
/// `i−2 … i+2` (wrapped for `closed` curves, cut at the ends of open ones) and made ⟂ to its
/// new tangent; a point whose neighbourhood did not move keeps its normal bit for bit. One
/// normal per point (no closing copy).
pub fn transport_normals(
    prev: &[Vec3],
    prev_tangents: &[Vec3],
    prev_normals: &[Vec3],
    points: &[Vec3],
    tangents: &[Vec3],
    closed: bool,
) -> Vec<Vec3> {
    let n = points.len();
    let (mut from, mut to) = (Vec::with_capacity(5), Vec::with_capacity(5));
    // Neighbouring fits are alike: each one's Jacobi sweeps start from the last one's basis.
    let mut basis = IDENTITY4;
    (0..n)
        .map(|i| {
            from.clear();
            to.clear();
            for d in -2isize..=2 {
                let j = i as isize + d;
                let j = if closed {
                    j.rem_euclid(n as isize) as usize
                } else if (0..n as isize).contains(&j) {
                    j as usize
                } else {
                    continue;
                };
                from.push(prev[j]);
                to.push(points[j]);
            }
            if from == to && prev_tangents[i] == tangents[i] {
                // A neighbourhood that did not move keeps its normal exactly.
                return prev_normals[i];
            }
            let q = fit_rotation_from(&from, &to, prev_tangents[i], tangents[i], &mut basis);
            let r = (q * prev_normals[i].as_dvec3()).as_vec3();
            orthonormalize(r, tangents[i])
        })
        .collect()
}

/// Unit tangent from a derivative, falling back to the chord where the derivative vanishes.
/// Twin: `shaders/curve/frame.glsl unit_tangent`.
pub fn unit_tangent(derivative: Vec3, chord: Vec3) -> Vec3 {
    let t = derivative.normalize_or_zero();
    if t != Vec3::ZERO {
        return t;
    }
    let c = chord.normalize_or_zero();
    if c != Vec3::ZERO {
        c
    } else {
        Vec3::Z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::TAU;

    fn helix(n: usize, turns: f32) -> (Vec<Vec3>, Vec<Vec3>) {
        let (r, h) = (1.0, 0.5);
        (0..n)
            .map(|i| {
                let a = TAU * turns * i as f32 / (n - 1) as f32;
                (
                    Vec3::new(r * a.cos(), r * a.sin(), h * a),
                    Vec3::new(-r * a.sin(), r * a.cos(), h).normalize(),
                )
            })
            .unzip()
    }

    #[test]
    fn frames_stay_orthonormal_along_a_helix() {
        let (p, t) = helix(400, 3.0);
        let s: Vec<f32> = (0..p.len()).map(|i| i as f32).collect();
        let n = rotation_minimizing_normals(&p, &t, initial_normal(t[0], Vec3::Z), false, &s, 0.0);
        for (ni, ti) in n.iter().zip(&t) {
            assert!((ni.length() - 1.0).abs() < 1e-5);
            assert!(ni.dot(*ti).abs() < 1e-5);
        }
        // Rotation-minimizing: the normal turns only as much as the tangent forces it.
        for i in 1..n.len() {
            assert!(n[i].dot(n[i - 1]) > 0.99, "frame jump at {i}");
        }
    }

    #[test]
    fn straight_runs_and_repeated_points_give_no_nan() {
        let p = vec![Vec3::ZERO, Vec3::Z, Vec3::Z, Vec3::Z * 2.0, Vec3::Z * 3.0];
        let t = vec![Vec3::Z; 5];
        let s = [0.0, 1.0, 1.0, 2.0, 3.0];
        let n = rotation_minimizing_normals(
            &p,
            &t,
            initial_normal(Vec3::Z, Vec3::ZERO),
            false,
            &s,
            0.0,
        );
        for w in n.windows(2) {
            assert!(w[0].is_finite());
            assert!(
                (w[0] - w[1]).length() < 1e-6,
                "a straight line keeps its frame"
            );
        }
    }

    #[test]
    fn cusp_keeps_frames_finite_and_unit() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::ZERO];
        let t = vec![Vec3::X, Vec3::Y, -Vec3::X];
        let n = rotation_minimizing_normals(&p, &t, Vec3::Y, false, &[0.0, 1.0, 2.0], 0.0);
        for (ni, ti) in n.iter().zip(&t) {
            assert!(ni.is_finite() && (ni.length() - 1.0).abs() < 1e-5 && ni.dot(*ti).abs() < 1e-5);
        }
    }

    #[test]
    fn fit_rotation_recovers_a_rigid_motion_and_adds_no_spin_to_a_straight_line() {
        let pts: Vec<Vec3> = (0..5)
            .map(|i| {
                let x = i as f32 * 0.2;
                Vec3::new(x, 0.3 * x * x, 0.1 * (3.0 * x).sin())
            })
            .collect();
        for (axis, angle) in [
            (Vec3::new(0.3, 0.8, 0.5), 1.1f32),
            (Vec3::Z, 3.0),
            (Vec3::X, 0.01),
        ] {
            let q = Quat::from_axis_angle(axis.normalize(), angle);
            let moved: Vec<Vec3> = pts
                .iter()
                .map(|p| q * *p + Vec3::new(1.0, -2.0, 0.5))
                .collect();
            let t = (pts[3] - pts[1]).normalize();
            let fit = fit_rotation(&pts, &moved, t, q * t).as_quat();
            let err = [Vec3::X, Vec3::Y, Vec3::Z]
                .map(|v| (fit * v - q * v).length())
                .into_iter()
                .fold(0.0, f32::max);
            assert!(err < 1e-5, "angle {angle}: off by {err}");
        }
        // A straight line turned about a perpendicular axis: no spin about the line is added.
        let line: Vec<Vec3> = (0..5).map(|i| Vec3::X * i as f32).collect();
        let q = Quat::from_axis_angle(Vec3::Z, 0.4);
        let moved: Vec<Vec3> = line.iter().map(|p| q * *p).collect();
        let fit = fit_rotation(&line, &moved, Vec3::X, q * Vec3::X).as_quat();
        for v in [Vec3::X, Vec3::Y, Vec3::Z] {
            assert!((fit * v - q * v).length() < 1e-4, "{fit:?}");
        }
    }

    #[test]
    fn the_closed_form_eigenvector_is_jacobis_or_defers_to_it() {
        // Horn matrices of random motions of curved neighbourhoods: the closed form answers
        // and agrees with Jacobi's eigenvector of the largest eigenvalue (up to sign).
        let mut answered = 0;
        for k in 0..200 {
            let f = k as f32 * 0.37;
            let from: Vec<Vec3> = (0..5)
                .map(|i| {
                    let x = i as f32 * 0.2;
                    Vec3::new(x, (0.5 + f.sin()) * x * x, 0.2 * (3.0 * x + f).sin())
                })
                .collect();
            let q = Quat::from_axis_angle(Vec3::new(f.cos(), 1.0, f.sin()).normalize(), f);
            let to: Vec<Vec3> = from
                .iter()
                .enumerate()
                .map(|(i, p)| q * *p + Vec3::splat(0.01 * (i as f32 * f).cos()))
                .collect();
            let t = (from[3] - from[1]).normalize();
            let n = horn_matrix(&from, &to, t, q * t);
            let (values, vectors) = jacobi_eigen4(n, IDENTITY4);
            let best = (0..4)
                .max_by(|&a, &b| values[a].total_cmp(&values[b]))
                .unwrap();
            if let Some(v) = dominant_eigenvector(&n) {
                answered += 1;
                let d: f64 = (0..4).map(|i| v[i] * vectors[best][i]).sum();
                assert!(
                    1.0 - d.abs() < 1e-12,
                    "motion {k}: {v:?} vs {:?}",
                    vectors[best]
                );
            }
        }
        assert!(answered > 150, "the closed form answered {answered} of 200");
        // A straight line: the largest eigenvalue is double, the closed form defers to Jacobi.
        let line: Vec<Vec3> = (0..5).map(|i| Vec3::X * i as f32).collect();
        let q = Quat::from_axis_angle(Vec3::Z, 0.4);
        let moved: Vec<Vec3> = line.iter().map(|p| q * *p).collect();
        assert_eq!(
            dominant_eigenvector(&horn_matrix(&line, &moved, Vec3::X, q * Vec3::X)),
            None
        );
    }

    #[test]
    fn closed_loop_frame_is_seamless() {
        // A tilted, non-planar loop (a (2,3) torus-knot-like curve) has holonomy.
        let m = 300;
        let (p, t): (Vec<Vec3>, Vec<Vec3>) = (0..m)
            .map(|i| {
                let a = TAU * i as f32 / m as f32;
                let q = Vec3::new(
                    a.cos() * (2.0 + (3.0 * a).cos()),
                    a.sin() * (2.0 + (3.0 * a).cos()),
                    (3.0 * a).sin(),
                );
                let d = Vec3::new(
                    -a.sin() * (2.0 + (3.0 * a).cos()) - 3.0 * a.cos() * (3.0 * a).sin(),
                    a.cos() * (2.0 + (3.0 * a).cos()) - 3.0 * a.sin() * (3.0 * a).sin(),
                    3.0 * (3.0 * a).cos(),
                );
                (q, d.normalize())
            })
            .unzip();
        let mut s = vec![0.0];
        for i in 1..m {
            s.push(s[i - 1] + (p[i] - p[i - 1]).length());
        }
        let total = s[m - 1] + (p[0] - p[m - 1]).length();
        let open =
            rotation_minimizing_normals(&p, &t, initial_normal(t[0], Vec3::Z), false, &s, 0.0);
        let back = double_reflection(p[m - 1], t[m - 1], open[m - 1], p[0], t[0]);
        assert!(
            holonomy_angle(back, open[0], t[0]).abs() > 0.05,
            "the test loop must have holonomy"
        );
        let n = rotation_minimizing_normals(&p, &t, initial_normal(t[0], Vec3::Z), true, &s, total);
        let back = double_reflection(p[m - 1], t[m - 1], n[m - 1], p[0], t[0]);
        assert!(
            back.dot(n[0]) > 0.9995,
            "seam: the propagated frame returns onto the first"
        );
        let worst = (1..m).map(|i| n[i].dot(n[i - 1])).fold(1.0, f32::min);
        assert!(worst > 0.99);
    }
}
