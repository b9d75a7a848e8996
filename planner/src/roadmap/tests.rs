//! The GVG against its definition: nodes inside the free space, equidistant from at least two
//! boundary pieces, and one roadmap component per free-space component that it reaches.

use std::collections::HashMap;

use super::{Roadmap, Weighting};
use crate::freespace::{Collision, FreeSpace};
use crate::scene::Scene;

fn scene(name: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../datasets/scenes")
        .join(name);
    Scene::from_file(path).unwrap()
}

fn components(map: &Roadmap) -> usize {
    let mut parent: Vec<usize> = (0..map.nodes.len()).collect();
    fn find(p: &mut Vec<usize>, i: usize) -> usize {
        if p[i] != i {
            let r = find(p, p[i]);
            p[i] = r;
        }
        p[i]
    }
    for e in &map.edges {
        let (a, b) = (find(&mut parent, e.a), find(&mut parent, e.b));
        parent[a] = b;
    }
    (0..map.nodes.len())
        .filter(|&i| find(&mut parent, i) == i)
        .count()
}

#[test]
fn gvg_nodes_are_inside_and_equidistant_and_each_free_piece_has_one_roadmap() {
    let flat = |_: [f64; 2], _: [f64; 2]| 0.0;
    let w = Weighting {
        mu: 1.0,
        gamma: 0.5,
        backward: &flat,
    };
    for name in [
        "obstacles.toml",
        "two_landmarks.toml",
        "four_landmarks.toml",
    ] {
        let s = scene(name);
        let col = Collision::new(&s);
        for k in 0..s.landmarks.len() {
            let fs = FreeSpace::new(&s, k, &col);
            let map = Roadmap::build(&fs, &w).unwrap();
            assert!(
                map.edges.len() >= 10,
                "{name} {k}: {} edges",
                map.edges.len()
            );
            // The diagram is built on the boundary simplified within the map's tolerance.
            let input = super::voronoi::simplified_boundary(&fs.region, map.input_tolerance);
            let d = |p: [f64; 2], [a, b]: &[[f64; 2]; 2]| {
                crate::freespace::geometry::point_segment_distance(p, *a, *b)
            };
            for n in &map.nodes {
                assert!(fs.contains(n.p));
                // A Voronoi vertex has at least two input segments at (nearly) its distance to
                // the input, and that distance is the node's clearance within the tolerance.
                let c = input
                    .iter()
                    .map(|s| d(n.p, s))
                    .fold(f64::INFINITY, f64::min);
                let near = input.iter().filter(|s| d(n.p, s) <= c + 1e-4).count();
                assert!(near >= 2, "{name} {k}: node {:?} touches {near} edges", n.p);
                assert!(
                    (c - n.clearance).abs() <= map.input_tolerance + 1e-9,
                    "{name} {k}: node {:?}: clearance {} vs {c} to the diagram's input",
                    n.p,
                    n.clearance
                );
            }
            for e in &map.edges {
                assert!(e.clearance > 0.0 && e.weight > 0.0);
                assert!(fs.segment_free(map.nodes[e.a].p, map.nodes[e.b].p));
            }
            // Pieces of the free space large enough to hold a GVG vertex each get one component.
            let mut pieces: Vec<usize> = map
                .nodes
                .iter()
                .map(|n| fs.component(n.p).unwrap())
                .collect();
            pieces.sort();
            pieces.dedup();
            let comps = components(&map);
            assert_eq!(
                comps,
                pieces.len(),
                "{name} {k}: roadmap components vs pieces"
            );
        }
    }
}

#[test]
fn weight_follows_length_backward_share_and_clearance() {
    use super::weight::weight;
    assert_eq!(weight(1.0, 0.0, 0.0, 2.0, 1.0), 2.0);
    assert_eq!(weight(1.0, 0.0, 0.5, 2.0, 1.0), 3.0);
    assert_eq!(weight(0.2, 0.0, 0.5, 2.0, 1.0), 2.4);
    assert_eq!(weight(1.0, 1.0, 0.0, 2.0, 1.0), 1.0);
}

/// The lazily sorted `nearest` yields every node once, in the order of a full stable sort by
/// distance.
#[test]
fn nearest_is_the_full_sort_by_distance() {
    let s = scene("four_landmarks.toml");
    let c = Collision::new(&s);
    let fs = FreeSpace::new(&s, 1, &c);
    let f = |_: [f64; 2], _: [f64; 2]| 0.0;
    let w = Weighting {
        mu: 1.0,
        gamma: 1.0,
        backward: &f,
    };
    let map = Roadmap::build(&fs, &w).unwrap();
    assert!(map.nodes.len() > 40);
    for p in [[1.0, 1.0], [7.3, 2.2], [15.0, 4.0], map.nodes[5].p] {
        let got: Vec<usize> = map.nearest(p).collect();
        let mut want: Vec<usize> = (0..map.nodes.len()).collect();
        let d = |i: usize| (map.nodes[i].p[0] - p[0]).hypot(map.nodes[i].p[1] - p[1]);
        want.sort_by(|&i, &j| d(i).total_cmp(&d(j)));
        assert_eq!(got, want);
    }
}

