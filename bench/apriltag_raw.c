/* Baseline for bench/apriltag_compare.py: libapriltag 3.3 called directly from C.
 *
 * usage: apriltag_raw IMAGE.pgm DECIMATE REPEATS
 * Prints the best (minimum) milliseconds per detection over REPEATS runs (after one warm-up run), then
 * one line per detected tag: id and the four corners (u v) in libapriltag's order.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag36h11.h>

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s IMAGE.pgm DECIMATE REPEATS\n", argv[0]);
        return 2;
    }
    image_u8_t *im = image_u8_create_from_pnm(argv[1]);
    if (!im) {
        fprintf(stderr, "%s: cannot read PNM image\n", argv[1]);
        return 2;
    }
    int repeats = atoi(argv[3]);
    if (repeats < 1) repeats = 1;
    apriltag_family_t *tf = tag36h11_create();
    apriltag_detector_t *td = apriltag_detector_create();
    apriltag_detector_add_family(td, tf);
    td->quad_decimate = (float)atof(argv[2]);
    td->quad_sigma = 0.0f;
    td->nthreads = 1;
    td->refine_edges = 1;
    td->decode_sharpening = 0.25;

    apriltag_detections_destroy(apriltag_detector_detect(td, im));
    double *ms = malloc(sizeof(double) * repeats);
    zarray_t *dets = NULL;
    for (int r = 0; r < repeats; r++) {
        if (dets) apriltag_detections_destroy(dets);
        double t0 = now_ms();
        dets = apriltag_detector_detect(td, im);
        ms[r] = now_ms() - t0;
    }
    qsort(ms, repeats, sizeof(double), cmp_double);
    printf("%.6f\n", ms[0]);
    for (int i = 0; i < zarray_size(dets); i++) {
        apriltag_detection_t *det;
        zarray_get(dets, i, &det);
        printf("%d", det->id);
        for (int k = 0; k < 4; k++) printf(" %.9f %.9f", det->p[k][0], det->p[k][1]);
        printf("\n");
    }
    apriltag_detections_destroy(dets);
    free(ms);
    apriltag_detector_destroy(td);
    tag36h11_destroy(tf);
    image_u8_destroy(im);
    return 0;
}
