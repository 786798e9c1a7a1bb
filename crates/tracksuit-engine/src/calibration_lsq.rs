//! [`NormalEquations`]: a small dense linear least-squares problem, accumulated row by row.
//!
//! The motion fit has a few dozen unknowns and up to tens of thousands of rows, so it keeps
//! only `AᵀA`, `Aᵀb` and `bᵀb` (in f64) and solves by Gaussian elimination with partial
//! pivoting; ridge terms pull each unknown toward a prior value.

/// `AᵀA x = Aᵀb` for `n` unknowns, built one row at a time.
#[derive(Debug, Clone)]
pub(crate) struct NormalEquations {
    n: usize,
    ata: Vec<f64>,
    atb: Vec<f64>,
    btb: f64,
    rows: usize,
}

impl NormalEquations {
    /// No rows yet, `n` unknowns.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            ata: vec![0.0; n * n],
            atb: vec![0.0; n],
            btb: 0.0,
            rows: 0,
        }
    }

    /// Data rows added so far.
    pub(crate) fn rows(&self) -> usize {
        self.rows
    }

    /// Adds the row `a · x = b` (`a` has `n` entries).
    pub(crate) fn add_row(&mut self, a: &[f64], b: f64) {
        for (i, ai) in a.iter().enumerate().filter(|(_, v)| **v != 0.0) {
            let row = &mut self.ata[i * self.n..(i + 1) * self.n];
            for (slot, aj) in row.iter_mut().zip(a) {
                *slot += ai * aj;
            }
            self.atb[i] += ai * b;
        }
        self.btb += b * b;
        self.rows += 1;
    }

    /// Adds `weight * (x[i] - target)^2` to the objective (a ridge toward `target`).
    pub(crate) fn add_prior(&mut self, i: usize, target: f64, weight: f64) {
        self.ata[i * self.n + i] += weight;
        self.atb[i] += weight * target;
    }

    /// Adds `weight * (a * x[i] - b * x[j])^2` to the objective (ties two unknowns' ratio).
    pub(crate) fn add_coupling(&mut self, (i, a): (usize, f64), (j, b): (usize, f64), weight: f64) {
        self.ata[i * self.n + i] += weight * a * a;
        self.ata[j * self.n + j] += weight * b * b;
        self.ata[i * self.n + j] -= weight * a * b;
        self.ata[j * self.n + i] -= weight * a * b;
    }

    /// The data rows' mean squared residual at `x` (before any prior was added).
    pub(crate) fn mean_squared_residual(&self, x: &[f64]) -> f64 {
        if self.rows == 0 {
            return 0.0;
        }
        let mut quadratic = 0.0;
        for i in 0..self.n {
            let row = &self.ata[i * self.n..(i + 1) * self.n];
            let ax: f64 = row.iter().zip(x).map(|(a, v)| a * v).sum();
            quadratic += x[i] * ax;
        }
        let linear: f64 = self.atb.iter().zip(x).map(|(g, v)| g * v).sum();
        ((quadratic - 2.0 * linear + self.btb) / self.rows as f64).max(0.0)
    }

    /// Scales every data term by `factor` (e.g. `1 / rows`, so that prior weights do not
    /// depend on how many frames there were).
    pub(crate) fn scaled(&self, factor: f64) -> Self {
        Self {
            n: self.n,
            ata: self.ata.iter().map(|v| v * factor).collect(),
            atb: self.atb.iter().map(|v| v * factor).collect(),
            btb: self.btb * factor,
            rows: self.rows,
        }
    }

    /// The least-squares solution, or `None` when the system is singular.
    pub(crate) fn solve(&self) -> Option<Vec<f64>> {
        let n = self.n;
        let mut m: Vec<f64> = Vec::with_capacity(n * (n + 1));
        for i in 0..n {
            m.extend_from_slice(&self.ata[i * n..(i + 1) * n]);
            m.push(self.atb[i]);
        }
        let w = n + 1;
        for col in 0..n {
            let pivot =
                (col..n).max_by(|&a, &b| m[a * w + col].abs().total_cmp(&m[b * w + col].abs()))?;
            if m[pivot * w + col].abs() < 1e-14 {
                return None;
            }
            if pivot != col {
                for k in 0..w {
                    m.swap(pivot * w + k, col * w + k);
                }
            }
            for row in col + 1..n {
                let f = m[row * w + col] / m[col * w + col];
                if f != 0.0 {
                    for k in col..w {
                        m[row * w + k] -= f * m[col * w + k];
                    }
                }
            }
        }
        let mut x = vec![0.0; n];
        for row in (0..n).rev() {
            let tail: f64 = (row + 1..n).map(|k| m[row * w + k] * x[k]).sum();
            x[row] = (m[row * w + n] - tail) / m[row * w + row];
        }
        x.iter().all(|v| v.is_finite()).then_some(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_overdetermined_line_fit() {
        // y = 2 x + 1 at x = 0..5, exact.
        let mut eq = NormalEquations::new(2);
        for x in 0..5 {
            eq.add_row(&[f64::from(x), 1.0], 2.0 * f64::from(x) + 1.0);
        }
        let solution = eq.solve().unwrap();
        assert!((solution[0] - 2.0).abs() < 1e-9 && (solution[1] - 1.0).abs() < 1e-9);
        assert!(eq.mean_squared_residual(&solution) < 1e-12);
    }

    #[test]
    fn a_prior_fixes_an_unobserved_unknown_and_singular_is_none() {
        let mut eq = NormalEquations::new(2);
        eq.add_row(&[1.0, 0.0], 3.0);
        assert!(eq.solve().is_none());
        eq.add_prior(1, 0.5, 1e-3);
        let solution = eq.solve().unwrap();
        assert!((solution[0] - 3.0).abs() < 1e-6 && (solution[1] - 0.5).abs() < 1e-9);
    }
}
