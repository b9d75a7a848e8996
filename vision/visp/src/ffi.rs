//! The cxx bridge: plain data shared with the C++ shim (`src/shim.cpp`, `include/shim.h`).
//!
//! Nothing here is public: the safe API lives in the other modules, which validate their input
//! before crossing and turn the C++ exceptions (cxx errors) into [`crate::Error`].

#[cxx::bridge(namespace = "vigil_visp")]
pub(crate) mod bridge {
    /// An 8-bit grayscale image: `height` rows of `width` pixels, row `r` starting at byte
    /// `r * stride` of `pixels`.
    struct GrayImage<'a> {
        pixels: &'a [u8],
        width: u32,
        height: u32,
        stride: u32,
    }

    /// Pinhole intrinsics without distortion, ViSP convention: pixels.
    struct Intrinsics {
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
    }

    /// A homogeneous transform, row-major, translation in metres.
    struct Matrix4 {
        m: [f64; 16],
    }

    /// One 2D–3D correspondence: pixel (u, v) and the point (x, y, z) in the object frame, metres.
    struct Correspondence {
        u: f64,
        v: f64,
        x: f64,
        y: f64,
        z: f64,
    }

    /// What one call of `vpMbGenericTracker::track` gave: the pose, ViSP's projection error
    /// (degrees) and, when ViSP gave up on the frame, its exception message.
    struct TrackOutcome {
        c_m_o: Matrix4,
        projection_error: f64,
        failure: String,
    }

    /// A segment of the loaded CAD model: its two ends (x, y, z) in the object frame, metres.
    struct ModelLine {
        a: [f64; 3],
        b: [f64; 3],
    }

    /// One tag found by `vpDetectorAprilTag`: its id and corners (u0, v0, …, u3, v3), pixels.
    struct TagCorners {
        id: i32,
        corners: [f64; 8],
    }

    /// A point feature: normalised coordinates (x, y) and depth z (metres) in the camera frame.
    struct PointFeature {
        x: f64,
        y: f64,
        z: f64,
    }

    /// What `vpServo::computeControlLaw` gave: the camera velocity (vx, vy, vz, wx, wy, wz;
    /// m/s and rad/s, camera frame), the error s − s* and the interaction matrix used
    /// (row-major, 2n × 6).
    struct ServoOutput {
        velocity: [f64; 6],
        error: Vec<f64>,
        interaction: Vec<f64>,
    }

    /// The options of one `vpServo` step: interaction matrix type (0 current, 1 desired,
    /// 2 mean), inversion (0 pseudo-inverse, 1 transpose), the gain (constant, or ViSP's
    /// adaptive gain λ0, λ∞, λ′0 when `adaptive`), and, when `continuity`, the time `t` (s)
    /// since the switch and μ (1/s) of `computeControlLaw(t)`.
    struct ServoOptions {
        interaction: u32,
        inversion: u32,
        gain: f64,
        adaptive: bool,
        gain_at_zero: f64,
        gain_at_infinity: f64,
        slope_at_zero: f64,
        continuity: bool,
        t: f64,
        mu: f64,
    }

    unsafe extern "C++" {
        include!("vigil-visp/include/shim.h");

        type Tracker;

        fn klt_available() -> bool;
        fn new_tracker(klt: bool) -> Result<UniquePtr<Tracker>>;
        fn load_settings(self: Pin<&mut Tracker>, path: &str) -> Result<()>;
        fn load_model(self: Pin<&mut Tracker>, path: &str) -> Result<()>;
        fn intrinsics(self: &Tracker) -> Intrinsics;
        fn init_from_pose(
            self: Pin<&mut Tracker>,
            image: &GrayImage,
            c_m_o: &Matrix4,
        ) -> Result<()>;
        fn init_from_points(
            self: Pin<&mut Tracker>,
            image: &GrayImage,
            points: &[Correspondence],
        ) -> Result<Matrix4>;
        fn track(self: Pin<&mut Tracker>, image: &GrayImage) -> Result<TrackOutcome>;
        fn model_lines(self: &Tracker) -> Result<Vec<ModelLine>>;

        fn matrix_from_pose_vector(pose: &[f64; 6]) -> Matrix4;
        fn detect_apriltags(
            image: &GrayImage,
            family: u32,
            decimate: f32,
        ) -> Result<Vec<TagCorners>>;
        fn servo_control_law(
            current: &[PointFeature],
            desired: &[PointFeature],
            interaction: u32,
            gain: f64,
        ) -> Result<ServoOutput>;
        fn servo_step(
            initial: &[PointFeature],
            current: &[PointFeature],
            desired: &[PointFeature],
            options: &ServoOptions,
        ) -> Result<ServoOutput>;
    }
}

// SAFETY: a `Tracker` owns all its state (the ViSP tracker, its camera and image buffer) and
// touches no thread-local or global state besides the std::cout/std::cerr redirection, which
// the shim counts and restores under a process-wide mutex; it can move between threads (but is
// not `Sync`: `&Tracker` methods read the ViSP tracker, `Pin<&mut Tracker>` ones modify it).
unsafe impl Send for bridge::Tracker {}
