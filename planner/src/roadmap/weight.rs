//! The roadmap's edge weight (paper §4.3.1, eq. 8, as implemented here; see `docs/planner.md`).

/// w(E) = (1 + min(μ, f)) · l / (1 + γ c): `length` l (metres), `clearance` c (metres, the
/// smallest along the edge), `backward` f ∈ [0, 1] the fraction of the edge's free-space
/// synthesis path driven backwards. The paper prints min(μ, f)·l/(1 + γc), which gives an edge
/// driven entirely forwards weight 0, so that length would stop counting; the factor 1 + min(μ, f)
/// keeps length as the base cost and lets μ cap the backward penalty.
pub fn weight(mu: f64, gamma: f64, backward: f64, length: f64, clearance: f64) -> f64 {
    (1.0 + mu.min(backward)) * length / (1.0 + gamma * clearance)
}
