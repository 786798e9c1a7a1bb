//! Normalisation statistics: per-column mean and standard deviation.

/// Columns whose deviation is below this are constant: their std is stored as 1.
pub const MIN_STD: f64 = 1e-5;

/// Running per-column sums over rows of `width` numbers.
#[derive(Debug, Clone)]
pub struct ColumnStats {
    width: usize,
    count: u64,
    sum: Vec<f64>,
    sum_sq: Vec<f64>,
}

impl ColumnStats {
    /// Empty statistics over `width` columns.
    pub fn new(width: usize) -> Self {
        Self {
            width,
            count: 0,
            sum: vec![0.0; width],
            sum_sq: vec![0.0; width],
        }
    }

    /// Adds every full row of `rows`.
    pub fn add_rows(&mut self, rows: &[f32]) {
        for row in rows.chunks_exact(self.width) {
            for (k, v) in row.iter().enumerate() {
                let v = f64::from(*v);
                self.sum[k] += v;
                self.sum_sq[k] += v * v;
            }
            self.count += 1;
        }
    }

    /// Per-column mean and standard deviation (std of constant columns: 1).
    pub fn mean_std(&self) -> (Vec<f32>, Vec<f32>) {
        let n = self.count.max(1) as f64;
        let mean: Vec<f64> = self.sum.iter().map(|s| s / n).collect();
        let std = self
            .sum_sq
            .iter()
            .zip(&mean)
            .map(|(sq, m)| {
                let var = (sq / n - m * m).max(0.0);
                let s = var.sqrt();
                if s < MIN_STD { 1.0 } else { s as f32 }
            })
            .collect();
        (mean.into_iter().map(|m| m as f32).collect(), std)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_std_per_column() {
        let mut s = ColumnStats::new(2);
        s.add_rows(&[1.0, 5.0, 3.0, 5.0]);
        let (mean, std) = s.mean_std();
        assert_eq!(mean, vec![2.0, 5.0]);
        assert_eq!(std, vec![1.0, 1.0]);
        s.add_rows(&[2.0, 5.0]);
        let (_, std) = s.mean_std();
        assert!((std[0] - (2.0f32 / 3.0).sqrt()).abs() < 1e-6);
    }
}
