//! [`sight_landmark`]: one AprilTag landmark in a frame's observations — a board (one id) or a
//! tag column (four ids, one per face, the landmark's centre on the column's axis).

use super::{Observation, TrackState, Verdict};
use nalgebra::{Isometry3, Translation3};

/// The landmark as one frame's observations show it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LandmarkSighting {
    /// The face chosen: the id of the largest detected face.
    pub id: u32,
    /// Its corners (libapriltag's order, vigil's pixel-centre convention).
    pub corners: [[f64; 2]; 4],
    /// The landmark's pose `cMo`: the face's pose moved `depth` behind the face (along −z of
    /// the tag frame, which points out of the face), when the face's pose was measured.
    pub c_m_o: Option<Isometry3<f64>>,
    /// That centre in normalised image coordinates, for a landmark whose centre lies behind
    /// its faces (`depth` > 0) and in front of the camera; `None` for a board (the corners'
    /// centroid is its centre).
    pub centre: Option<[f64; 2]>,
}

/// Area of a quadrilateral (pixels², shoelace formula).
fn area(c: &[[f64; 2]; 4]) -> f64 {
    let mut twice = 0.0;
    for i in 0..4 {
        let (a, b) = (c[i], c[(i + 1) % 4]);
        twice += a[0] * b[1] - b[0] * a[1];
    }
    0.5 * twice.abs()
}

/// The landmark whose faces are the tags `ids` (one board, or a column's four faces) in a
/// frame's `observations` (a [`super::TagTracker`]'s): the largest detected face, its pose moved
/// `depth` metres behind the face (a column's half side plus the tag's thickness; 0 for a
/// board). Also returns the track state of that face, or of the first of `ids` observed when
/// none is detected (`None`: none observed yet).
pub fn sight_landmark(
    observations: &[(u32, Observation)],
    ids: &[u32],
    depth: f64,
) -> (Option<LandmarkSighting>, Option<TrackState>) {
    let ours: Vec<&(u32, Observation)> = observations
        .iter()
        .filter(|(id, _)| ids.contains(id))
        .collect();
    let best = ours
        .iter()
        .filter(|(_, o)| o.verdict == Verdict::Detected && o.corners.is_some())
        .max_by(|a, b| area(&a.1.corners.unwrap()).total_cmp(&area(&b.1.corners.unwrap())));
    let Some((id, o)) = best else {
        return (None, ours.first().map(|(_, o)| o.state));
    };
    let c_m_o = o
        .pose
        .map(|p| p * Translation3::new(0.0, 0.0, -depth.max(0.0)));
    let centre = c_m_o
        .filter(|p| depth > 0.0 && p.translation.z > 0.0)
        .map(|p| {
            let t = p.translation.vector;
            [t.x / t.z, t.y / t.z]
        });
    (
        Some(LandmarkSighting {
            id: *id,
            corners: o.corners.unwrap(),
            c_m_o,
            centre,
        }),
        Some(o.state),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    fn observed(verdict: Verdict, side: f64, z: f64) -> Observation {
        Observation {
            state: TrackState::Tracking,
            verdict,
            corners: Some([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side]]),
            pose: Some(Isometry3::from_parts(
                Translation3::new(0.1, 0.0, z),
                UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::PI),
            )),
            error: Some(0.1),
            predicted: None,
        }
    }

    #[test]
    fn the_largest_detected_face_of_the_landmark_is_taken_and_moved_to_the_axis() {
        let obs = vec![
            (3, observed(Verdict::Detected, 40.0, 2.0)),
            (7, observed(Verdict::Detected, 30.0, 2.0)),
            (8, observed(Verdict::Detected, 50.0, 2.0)),
            (9, observed(Verdict::NotDetected, 90.0, 2.0)),
        ];
        let (s, state) = sight_landmark(&obs, &[7, 8, 9], 0.2);
        let s = s.unwrap();
        assert_eq!(s.id, 8, "the largest detected of the landmark's own faces");
        assert_eq!(state, Some(TrackState::Tracking));
        // the tag frame's z points at the camera (rotated π about x): behind the face is
        // further from the camera
        let t = s.c_m_o.unwrap().translation.vector;
        assert!((t.z - 2.2).abs() < 1e-12, "{t:?}");
        let c = s.centre.unwrap();
        assert!((c[0] - 0.1 / 2.2).abs() < 1e-12 && c[1].abs() < 1e-12);
        // A board: no centre, pose as measured.
        let (s, _) = sight_landmark(&obs, &[3], 0.0);
        let s = s.unwrap();
        assert!(s.centre.is_none());
        assert!((s.c_m_o.unwrap().translation.z - 2.0).abs() < 1e-12);
        // Not detected: the state of the first observed, no sighting.
        let (s, state) = sight_landmark(&obs, &[9], 0.0);
        assert!(s.is_none());
        assert_eq!(state, Some(TrackState::Tracking));
        assert_eq!(sight_landmark(&obs, &[42], 0.0), (None, None));
    }
}
