//! The similarity transform (rotation, translation, one scale) that best
//! maps one point set onto another in the least-squares sense: the rotation
//! by Horn's unit quaternion ("Closed-form solution of absolute orientation
//! using unit quaternions", JOSA A 4(4), 1987), with his symmetric scale,
//! and the translation that follows from the centroids. Sums in f64: a few
//! hundred points in mm squared lose digits in f32.

use glam::{DMat3, DQuat, DVec3, Vec3};

/// `y = scale * rotation * x + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    pub rotation: DQuat,
    pub scale: f64,
    pub translation: DVec3,
}

impl Similarity {
    pub fn apply(&self, x: Vec3) -> Vec3 {
        (self.rotation * x.as_dvec3() * self.scale + self.translation).as_vec3()
    }

    /// The same rotation with the scale clamped to `bounds`, the
    /// translation moved so that the source's centroid lands where it did.
    pub fn with_scale_within(self, source: &[Vec3], bounds: (f64, f64)) -> Similarity {
        let scale = self.scale.clamp(bounds.0, bounds.1);
        if scale == self.scale || source.is_empty() {
            return self;
        }
        let centre = source.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / source.len() as f64;
        let landed = self.rotation * centre * self.scale + self.translation;
        Similarity {
            rotation: self.rotation,
            scale,
            translation: landed - self.rotation * centre * scale,
        }
    }

    /// The best rotation for the sum of `|target[i] - T(source[i])|^2`, with
    /// the scale that matches the two sets' spreads.
    pub fn best(source: &[Vec3], target: &[Vec3]) -> Similarity {
        let n = source.len().min(target.len()).max(1) as f64;
        let mean = |points: &[Vec3]| points.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / n;
        let (ms, mt) = (mean(source), mean(target));
        // Cross-covariance S[a][b] = sum x_a y_b of the centred sets.
        let mut s = [[0.0f64; 3]; 3];
        let (mut source_spread, mut target_spread) = (0.0, 0.0);
        for (x, y) in source.iter().zip(target) {
            let (x, y) = (x.as_dvec3() - ms, y.as_dvec3() - mt);
            for (row, xa) in s.iter_mut().zip(x.to_array()) {
                for (cell, yb) in row.iter_mut().zip(y.to_array()) {
                    *cell += xa * yb;
                }
            }
            source_spread += x.length_squared();
            target_spread += y.length_squared();
        }
        let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
        // Horn's symmetric 4x4 matrix (his equation 10): its top
        // eigenvector is the rotation as (w, x, y, z).
        let horn = [
            [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
            [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
            [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
            [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
        ];
        let q = top_eigenvector(horn);
        let rotation = DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize();
        // Horn's symmetric scale (his section 2.E), not Umeyama's
        // `fit / spread`: with closest points as the targets, which always
        // spread less than the source on a curved surface, Umeyama's scale
        // shrinks step after step and the face collapses onto a patch of a
        // sphere; the symmetric one favours neither way.
        let scale = if source_spread > 0.0 {
            (target_spread / source_spread).sqrt()
        } else {
            1.0
        };
        Similarity {
            rotation,
            scale,
            translation: mt - DMat3::from_quat(rotation) * ms * scale,
        }
    }
}

/// Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix, by
/// cyclic Jacobi rotations (Golub and Van Loan, "Matrix Computations",
/// section 8.5).
fn top_eigenvector(mut a: [[f64; 4]; 4]) -> [f64; 4] {
    /// Sweeps of the cyclic method; it converges quadratically, in well
    /// under ten for a 4x4 matrix.
    const SWEEPS: usize = 50;
    /// Off-diagonal sum of squares below which the matrix counts as
    /// diagonal: the entries are sums of squared millimetres, 1e2 to 1e6.
    const OFF_DIAGONAL: f64 = 1e-30;
    let mut v = [[0.0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _ in 0..SWEEPS {
        let mut off = 0.0;
        for (i, row) in a.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                if i != j {
                    off += x * x;
                }
            }
        }
        if off <= OFF_DIAGONAL {
            break;
        }
        for p in 0..3 {
            for q in p + 1..4 {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = if theta == 0.0 {
                    1.0
                } else {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                let rotate = |x: f64, y: f64| (c * x - s * y, s * x + c * y);
                for row in a.iter_mut() {
                    (row[p], row[q]) = rotate(row[p], row[q]);
                }
                let (row_p, row_q) = (a[p], a[q]);
                for (k, (xp, xq)) in row_p.into_iter().zip(row_q).enumerate() {
                    (a[p][k], a[q][k]) = rotate(xp, xq);
                }
                for row in v.iter_mut() {
                    (row[p], row[q]) = rotate(row[p], row[q]);
                }
            }
        }
    }
    let best = (0..4)
        .max_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))
        .unwrap_or(0);
    v.map(|row| row[best])
}

#[cfg(test)]
mod tests {
    use super::*;
    use quad_rand::RandGenerator;

    #[test]
    fn recovers_a_known_transform() {
        let truth = Similarity {
            rotation: DQuat::from_euler(glam::EulerRot::YXZ, 0.3, -0.2, 0.1),
            scale: 0.047,
            translation: DVec3::new(1.0, -2.0, 0.5),
        };
        let rng = RandGenerator::new();
        rng.srand(3);
        let source: Vec<Vec3> = (0..50)
            .map(|_| {
                Vec3::new(
                    rng.gen_range(-80.0, 80.0),
                    rng.gen_range(-90.0, 90.0),
                    rng.gen_range(-20.0, 80.0),
                )
            })
            .collect();
        let target: Vec<Vec3> = source.iter().map(|&p| truth.apply(p)).collect();
        let fit = Similarity::best(&source, &target);
        assert!((fit.scale - truth.scale).abs() < 1e-6, "{fit:?}");
        assert!(fit.rotation.angle_between(truth.rotation) < 1e-5, "{fit:?}");
        assert!(
            (fit.translation - truth.translation).length() < 1e-4,
            "{fit:?}"
        );
    }

    #[test]
    fn a_clamped_scale_keeps_the_centroid_in_place() {
        let source = [Vec3::ZERO, Vec3::X * 10.0, Vec3::Y * 10.0];
        let t = Similarity {
            rotation: DQuat::from_rotation_z(0.4),
            scale: 3.0,
            translation: DVec3::new(5.0, 0.0, 0.0),
        };
        let centre = (source[0] + source[1] + source[2]) / 3.0;
        let clamped = t.with_scale_within(&source, (0.5, 2.0));
        assert_eq!(clamped.scale, 2.0);
        assert!(clamped.apply(centre).distance(t.apply(centre)) < 1e-4);
    }
}
