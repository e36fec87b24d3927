//! Non-negative least squares: x >= 0 minimising |A x - b| (Lawson and
//! Hanson's active-set method), for six-row problems such as whether contact
//! forces that can only push balance a wrench.

use super::na::{DMatrix, DVector};

/// The solution x >= 0 (one entry per column of `a`, each column a 6-vector)
/// of min |A x - b|, and the residual |A x - b|. At most 3 n + 30 outer
/// iterations (the method converges in far fewer; the cap bounds the work
/// on degenerate inputs).
pub fn nnls(a: &[[f64; 6]], b: &[f64; 6]) -> (Vec<f64>, f64) {
    let n = a.len();
    let matrix = DMatrix::from_fn(6, n, |r, c| a[c][r]);
    let target = DVector::from_column_slice(b);
    let mut x = DVector::zeros(n);
    let mut passive = vec![false; n];
    let tolerance = 1e-12 * (1.0 + target.norm());
    for _ in 0..(3 * n + 30) {
        let gradient = matrix.transpose() * (&target - &matrix * &x);
        let entering = (0..n).filter(|&j| !passive[j] && gradient[j] > tolerance).max_by(|&i, &j| gradient[i].total_cmp(&gradient[j]));
        let Some(t) = entering else { break };
        passive[t] = true;
        // Inner loop: keep the passive set's least-squares solution feasible.
        for _ in 0..n {
            let s = passive_solution(&matrix, &target, &passive);
            if (0..n).all(|j| !passive[j] || s[j] > 0.0) {
                x = s;
                break;
            }
            let alpha = (0..n).filter(|&j| passive[j] && s[j] <= 0.0).map(|j| x[j] / (x[j] - s[j])).fold(1.0, f64::min);
            x += (s - &x) * alpha;
            for j in 0..n {
                if passive[j] && x[j] <= 1e-15 {
                    passive[j] = false;
                    x[j] = 0.0;
                }
            }
        }
    }
    let residual = (&matrix * &x - &target).norm();
    (x.iter().copied().collect(), residual)
}

/// The least-squares solution over the passive columns (zeros elsewhere).
fn passive_solution(matrix: &DMatrix<f64>, target: &DVector<f64>, passive: &[bool]) -> DVector<f64> {
    let columns: Vec<usize> = (0..passive.len()).filter(|&j| passive[j]).collect();
    let sub = DMatrix::from_fn(6, columns.len(), |r, c| matrix[(r, columns[c])]);
    let mut out = DVector::zeros(passive.len());
    if let Ok(z) = sub.svd(true, true).solve(target, 1e-12) {
        for (k, &j) in columns.iter().enumerate() {
            out[j] = z[k];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::nnls;

    #[test]
    fn a_wrench_inside_the_cone_of_the_columns_is_met_and_one_outside_is_not() {
        // Two pushes up-and-inwards (a V-groove's faces) hold a weight between them.
        let s = 0.5f64.sqrt();
        let columns = [[s, 0.0, s, 0.0, 0.0, 0.0], [-s, 0.0, s, 0.0, 0.0, 0.0]];
        let (x, residual) = nnls(&columns, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        assert!(residual < 1e-12 && (x[0] - x[1]).abs() < 1e-12 && x[0] > 0.0, "{x:?} {residual}");
        // Pulling down is outside their cone: the best is no force at all.
        let (x, residual) = nnls(&columns, &[0.0, 0.0, -1.0, 0.0, 0.0, 0.0]);
        assert!(x.iter().all(|&f| f == 0.0) && (residual - 1.0).abs() < 1e-12, "{x:?} {residual}");
    }
}