#[test]
fn a_roadmap_that_splits_a_piece_or_misses_one_is_not_whole() {
    let s = scene("obstacles.toml");
    let col = Collision::new(&s);
    let fs = FreeSpace::new(&s, 0, &col);
    let gvg = super::Gvg::of(&fs, super::voronoi::INPUT_TOLERANCE).unwrap();
    assert!(gvg.keeps_pieces_whole(&fs));
    // Two nodes of the same piece and no chord between them: two components in one piece.
    let (a, b) = (gvg.nodes[0], gvg.nodes[1]);
    assert_eq!(fs.component(a.p), fs.component(b.p));
    let split = super::Gvg {
        nodes: vec![a, b],
        chords: vec![],
    };
    assert!(!split.keeps_pieces_whole(&fs));
    let joined = super::Gvg {
        nodes: vec![a, b],
        chords: vec![(0, 1, 0.1)],
    };
    // Joined, but the scene's other pieces have no node.
    assert_eq!(joined.keeps_pieces_whole(&fs), fs.pieces() == 1);
}

/// The finite primary edges of the diagram by the Rust port of Boost.Polygon's algorithm,
/// selected as `voronoi::diagram_edges` selects Boost.Polygon's.
fn port_edges(input: &[[i32; 4]]) -> Vec<super::voronoi::VEdge> {
    use boostvoronoi::prelude::{Builder, Diagram};
    let diagram: Diagram = Builder::<i32>::default()
        .with_segments(input.iter())
        .and_then(|b| b.build())
        .expect("the port builds the diagram");
    let mut out = Vec::new();
    for edge in diagram.edges() {
        let id = edge.id();
        let Ok(twin) = edge.twin() else { continue };
        if twin.usize() < id.usize() || !edge.is_primary() {
            continue;
        }
        let (Some(v0), Ok(Some(v1))) = (edge.vertex0(), diagram.edge_get_vertex1(id)) else {
            continue;
        };
        let (Ok(p0), Ok(p1)) = (diagram.vertex(v0), diagram.vertex(v1)) else {
            continue;
        };
        out.push(super::voronoi::VEdge {
            a: (v0.usize(), [p0.x(), p0.y()]),
            b: (v1.usize(), [p1.x(), p1.y()]),
        });
    }
    out
}

#[test]
fn boost_polygon_and_its_rust_port_give_the_same_diagram() {
    use super::voronoi::{diagram_edges, simplified_boundary, snapped};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/scenes");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let (mut diagrams, mut edges) = (0, 0);
    for file in &files {
        let s = Scene::from_file(file).unwrap();
        let col = Collision::new(&s);
        for k in 0..s.landmarks.len() {
            let fs = FreeSpace::new(&s, k, &col);
            for tolerance in [0.0, 0.01, 0.05] {
                let input = snapped(&simplified_boundary(&fs.region, tolerance));
                let (cpp, port) = (diagram_edges(&input).unwrap(), port_edges(&input));
                let what = format!("{} landmark {k} at {tolerance} m", file.display());
                assert_eq!(cpp.len(), port.len(), "{what}: edge counts");
                // The same chords (vertex numbering may differ: the port short-cuts a few
                // degenerate events), within 1e-6 units (10 pm).
                let close =
                    |u: [f64; 2], v: [f64; 2]| (u[0] - v[0]).abs().max((u[1] - v[1]).abs()) <= 1e-6;
                let mut unmatched: Vec<&super::voronoi::VEdge> = port.iter().collect();
                for c in &cpp {
                    let at = unmatched.iter().position(|p| {
                        (close(c.a.1, p.a.1) && close(c.b.1, p.b.1))
                            || (close(c.a.1, p.b.1) && close(c.b.1, p.a.1))
                    });
                    let Some(i) = at else {
                        panic!("{what}: {:?}–{:?} has no twin in the port", c.a.1, c.b.1)
                    };
                    unmatched.swap_remove(i);
                }
                // A vertex index names one point (roadmap nodes are merged by index).
                let mut at: HashMap<usize, [f64; 2]> = HashMap::new();
                for (i, p) in cpp.iter().flat_map(|e| [e.a, e.b]) {
                    assert_eq!(*at.entry(i).or_insert(p), p, "{what}: vertex {i}");
                }
                diagrams += 1;
                edges += cpp.len();
            }
        }
    }
    assert!(
        diagrams >= 40 && edges > 5000,
        "{diagrams} diagrams, {edges} edges"
    );
}
