//! `plan.json`: the plan as JSON (angles in radians), with exactly the fields of the `vigil plan`
//! format (documented in `docs/planner.md`).

use serde_json::{Value, json};

use super::{Plan, PlanSegment, Status};
use crate::synthesis::{Kind, Optimality, Path, Sample, Sign};

/// Largest travel between samples, metres.
pub const SAMPLE_DS: f64 = 0.01;
/// Largest heading change between samples, radians (1°).
pub const SAMPLE_DTHETA: f64 = std::f64::consts::PI / 180.0;

impl PlanSegment {
    /// The primitive's name in `plan.json`: `"spiral+"`, `"spiral-"`, `"line"` or
    /// `"rotation"`.
    pub fn primitive(&self) -> &'static str {
        match self.segment.kind {
            Kind::Spiral(Sign::Plus) => "spiral+",
            Kind::Spiral(Sign::Minus) => "spiral-",
            Kind::Line => "line",
            Kind::Rotate => "rotation",
        }
    }

    /// +1 forward, −1 backward, 0 for a rotation in place.
    pub fn direction(&self) -> i8 {
        match self.segment.kind {
            Kind::Rotate => 0,
            _ => self.segment.direction.as_i8(),
        }
    }
}

impl Plan {
    /// The path sampled every [`SAMPLE_DS`] metres and [`SAMPLE_DTHETA`] radians at most, from
    /// the start to the goal, each sample with the landmark (scene order) guiding it; `phi` is
    /// that landmark's bearing. Empty when there is no path.
    pub fn samples(&self) -> Vec<(Sample, usize)> {
        let mut out = Vec::new();
        for (i, p) in self.pieces.iter().enumerate() {
            let path = Path {
                segments: vec![p.segment],
                landmark: self.landmark_xy[p.landmark],
                start: p.segment.start,
                optimality: Optimality::Optimal,
            };
            let pts = path.sample(SAMPLE_DS, SAMPLE_DTHETA);
            out.extend(
                pts.into_iter()
                    .skip(usize::from(i > 0))
                    .map(|s| (s, p.landmark)),
            );
        }
        out
    }

    /// The plan as a JSON value (see `docs/planner.md` for the fields).
    pub fn to_json(&self) -> Value {
        let name = |k: usize| self.landmark_names[k].clone();
        let segments: Vec<Value> = self
            .pieces
            .iter()
            .map(|p| {
                let s = &p.segment;
                json!({
                    "primitive": p.primitive(),
                    "direction": p.direction(),
                    "landmark": name(p.landmark),
                    "length": s.length,
                    "start": [s.start.x, s.start.y, s.start.theta],
                    "end": [s.end.x, s.end.y, s.end.theta],
                })
            })
            .collect();
        let samples: Vec<Value> = self
            .samples()
            .iter()
            .map(|(s, k)| {
                json!({
                    "x": s.x, "y": s.y, "theta": s.theta, "phi": s.phi,
                    "landmark": name(*k),
                    "direction": s.dir,
                })
            })
            .collect();
        let gaze: Vec<Value> = self
            .gaze
            .iter()
            .map(|g| json!({"s_from": g.s_from, "s_to": g.s_to, "landmark": name(g.landmark)}))
            .collect();
        // vigil-geom's footprint serialisation, the format `footprints_from_json` reads.
        let footprints = serde_json::to_value(&self.footprints).unwrap_or(Value::Null);
        let st = &self.stats;
        let stats = json!({
            "time_ms": {
                "free_space": st.free_space_ms,
                "roadmaps": st.roadmap_ms,
                "connectors": st.connector_ms,
                "attach": st.attach_ms,
                "search": st.search_ms,
                "subdivision": st.subdivide_ms,
                "shortcuts": st.shortcut_ms,
                "query": st.query_ms,
            },
            "roadmaps": st.roadmaps.iter().map(|r| json!({
                "landmark": r.landmark, "nodes": r.nodes, "edges": r.edges,
                "connectors": r.connectors,
            })).collect::<Vec<_>>(),
            "subdivisions": st.subdivisions,
            "depth_bound": st.depth_bound,
            "depth_reached": st.depth_reached,
            "synthesis_calls": st.synthesis_calls,
            "shortcuts_tried": st.shortcuts_tried,
            "shortcuts_accepted": st.shortcuts_accepted,
            "switches": st.switches,
            "time_limit_hit": st.time_limit_hit,
        });
        let ok = self.status == Status::Ok;
        let mut out = json!({
            "status": if ok { "ok" } else { "no_path" },
            "cost": if ok { json!(self.cost) } else { Value::Null },
            "length": if ok { json!(self.length) } else { Value::Null },
            "backward_fraction": if ok { json!(self.backward_fraction) } else { Value::Null },
            "segments": segments,
            "samples": samples,
            "gaze": gaze,
            "footprints": footprints,
            "stats": stats,
        });
        if let Status::NoPath { reason } = &self.status {
            out["reason"] = json!(reason);
        }
        out
    }
}

impl super::Planner {
    /// What the planner built for the scene, for figures: the collision-free set (disc centre
    /// outside the dilated obstacles, inside the shrunk bounds) and, per landmark, its free
    /// space and its roadmap. Polygons are `{"exterior": [[x, y], …], "holes": [[[x, y], …]]}`.
    pub fn geometry_json(&self) -> Value {
        fn polygons(m: &geo::MultiPolygon<f64>) -> Value {
            let ring = |r: &geo::LineString<f64>| -> Value {
                r.0.iter()
                    .map(|c| json!([c.x, c.y]))
                    .collect::<Vec<_>>()
                    .into()
            };
            m.0.iter()
                .map(|p| {
                    json!({
                        "exterior": ring(p.exterior()),
                        "holes": p.interiors().iter().map(ring).collect::<Vec<_>>(),
                    })
                })
                .collect::<Vec<_>>()
                .into()
        }
        let scene = self.scene();
        let landmarks: Vec<Value> = self
            .free_spaces()
            .iter()
            .zip(self.roadmaps())
            .map(|(fs, map)| {
                json!({
                    "name": scene.landmarks[fs.landmark].name,
                    "position": fs.position,
                    "free_space": polygons(&fs.region),
                    "roadmap": {
                        "nodes": map.nodes.iter().map(|n| json!(n.p)).collect::<Vec<_>>(),
                        "edges": map.edges.iter().map(|e| json!([e.a, e.b])).collect::<Vec<_>>(),
                    },
                })
            })
            .collect();
        json!({
            "collision_free": polygons(self.collision_region()),
            "landmarks": landmarks,
        })
    }
}
