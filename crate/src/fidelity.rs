//! Fidelity of S against S0 (paper Eq. 3). Being written.
use serde::Serialize;

#[derive(Debug, Clone, Serialize, Default)]
#[serde(rename_all = "camelCase")]
pub struct Fidelity {
    /// E(S, S0) of Eq. 3 in cells: Σ |q − q0| / √2.
    pub error: f64,
    /// Mean deviation per base face, in cells.
    pub mean_deviation: f64,
    /// Share of base faces where S equals S0 (0..1).
    pub exact_share: f64,
}

use crate::card::Depths;

/// Eq. 3 and the per-face figures of DESIGN §7: the distance between the centres of S(b) and
/// S0(b) in one staircase is |q − q0| / √2 cells.
pub fn fidelity(s: &Depths, s0: &Depths) -> Fidelity {
    let mut sum = 0u64;
    let mut same = 0usize;
    let mut n = 0usize;
    for i in 0..s.cols() {
        for (a, b) in s.column(i).iter().zip(s0.column(i)) {
            if *a == crate::card::HOLE {
                continue; // cut out on purpose
            }
            let d = (a - b).unsigned_abs() as u64;
            sum += d;
            same += (d == 0) as usize;
            n += 1;
        }
    }
    let error = sum as f64 / std::f64::consts::SQRT_2;
    Fidelity {
        error,
        mean_deviation: error / n.max(1) as f64,
        exact_share: same as f64 / n.max(1) as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::GridDims;

    #[test]
    fn eq3_on_a_hand_made_pair() {
        let dims = GridDims { nx: 2, ny: 1, nz: 1 };
        let s0 = Depths::new(dims, 3);
        let mut s = s0.clone();
        s.set(0, 0, 1);
        let f = fidelity(&s, &s0);
        assert!((f.error - 2.0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((f.exact_share - 0.75).abs() < 1e-12);
        assert!((f.mean_deviation - f.error / 4.0).abs() < 1e-12);
    }
}
