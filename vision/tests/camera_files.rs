//! Camera files load as ViSP and OpenCV define them, and projections agree with OpenCV's own.

use std::path::{Path, PathBuf};

use vigil_vision::VisionError;
use vigil_vision::camera::{Camera, Distortion};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/cameras")
        .join(name)
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-camera-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn the_tracker_settings_of_mbt_cube_give_its_camera() {
    let cam = Camera::from_visp_xml("/usr/share/visp-images-data/ViSP-images/mbt/cube.xml", None)
        .unwrap();
    assert_eq!(
        (cam.px, cam.py, cam.u0, cam.v0),
        (547.7367575, 542.0744058, 338.7036994, 234.5083345)
    );
    assert_eq!(cam.distortion, Distortion::None);
    assert_eq!(cam.size, None);
}

#[test]
fn a_vpxmlparsercamera_file_prefers_the_distortion_model_and_selects_by_name() {
    let cam = Camera::from_visp_xml(data("visp_camera.xml"), None).unwrap();
    assert_eq!(cam.size, Some([640, 480]));
    assert_eq!(
        (cam.px, cam.py, cam.u0, cam.v0),
        (598.61, 598.07, 320.14, 241.07)
    );
    assert_eq!(
        cam.distortion,
        Distortion::Visp {
            kud: -0.0526,
            kdu: 0.0531
        }
    );
    let head = Camera::from_visp_xml(data("visp_camera.xml"), Some("head")).unwrap();
    assert_eq!((head.size, head.px), (Some([320, 240]), 207.85));
    let err = Camera::from_visp_xml(data("visp_camera.xml"), Some("tail")).unwrap_err();
    assert!(
        err.to_string()
            .ends_with("<root>: no <camera> whose <name> is \"tail\" below the root element"),
        "{err}"
    );
}

#[test]
fn opencv_yaml_written_by_opencv_loads() {
    let cam = Camera::from_opencv_yaml(data("opencv_calib.yml")).unwrap();
    assert_eq!(cam.size, Some([640, 480]));
    assert_eq!(
        (cam.px, cam.py, cam.u0, cam.v0),
        (520.0, 515.0, 318.0, 245.0)
    );
    assert_eq!(
        cam.distortion,
        Distortion::OpenCv {
            k1: -0.28,
            k2: 0.07,
            p1: 1e-3,
            p2: -5e-4,
            k3: 0.01
        }
    );
}

#[test]
fn projections_match_cv2_project_points() {
    let cam = Camera::from_opencv_yaml(data("opencv_calib.yml")).unwrap();
    let text = std::fs::read_to_string(data("opencv_projections.csv")).unwrap();
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let uv = cam.project([v[0], v[1], v[2]]).unwrap();
        worst = worst.max((uv[0] - v[3]).hypot(uv[1] - v[4]));
        let back = cam.unproject([v[3], v[4]]);
        let (x, y) = (v[0] / v[2], v[1] / v[2]);
        assert!(
            (back[0] - x).hypot(back[1] - y) < 1e-10,
            "unproject at row {n}"
        );
        n += 1;
    }
    assert_eq!(n, 200);
    assert!(
        worst < 1e-9,
        "worst pixel difference vs cv2.projectPoints: {worst}"
    );
}

#[test]
fn the_old_opencv_yaml_header_is_accepted() {
    let text = std::fs::read_to_string(data("opencv_calib.yml"))
        .unwrap()
        .replacen("%YAML 1.2", "%YAML:1.0", 1);
    let cam = Camera::from_opencv_yaml(scratch("old.yml", &text)).unwrap();
    assert_eq!(cam.px, 520.0);
}

fn err_text(r: Result<Camera, VisionError>) -> String {
    r.unwrap_err().to_string()
}

