/* 8-bit sRGB codes of linear float32 values (fdd_engine/render/image.py, srgb8): the C loop over the
 * bucket table that image.py builds, so the codes are its table's, and the table's definition
 * (thresholds found by bisection of the float64 formula) is written once, in Python. Included by
 * kernel.c (one translation unit, one extension). */
#include <stdint.h>
#include <string.h>

/* The bucket of a value is its bit pattern >> SRGB_SHIFT (image._SHIFT); a table has a bucket for
 * every pattern up to that of 1.0. */
enum { SRGB_SHIFT = 16 };
static const int32_t SRGB_ONE_BITS = 0x3F800000, SRGB_INF_BITS = 0x7F800000;

/* dst[i] = the code of src[i]: its bit pattern clamped to [0, bits of 1.0] gives a bucket, whose
 * start's code base[] is the code up to one threshold, and one comparison with thresholds[code]
 * (256 entries, the last NaN so that 255 stays 255) the rest. A NaN with the sign bit clear gives 0
 * (with it set the clamp already gave bucket 0, where no threshold is met). */
static void srgb8_codes(const float *src, int64_t n, const uint8_t *base, const float *thresholds, uint8_t *dst) {
    for (int64_t i = 0; i < n; i++) {
        float a = src[i];
        int32_t bits;
        memcpy(&bits, &a, sizeof bits);
        if (bits > SRGB_INF_BITS) {
            dst[i] = 0;
            continue;
        }
        int32_t c = bits < 0 ? 0 : (bits > SRGB_ONE_BITS ? SRGB_ONE_BITS : bits);
        uint8_t code = base[c >> SRGB_SHIFT];
        dst[i] = (uint8_t)(code + (a >= thresholds[code]));
    }
}
