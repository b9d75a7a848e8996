//! The tag families libapriltag 3.3 ships, their names and their grid layout.

use std::fmt;
#[cfg(feature = "apriltag")]
use std::ptr::NonNull;
use std::str::FromStr;

#[cfg(feature = "apriltag")]
use super::ffi;
use crate::VisionError;

/// A tag family of libapriltag 3.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// `tag16h5`: 4×4 data bits, minimum Hamming distance 5, 30 codes.
    Tag16h5,
    /// `tag25h9`: 5×5 data bits, minimum Hamming distance 9, 35 codes.
    Tag25h9,
    /// `tag36h10`: 6×6 data bits, minimum Hamming distance 10, 2320 codes.
    Tag36h10,
    /// `tag36h11`: 6×6 data bits, minimum Hamming distance 11, 587 codes (the common choice).
    Tag36h11,
    /// `tagCircle21h7`: 21 data bits on a round layout, minimum Hamming distance 7, 38 codes.
    TagCircle21h7,
    /// `tagCircle49h12`: 49 data bits on a round layout, minimum Hamming distance 12, 65535 codes.
    TagCircle49h12,
    /// `tagCustom48h12`: 48 data bits, minimum Hamming distance 12, 42211 codes.
    TagCustom48h12,
    /// `tagStandard41h12`: 41 data bits, minimum Hamming distance 12, 2115 codes.
    TagStandard41h12,
    /// `tagStandard52h13`: 52 data bits, minimum Hamming distance 13, 48714 codes.
    TagStandard52h13,
}

/// The cell grid of a family's tag image (see [`super::tag_image`]): the image is
/// `total_width × total_width` cells, and the square the detector finds (whose corners are
/// [`super::Detection::corners`] and whose side is the tag size used for pose estimation) is
/// the `width_at_border × width_at_border` block of cells starting at cell
/// `border_start() = (total_width − width_at_border) / 2` in x and y.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TagGrid {
    /// Side of the whole tag image, in cells.
    pub total_width: u32,
    /// Side of the detected square, in cells.
    pub width_at_border: u32,
    /// `false`: the detected square is a black border on a white surround (classic families);
    /// `true`: a white square on a black ring, with data bits outside it as well as inside.
    pub reversed_border: bool,
}

/// White cells printed round a tag image on the boards and columns vigil's worlds carry, so
/// that the detector finds the border against a quiet margin.
pub const BOARD_QUIET_CELLS: u32 = 2;

impl TagGrid {
    /// The first cell (in x and in y) of the detected square.
    pub fn border_start(&self) -> u32 {
        (self.total_width - self.width_at_border) / 2
    }

    /// Side (metres) of the printed board that holds a tag whose detected square has side
    /// `size`: the tag image and [`BOARD_QUIET_CELLS`] white cells round it.
    pub fn board_side(&self, size: f64) -> f64 {
        size / f64::from(self.width_at_border) * f64::from(self.total_width + 2 * BOARD_QUIET_CELLS)
    }
}

/// Static facts about a family; `tests` check them against libapriltag.
struct Spec {
    name: &'static str,
    bits: u32,
    min_hamming: u32,
    codes: u32,
    grid: TagGrid,
    #[cfg(feature = "apriltag")]
    create: ffi::FamilyCreate,
    #[cfg(feature = "apriltag")]
    destroy: ffi::FamilyDestroy,
}

const fn grid(total_width: u32, width_at_border: u32, reversed_border: bool) -> TagGrid {
    TagGrid {
        total_width,
        width_at_border,
        reversed_border,
    }
}

impl Family {
    /// Every family, in declaration order.
    pub const ALL: [Family; 9] = [
        Family::Tag16h5,
        Family::Tag25h9,
        Family::Tag36h10,
        Family::Tag36h11,
        Family::TagCircle21h7,
        Family::TagCircle49h12,
        Family::TagCustom48h12,
        Family::TagStandard41h12,
        Family::TagStandard52h13,
    ];