#[test]
fn bad_camera_files_name_the_file_field_and_reason() {
    let p = scratch("broken.xml", "<conf><camera><px>5</px></conf>");
    let msg = err_text(Camera::from_visp_xml(&p, None));
    assert!(
        msg.starts_with(&format!("camera file {}: not well-formed XML", p.display())),
        "{msg}"
    );

    let p = scratch(
        "nopy.xml",
        "<conf>\n<camera>\n<px>500</px><u0>320</u0><v0>240</v0></camera></conf>",
    );
    let msg = err_text(Camera::from_visp_xml(&p, None));
    assert_eq!(
        msg,
        format!(
            "camera file {}: <camera> (line 2): missing <py>",
            p.display()
        )
    );

    let p = scratch(
        "nan.xml",
        "<conf><camera><px>abc</px><py>5</py><u0>1</u0><v0>1</v0></camera></conf>",
    );
    let msg = err_text(Camera::from_visp_xml(&p, None));
    assert_eq!(
        msg,
        format!(
            "camera file {}: <px> (line 1): expected a finite number, got \"abc\"",
            p.display()
        )
    );

    let p = scratch(
        "neg.xml",
        "<conf><camera><px>-5</px><py>5</py><u0>1</u0><v0>1</v0></camera></conf>",
    );
    assert!(
        err_text(Camera::from_visp_xml(&p, None))
            .contains("camera parameter px: focal length must be a positive")
    );

    let p = scratch(
        "short.yml",
        "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [1., 0., 2.]\n",
    );
    let msg = err_text(Camera::from_opencv_yaml(&p));
    assert_eq!(
        msg,
        format!(
            "camera file {}: camera_matrix.data: has 3 numbers but rows × cols = 3 × 3",
            p.display()
        )
    );

    let p = scratch("none.yml", "image_width: 640\n");
    let msg = err_text(Camera::from_opencv_yaml(&p));
    assert_eq!(
        msg,
        format!("camera file {}: camera_matrix: missing", p.display())
    );

    let p = scratch("bad.yml", "camera_matrix: [1, 2\n");
    assert!(err_text(Camera::from_opencv_yaml(&p)).contains("not valid YAML"));

    let msg = err_text(Camera::from_opencv_yaml("/no/such/calib.yml"));
    assert!(
        msg.starts_with("camera file /no/such/calib.yml: cannot read"),
        "{msg}"
    );
}

#[test]
fn a_ros_camera_info_yaml_loads_as_plumb_bob() {
    let cam = Camera::from_file(data("ros_camera_info.yaml"), None).unwrap();
    assert_eq!(cam.size, Some([640, 480]));
    assert_eq!(
        (cam.px, cam.py, cam.u0, cam.v0),
        (520.5, 515.75, 318.25, 245.5)
    );
    assert_eq!(
        cam.distortion,
        Distortion::OpenCv {
            k1: -0.28,
            k2: 0.07,
            p1: 0.001,
            p2: -0.0005,
            k3: 0.01
        }
    );
}

#[test]
fn ros_camera_info_models_other_than_plumb_bob_and_uncalibrated_cameras_are_refused() {
    let text = std::fs::read_to_string(data("ros_camera_info.yaml")).unwrap();
    let p = scratch("fisheye.yaml", &text.replace("plumb_bob", "equidistant"));
    let msg = err_text(Camera::from_file(&p, None));
    assert!(
        msg.contains("distortion_model: \"equidistant\" is not supported"),
        "{msg}"
    );
    let p = scratch("none.yaml", &text.replace("plumb_bob", "none"));
    let msg = err_text(Camera::from_file(&p, None));
    assert!(msg.contains("distortion_model is none but"), "{msg}");
    let p = scratch(
        "uncalibrated.yaml",
        &text.replace("[520.5, 0, 318.25", "[0, 0, 0"),
    );
    let msg = err_text(Camera::from_file(&p, None));
    assert!(
        msg.contains("K[0] = 0: the camera is not calibrated"),
        "{msg}"
    );
}
