//! The verifier (DESIGN §4). Being written.

use serde::Serialize;

#[derive(Debug, Clone, Serialize, Default)]
#[serde(rename_all = "camelCase")]
pub struct Report {
    pub ok: bool,
    pub problems: Vec<String>,
}

pub fn verify(_layout: &crate::layout::Layout) -> Report {
    unimplemented!("being written")
}
