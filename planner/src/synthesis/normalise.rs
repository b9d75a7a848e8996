//! The normalised frame of a query (`docs/synthesis.md` §1): landmark at the origin, start at polar
//! (1, 0), lengths divided by the start's distance to the landmark, optionally mirrored
//! (y → −y, which swaps S+ and S− and maps the FOV (φ−, φ+) to (−φ+, −φ−)). Positions are
//! kept in polar coordinates (r, ψ) with ψ unwrapped (on the universal cover, so windings
//! are distinct goals).

use super::Sign;

/// A position in the normalised frame: radius (units of the start distance) and unwrapped
/// polar angle, radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Polar {
    pub r: f64,
    pub psi: f64,
}

impl Polar {
    /// The normalised start, (1, 0).
    pub const START: Polar = Polar { r: 1.0, psi: 0.0 };

    /// Euclidean distance between two normalised positions, accurate for nearby points:
    /// d² = (r₁ − r₂)² + 4 r₁ r₂ sin²(Δψ/2) (the law of cosines cancels catastrophically).
    pub fn distance(self, other: Polar) -> f64 {
        let half = (0.5 * (self.psi - other.psi)).sin();
        ((self.r - other.r).powi(2) + 4.0 * self.r * other.r * half * half).sqrt()
    }
}

/// Maps normalised positions back to the world.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    /// World position of the landmark.
    pub landmark: [f64; 2],
    /// World distance from the landmark to the start (the unit length).
    pub scale: f64,
    /// World polar angle of the start about the landmark.
    pub psi0: f64,
    /// Whether the normalised frame is mirrored (y → −y).
    pub mirror: bool,
}

impl Frame {
    /// World position of a normalised one.
    pub fn world_of(&self, p: Polar) -> [f64; 2] {
        let psi = if self.mirror { -p.psi } else { p.psi };
        let (sin, cos) = (self.psi0 + psi).sin_cos();
        [
            self.landmark[0] + self.scale * p.r * cos,
            self.landmark[1] + self.scale * p.r * sin,
        ]
    }

    /// World sign of a spiral of normalised sign `sign`.
    pub fn world_sign(&self, sign: Sign) -> Sign {
        if self.mirror { sign.flipped() } else { sign }
    }
}
