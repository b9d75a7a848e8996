//! # vigil-planner — the first stage of vigil's pipeline
//!
//! The planner works on a *reduced model* of the humanoid: a differential-drive robot
//! (x, y, θ) carrying a camera with a limited horizontal field of view. It reads a
//! [`scene::Scene`] (bounds, polygonal obstacles, landmarks, the reduced robot and the
//! planner's parameters, usually from a TOML file under `datasets/scenes/`) and produces
//! a path along which at least one landmark stays in view, the landmark to look at along
//! it, and footprints for the whole-body stage (`vigil-wholebody`).
//!
//! Modules:
//! - [`scene`]: the scene format, its parsing and its validation (errors name the file,
//!   the line, the field and the reason).
//! - [`synthesis`]: optimal free-space paths for the reduced model (paper §4.2).
//! - [`freespace`]: each landmark's free space (dilated obstacles, shadows, range, facing) and
//!   the exact validity of primitives in it.
//! - [`roadmap`]: the generalized Voronoi graph of a free space, weighted.
//! - [`plan`]: the planner among obstacles with one or several landmarks (paper §4.3,
//!   `docs/planner.md`).
//! - [`footprints`]: the left and right footprints along a path (paper §4.4), the one
//!   footprint generator of the project.
//!
//! Frames and units: world frame, z up, metres and radians; headings are counter-clockwise
//! from the world x axis.
//!
//! ```
//! let scene = vigil_planner::scene::Scene::from_toml_str(
//!     r#"
//!     [bounds]
//!     min = [-5.0, -5.0]
//!     max = [5.0, 5.0]
//!     [robot]
//!     radius = 0.3
//!     fov_deg = [-30.0, 30.0]
//!     range = [0.2, 8.0]
//!     step_length = 0.2
//!     step_width = 0.19
//!     [[landmark]]
//!     name = "tag0"
//!     position = [0.0, 0.0, 1.2]
//!     kind = "apriltag"
//!     family = "tag36h11"
//!     id = 0
//!     size = 0.2
//!     [query]
//!     start = [-3.0, -1.0, 10.0]
//!     goal = [3.0, 1.0, 170.0]
//!     "#,
//!     "inline.toml",
//! )
//! .unwrap();
//! assert_eq!(scene.landmarks.len(), 1);
//! ```

pub mod footprints;
pub mod freespace;
pub mod plan;
pub mod roadmap;
pub mod scene;
pub mod synthesis;
