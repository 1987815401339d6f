/* image: an 8-bit RGBA image in memory, PNG writing and reading (libpng),
 * and colour parsing.  Rows are stored top to bottom (row 0 is the top of
 * the picture, as in PNG); the renderer flips OpenGL's bottom-up read-back.
 * PNG files are written as 8-bit RGB (the panels are opaque) to
 * "<path>.tmp" and renamed on success, with no time chunk, so the same
 * pixels give the same bytes. */
#ifndef DUSTRIM_IMAGE_H
#define DUSTRIM_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"

typedef struct {
    int width, height;  /* pixels */
    uint8_t *rgba;      /* width*height*4 bytes, row 0 at the top */
} image_t;

int image_alloc(image_t *im, int width, int height, err_t *e);
void image_free(image_t *im);

/* Pointer to pixel (x, y), x to the right, y down from the top. */
static inline uint8_t *image_px(const image_t *im, int x, int y)
{
    return im->rgba + 4 * ((size_t)y * (size_t)im->width + (size_t)x);
}

/* Fill with one colour (rgba[4]). */
void image_fill(image_t *im, const uint8_t rgba[4]);

/* Write an opaque RGB PNG (alpha dropped). */
int image_write_png(const image_t *im, const char *path, err_t *e);

/* Read a PNG of any bit depth / colour type into 8-bit RGBA. */
int image_read_png(image_t *im, const char *path, err_t *e);

/* Parse "#rrggbb" into rgba (alpha 255); ERR_INPUT naming key otherwise. */
int image_parse_colour(const char *text, const char *key, uint8_t rgba[4], err_t *e);

#endif
