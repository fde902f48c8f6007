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
