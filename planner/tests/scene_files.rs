//! The scene files shipped with vigil load, and each malformed scene under
//! `tests/data/bad_scenes/` yields exactly the messages its `# expect:` lines list.

use std::path::{Path, PathBuf};

use vigil_planner::scene::{LandmarkKind, Scene, SceneError};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn toml_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shipped_scene_is_valid() {
    let files = toml_files("datasets/scenes");
    assert!(files.len() >= 4, "expected the paper's four scenarios");
    for f in files {
        let scene = Scene::from_file(&f).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.query.is_some(), "{}: has no query", f.display());
    }
}

#[test]
fn shipped_scenes_cover_the_papers_scenarios() {
    let counts: Vec<(usize, usize)> = toml_files("datasets/scenes")
        .iter()
        .map(|f| {
            let s = Scene::from_file(f).unwrap();
            (s.landmarks.len(), s.obstacles.len())
        })
        .collect();
    assert!(counts.contains(&(1, 0)), "one landmark in free space");
    assert!(
        counts.iter().any(|&(l, o)| l == 1 && o > 0),
        "one landmark among obstacles"
    );
    assert!(
        counts.iter().any(|&(l, o)| l == 2 && o > 0),
        "two landmarks and an obstacle"
    );
    assert!(
        counts.iter().any(|&(l, o)| l == 4 && o > 0),
        "four landmarks among obstacles"
    );
}

#[test]
fn each_bad_scene_yields_exactly_its_expected_messages() {
    let files = toml_files("tests/data/bad_scenes");
    assert!(files.len() >= 12);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let expected: Vec<String> = text
            .lines()
            .filter_map(|l| l.strip_prefix("# expect: "))
            .map(|m| format!("{}:{m}", f.display()))
            .collect();
        assert!(!expected.is_empty(), "{}: no `# expect:` line", f.display());
        let err = Scene::from_file(&f).expect_err(&format!("{} must be rejected", f.display()));
        assert_eq!(err.lines(), expected, "{}", f.display());
    }
}

#[test]
fn a_missing_file_is_named_in_the_error() {
    let err = Scene::from_file("/no/such/scene.toml").unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }));
    assert!(
        err.to_string()
            .starts_with("/no/such/scene.toml: cannot read scene file")
    );
}

#[test]
fn angles_are_converted_to_radians_and_clockwise_polygons_reoriented() {
    let text = r#"
        [bounds]
        min = [-5.0, -5.0]
        max = [5.0, 5.0]
        [robot]
        radius = 0.3
        fov_deg = [-20.0, 35.0]
        step_length = 0.2
        step_width = 0.19
        [[landmark]]
        name = "a"
        position = [0.0, 0.0, 1.0]
        kind = "apriltag"
        family = "tag36h11"
        id = 4
        size = 0.1
        [[obstacle]]
        polygon = [[1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]]
        [query]
        start = [-3.0, 0.0, 0.0]
        goal = [3.0, 0.0, 180.0]
    "#;
    let s = Scene::from_toml_str(text, "inline.toml").unwrap();
    assert!((s.robot.fov.0 - (-20f64).to_radians()).abs() < 1e-15);
    assert!((s.robot.fov.1 - 35f64.to_radians()).abs() < 1e-15);
    // without `range`, r_min is the robot's radius (a landmark inside the disc has no bearing)
    assert_eq!(s.robot.range, (s.robot.radius, f64::INFINITY));
    let q = s.query.unwrap();
    assert!((q.goal[2] - std::f64::consts::PI).abs() < 1e-15);
    let p = &s.obstacles[0].polygon;
    let twice_area: f64 = (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    assert!(twice_area > 0.0, "polygon must be counter-clockwise");
    assert_eq!(
        s.landmarks[0].kind,
        LandmarkKind::Apriltag {
            family: "tag36h11".into(),
            ids: vec![4],
            size: 0.1
        }
    );
}

#[test]
fn model_paths_resolve_against_the_scene_folder() {
    let dir = std::env::temp_dir().join(format!("vigil-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("box.cao"), "V1\n").unwrap();
    let text = r#"
        [bounds]
        min = [0.0, 0.0]
        max = [4.0, 4.0]
        [robot]
        radius = 0.3
        fov_deg = 30.0
        step_length = 0.2
        step_width = 0.19
        [[landmark]]
        name = "box"
        position = [2.0, 2.0, 0.5]
        kind = "model"
        model = "box.cao"
    "#;
    let s = Scene::from_toml_str(text, dir.join("scene.toml")).unwrap();
    assert_eq!(
        s.landmarks[0].kind,
        LandmarkKind::Model {
            model: dir.join("box.cao"),
            init: None,
            texture: None,
            klt: true
        }
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn face_mounted_landmarks_face_outwards_and_explicit_facings_apply() {
    let text = r#"
        [bounds]
        min = [-5.0, -5.0]
        max = [5.0, 5.0]
        [robot]
        radius = 0.3
        fov_deg = 30.0
        step_length = 0.2
        step_width = 0.19
        [[landmark]]
        name = "on_face"
        position = [1.5, 1.0005, 1.0]
        kind = "apriltag"
        family = "tag36h11"
        id = 0
        size = 0.1
        [[landmark]]
        name = "free"
        position = [-2.0, 0.0, 1.0]
        kind = "apriltag"
        family = "tag36h11"
        id = 1
        size = 0.1
        [[landmark]]
        name = "narrow"
        position = [0.0, -3.0, 1.0]
        kind = "apriltag"
        family = "tag36h11"
        id = 2
        size = 0.1
        facing_deg = 90.0
        max_incidence_deg = 45.0
        [[obstacle]]
        polygon = [[1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]]
    "#;
    let s = Scene::from_toml_str(text, "inline.toml").unwrap();
    let [on_face, free, narrow] = [&s.landmarks[0], &s.landmarks[1], &s.landmarks[2]];
    // The bottom face of the (clockwise-given) square faces −y.
    let n = on_face
        .facing
        .expect("a face-mounted landmark gets its face's normal");
    assert!(
        (n + std::f64::consts::FRAC_PI_2).abs() < 1e-12,
        "normal {n}"
    );
    assert!((on_face.max_incidence - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert!(on_face.faces([1.5, 0.0]) && on_face.faces([3.0, 0.99]));
    assert!(!on_face.faces([1.5, 3.0]) && !on_face.faces([3.0, 1.1]));
    assert_eq!(free.facing, None);
    assert!(free.faces([-2.0, 4.0]) && free.faces([-4.0, -0.1]));
    // 45° either side of +y, measured from the landmark.
    assert!(narrow.faces([0.0, 0.0]) && narrow.faces([0.9, -2.0]));
    assert!(!narrow.faces([1.1, -2.0]) && !narrow.faces([1.0, -3.0]));
}
