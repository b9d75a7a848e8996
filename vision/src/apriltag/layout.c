/* The C side of the FFI layout check (see ffi.rs): the size of every struct and the offset of
 * every field that vision/src/apriltag/ffi.rs declares, as the installed headers define them.
 * Each entry is named "Type.field" or "sizeof Type", spelled exactly as in ffi.rs. */
#include <stddef.h>

#include <apriltag/apriltag.h>

struct vigil_layout_entry {
    const char *name;
    size_t value;
};

#define SIZE(T) { "sizeof " #T, sizeof(T) }
#define OFFSET(T, F) { #T "." #F, offsetof(T, F) }

static const struct vigil_layout_entry ENTRIES[] = {
    SIZE(image_u8_t),
    OFFSET(image_u8_t, width),
    OFFSET(image_u8_t, height),
    OFFSET(image_u8_t, stride),
    OFFSET(image_u8_t, buf),

    SIZE(zarray_t),
    OFFSET(zarray_t, el_sz),
    OFFSET(zarray_t, size),
    OFFSET(zarray_t, alloc),
    OFFSET(zarray_t, data),

    SIZE(matd_t),
    OFFSET(matd_t, nrows),
    OFFSET(matd_t, ncols),
    OFFSET(matd_t, data),

    SIZE(apriltag_family_t),
    OFFSET(apriltag_family_t, ncodes),
    OFFSET(apriltag_family_t, codes),
    OFFSET(apriltag_family_t, width_at_border),
    OFFSET(apriltag_family_t, total_width),
    OFFSET(apriltag_family_t, reversed_border),
    OFFSET(apriltag_family_t, nbits),
    OFFSET(apriltag_family_t, bit_x),
    OFFSET(apriltag_family_t, bit_y),
    OFFSET(apriltag_family_t, h),
    OFFSET(apriltag_family_t, name),
    OFFSET(apriltag_family_t, impl),

    SIZE(apriltag_detection_t),
    OFFSET(apriltag_detection_t, family),
    OFFSET(apriltag_detection_t, id),
    OFFSET(apriltag_detection_t, hamming),
    OFFSET(apriltag_detection_t, decision_margin),
    OFFSET(apriltag_detection_t, H),
    OFFSET(apriltag_detection_t, c),
    OFFSET(apriltag_detection_t, p),

    /* apriltag_detector_t is only ever allocated by C: Rust declares its leading fields. */
    OFFSET(apriltag_detector_t, nthreads),
    OFFSET(apriltag_detector_t, quad_decimate),
    OFFSET(apriltag_detector_t, quad_sigma),
    OFFSET(apriltag_detector_t, refine_edges),
    OFFSET(apriltag_detector_t, decode_sharpening),
    OFFSET(apriltag_detector_t, debug),
};

const struct vigil_layout_entry *vigil_apriltag_layout(size_t *count)
{
    *count = sizeof ENTRIES / sizeof ENTRIES[0];
    return ENTRIES;
}
