//! # vigil-wholebody — the second stage of vigil's pipeline
//!
//! From the planner's footprints to joint motion of a humanoid: a robot `Model` (kinematic
//! tree, inertias, limits) with its `Data` workspace, a ZMP preview-control pattern generator
//! (Kajita et al. 2003, cart-table model) producing the CoM trajectory, and a strict-priority
//! stack of tasks (paper eq. 5–7) turning it into joint velocities.
//!
//! Status: nothing is implemented yet (issue 4); this crate only fixes its place in the
//! workspace.