    fn spec(self) -> Spec {
        macro_rules! spec {
            ($name:literal, $bits:expr, $h:expr, $codes:expr, $grid:expr, $create:ident, $destroy:ident) => {
                Spec {
                    name: $name,
                    bits: $bits,
                    min_hamming: $h,
                    codes: $codes,
                    grid: $grid,
                    #[cfg(feature = "apriltag")]
                    create: ffi::$create,
                    #[cfg(feature = "apriltag")]
                    destroy: ffi::$destroy,
                }
            };
        }
        match self {
            Family::Tag16h5 => spec!(
                "tag16h5",
                16,
                5,
                30,
                grid(8, 6, false),
                tag16h5_create,
                tag16h5_destroy
            ),
            Family::Tag25h9 => spec!(
                "tag25h9",
                25,
                9,
                35,
                grid(9, 7, false),
                tag25h9_create,
                tag25h9_destroy
            ),
            Family::Tag36h10 => spec!(
                "tag36h10",
                36,
                10,
                2320,
                grid(10, 8, false),
                tag36h10_create,
                tag36h10_destroy
            ),
            Family::Tag36h11 => spec!(
                "tag36h11",
                36,
                11,
                587,
                grid(10, 8, false),
                tag36h11_create,
                tag36h11_destroy
            ),
            Family::TagCircle21h7 => spec!(
                "tagCircle21h7",
                21,
                7,
                38,
                grid(9, 5, true),
                tagCircle21h7_create,
                tagCircle21h7_destroy
            ),
            Family::TagCircle49h12 => spec!(
                "tagCircle49h12",
                49,
                12,
                65535,
                grid(11, 5, true),
                tagCircle49h12_create,
                tagCircle49h12_destroy
            ),
            Family::TagCustom48h12 => spec!(
                "tagCustom48h12",
                48,
                12,
                42211,
                grid(10, 6, true),
                tagCustom48h12_create,
                tagCustom48h12_destroy
            ),
            Family::TagStandard41h12 => spec!(
                "tagStandard41h12",
                41,
                12,
                2115,
                grid(9, 5, true),
                tagStandard41h12_create,
                tagStandard41h12_destroy
            ),
            Family::TagStandard52h13 => spec!(
                "tagStandard52h13",
                52,
                13,
                48714,
                grid(10, 6, true),
                tagStandard52h13_create,
                tagStandard52h13_destroy
            ),
        }
    }

    /// libapriltag's name, e.g. `"tag36h11"`, `"tagStandard41h12"`.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// Number of data bits per tag.
    pub fn bits(self) -> u32 {
        self.spec().bits
    }

    /// Minimum Hamming distance between two codes of the family (the `hNN` of its name).
    pub fn min_hamming(self) -> u32 {
        self.spec().min_hamming
    }

    /// Number of codes (valid ids are `0..code_count()`).
    pub fn code_count(self) -> u32 {
        self.spec().codes
    }

    /// The cell layout of the family's tag image.
    pub fn grid(self) -> TagGrid {
        self.spec().grid
    }

    /// The number of bit errors corrected by default: 2, except 1 for the three families with
    /// tens of thousands of codes (tagCircle49h12, tagCustom48h12, tagStandard52h13), whose
    /// libapriltag decode table at 2 would take 4–8 GB. See [`Family::decode_table_bytes`].
    pub fn default_max_hamming(self) -> u8 {
        if self.decode_table_bytes(2) > MAX_DECODE_TABLE_BYTES {
            1
        } else {
            2
        }
    }

    /// Memory, in bytes, of libapriltag 3.3's quick-decode table when correcting up to
    /// `max_hamming` bit errors (the table `apriltag_detector_add_family_bits` allocates: 3
    /// slots of 16 bytes per code and per error pattern it enumerates).
    pub fn decode_table_bytes(self, max_hamming: u8) -> u64 {
        let n = u64::from(self.code_count());
        let b = u64::from(self.bits());
        let mut patterns = 1;
        if max_hamming >= 1 {
            patterns += b;
        }
        if max_hamming >= 2 {
            patterns += b * (b - 1);
        }
        if max_hamming >= 3 {
            patterns += b * (b - 1) * (b - 2);
        }
        n * patterns * 3 * 16
    }
}

/// The largest quick-decode table [`super::Detector::new`] accepts (1 GiB).
pub const MAX_DECODE_TABLE_BYTES: u64 = 1 << 30;

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Family {
    type Err = VisionError;

    /// Parses libapriltag names (`"tag36h11"`, `"tagStandard41h12"`), ViSP's enum names
    /// (`"TAG_36h11"`, `"TAG_CIRCLE21h7"`) and ViSP's file-name style (`"36h11"`, `"tag36_11"`,
    /// `"tag16_05"`, `"tag41_12"`), case-insensitively. A name without its qualifier
    /// (circle, custom, standard) is accepted when bits and Hamming distance identify one family.
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        parse(name).ok_or_else(|| VisionError::UnknownFamily {
            name: name.to_string(),
            expected: Family::ALL.map(Family::name).join(", "),
        })
    }
}

fn parse(name: &str) -> Option<Family> {
    let lower = name.trim().to_ascii_lowercase();
    let rest = lower.strip_prefix("tag").unwrap_or(&lower);
    let rest = rest.strip_prefix('_').unwrap_or(rest);
    let (qualifier, rest) = ["circle", "custom", "standard"]
        .into_iter()
        .find_map(|q| rest.strip_prefix(q).map(|r| (Some(q), r)))
        .unwrap_or((None, rest));
    let rest = rest.strip_prefix('_').unwrap_or(rest);
    let (bits, hamming) = rest.split_once(['h', '_'])?;
    let is_number = |s: &str| !s.is_empty() && s.bytes().all(|c| c.is_ascii_digit());
    if !is_number(bits) || !is_number(hamming) {
        return None;
    }
    let (bits, hamming): (u32, u32) = (bits.parse().ok()?, hamming.parse().ok()?);
    Family::ALL.into_iter().find(|f| {
        let own_qualifier = ["circle", "custom", "standard"]
            .into_iter()
            .find(|q| f.name().to_ascii_lowercase().contains(q));
        f.bits() == bits
            && f.min_hamming() == hamming
            && (qualifier.is_none() || qualifier == own_qualifier)
    })
}

