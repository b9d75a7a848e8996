//! Optimal free-space synthesis for the reduced model (paper §4.2, `PLANNER.md` §2–4).
