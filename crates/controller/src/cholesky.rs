//! `B = L Lᵀ` in storage sized once: the torque box's free acceleration `c = −B⁻¹ n` from
//! the mass matrix it already has, where a forward dynamics (ABA) cost as much again.

use nalgebra::DMatrix;

/// The Cholesky factor of an `n × n` symmetric positive definite matrix.
#[derive(Clone, Debug)]
pub(crate) struct Cholesky {
    /// `L` row by row, lower triangle (the rest is unused).
    l: Vec<f64>,
    n: usize,
}

impl Cholesky {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            l: vec![0.0; n * n],
            n,
        }
    }

    /// Factors the lower triangle of `b`; `false` where a pivot is not finite and positive
    /// (`b` is not numerically positive definite), and then the factor is not to be used.
    pub(crate) fn factor(&mut self, b: &DMatrix<f64>) -> bool {
        let n = self.n;
        assert_eq!(b.shape(), (n, n), "the matrix is n × n");
        let l = &mut self.l;
        for i in 0..n {
            for j in 0..=i {
                let dot: f64 = (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum();
                let s = b[(i, j)] - dot;
                if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return false;
                    }
                    l[i * n + i] = s.sqrt();
                } else {
                    l[i * n + j] = s / l[j * n + j];
                }
            }
        }
        true
    }

    /// `x = −B⁻¹ r`, by forward and back substitution on the last factor.
    pub(crate) fn solve_negated(&self, r: &[f64], x: &mut [f64]) {
        let (n, l) = (self.n, &self.l);
        for i in 0..n {
            let dot: f64 = (0..i).map(|k| l[i * n + k] * x[k]).sum();
            x[i] = (-r[i] - dot) / l[i * n + i];
        }
        for i in (0..n).rev() {
            let dot: f64 = (i + 1..n).map(|k| l[k * n + i] * x[k]).sum();
            x[i] = (x[i] - dot) / l[i * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_coupled_system_and_refuses_an_indefinite_one() {
        let b = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let mut c = Cholesky::new(3);
        assert!(c.factor(&b));
        let r = [1.0, -2.0, 0.5];
        let mut x = [0.0; 3];
        c.solve_negated(&r, &mut x);
        for i in 0..3 {
            let bx: f64 = (0..3).map(|j| b[(i, j)] * x[j]).sum();
            assert!((bx + r[i]).abs() < 1e-14, "{x:?}");
        }
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        let mut c = Cholesky::new(2);
        assert!(!c.factor(&indefinite));
        assert!(!c.factor(&DMatrix::from_element(2, 2, f64::NAN)));
    }
}