/// A libapriltag family object, created by the family's `*_create` and freed on drop.
#[cfg(feature = "apriltag")]
pub(crate) struct FamilyHandle {
    family: Family,
    raw: NonNull<ffi::apriltag_family_t>,
}

#[cfg(feature = "apriltag")]
impl FamilyHandle {
    pub(crate) fn new(family: Family) -> Result<Self, VisionError> {
        let spec = family.spec();
        // SAFETY: the family constructors take no arguments and return an owned object or NULL.
        let raw =
            NonNull::new(unsafe { (spec.create)() }).ok_or_else(|| VisionError::AprilTag {
                what: format!("{}_create()", spec.name),
            })?;
        Ok(Self { family, raw })
    }

    pub(crate) fn family(&self) -> Family {
        self.family
    }

    pub(crate) fn as_ptr(&self) -> *mut ffi::apriltag_family_t {
        self.raw.as_ptr()
    }

    /// The C struct, for reading its fields.
    pub(crate) fn raw(&self) -> &ffi::apriltag_family_t {
        // SAFETY: `raw` points to a live family object owned by `self`.
        unsafe { self.raw.as_ref() }
    }
}

#[cfg(feature = "apriltag")]
impl Drop for FamilyHandle {
    fn drop(&mut self) {
        // SAFETY: `raw` came from this family's `*_create` and is freed exactly once.
        unsafe { (self.family.spec().destroy)(self.raw.as_ptr()) }
    }
}

// SAFETY: the family object is plain heap data owned by this handle; libapriltag keeps no
// thread-affine state in it.
#[cfg(feature = "apriltag")]
unsafe impl Send for FamilyHandle {}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "apriltag")]
    #[test]
    fn static_facts_match_libapriltag() {
        for family in Family::ALL {
            let handle = FamilyHandle::new(family).unwrap();
            let raw = handle.raw();
            // SAFETY: `name` is a NUL-terminated string owned by the family object.
            let c_name = unsafe { std::ffi::CStr::from_ptr(raw.name) };
            assert_eq!(c_name.to_str().unwrap(), family.name());
            assert_eq!(raw.nbits, family.bits(), "{family}");
            assert_eq!(raw.h, family.min_hamming(), "{family}");
            assert_eq!(raw.ncodes, family.code_count(), "{family}");
            let grid = family.grid();
            assert_eq!(raw.total_width as u32, grid.total_width, "{family}");
            assert_eq!(raw.width_at_border as u32, grid.width_at_border, "{family}");
            assert_eq!(raw.reversed_border, grid.reversed_border, "{family}");
        }
    }

    #[test]
    fn canonical_names_round_trip() {
        for family in Family::ALL {
            assert_eq!(family.name().parse::<Family>().unwrap(), family);
            assert_eq!(family.to_string(), family.name());
        }
    }

    #[test]
    fn visp_style_names_parse() {
        let cases = [
            ("36h11", Family::Tag36h11),
            ("tag36_11", Family::Tag36h11),
            ("TAG_36h11", Family::Tag36h11),
            ("tag16_05", Family::Tag16h5),
            ("tag25_09", Family::Tag25h9),
            ("36h10", Family::Tag36h10),
            ("tag21_07", Family::TagCircle21h7),
            ("TAG_CIRCLE21h7", Family::TagCircle21h7),
            ("tag49_12", Family::TagCircle49h12),
            ("TAG_CUSTOM48h12", Family::TagCustom48h12),
            ("tag48_12", Family::TagCustom48h12),
            ("TAG_STANDARD41h12", Family::TagStandard41h12),
            ("tag41_12", Family::TagStandard41h12),
            ("standard52h13", Family::TagStandard52h13),
            ("tag52_13", Family::TagStandard52h13),
        ];
        for (name, family) in cases {
            assert_eq!(name.parse::<Family>().unwrap(), family, "{name}");
        }
    }

    #[test]
    fn wrong_names_are_rejected_with_the_list_of_families() {
        for name in [
            "",
            "tag36h12",
            "circle36h11",
            "tag36",
            "tagh11",
            "36x11",
            "tag3 6h11",
        ] {
            let err = name.parse::<Family>().unwrap_err();
            let message = err.to_string();
            assert!(message.contains(&format!("{name:?}")), "{message}");
            assert!(message.contains("tag36h11, tagCircle21h7"), "{message}");
        }
    }

    #[test]
    fn large_families_default_to_one_corrected_bit() {
        let one: Vec<Family> = Family::ALL
            .into_iter()
            .filter(|f| f.default_max_hamming() == 1)
            .collect();
        assert_eq!(
            one,
            [
                Family::TagCircle49h12,
                Family::TagCustom48h12,
                Family::TagStandard52h13
            ]
        );
    }
}
