#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image.h"
#include "ofile.h"

int image_alloc(image_t *im, int width, int height, err_t *e)
{
    im->width = im->height = 0;
    im->rgba = NULL;
    if (width <= 0 || height <= 0)
        return err_set(e, ERR_INPUT, "image: bad size %d x %d", width, height);
    im->rgba = err_malloc(e, (size_t)width * (size_t)height, 4, "image pixels");
    if (!im->rgba) return ERR_RUNTIME;
    im->width = width;
    im->height = height;
    return ERR_OK;
}

void image_free(image_t *im)
{
    free(im->rgba);
    im->rgba = NULL;
    im->width = im->height = 0;
}

void image_fill(image_t *im, const uint8_t rgba[4])
{
    size_t n = (size_t)im->width * (size_t)im->height;
    for (size_t i = 0; i < n; i++) memcpy(im->rgba + 4 * i, rgba, 4);
}

/* libpng reports errors through longjmp; these callbacks keep its message. */
static void png_err_cb(png_structp p, png_const_charp msg)
{
    err_t *e = png_get_error_ptr(p);
    err_set(e, ERR_RUNTIME, "libpng: %s", msg);
    png_longjmp(p, 1);
}

static void png_warn_cb(png_structp p, png_const_charp msg)
{
    (void)p;
    (void)msg;
}

/* The parts of a write that must survive longjmp live in this struct, so no
 * local is modified between setjmp and longjmp. */
typedef struct {
    FILE *fp;
    png_structp png;
    png_infop info;
    uint8_t *row;
} png_job;

static int write_rows(png_job *j, const image_t *im, err_t *e)
{
    if (setjmp(png_jmpbuf(j->png))) return ERR_RUNTIME;
    png_init_io(j->png, j->fp);
    png_set_IHDR(j->png, j->info, (png_uint_32)im->width, (png_uint_32)im->height, 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(j->png, j->info);
    for (int y = 0; y < im->height; y++) {
        for (int x = 0; x < im->width; x++) memcpy(j->row + 3 * x, image_px(im, x, y), 3);
        png_write_row(j->png, j->row);
    }
    png_write_end(j->png, NULL);
    (void)e;
    return ERR_OK;
}

int image_write_png(const image_t *im, const char *path, err_t *e)
{
    png_job j = {0};
    j.row = err_malloc(e, (size_t)im->width, 3, "PNG row");
    if (!j.row) return ERR_RUNTIME;
    ofile_t out; /* a locked unique temporary, renamed onto path (src/core/ofile.h) */
    if (ofile_open(&out, path, e) != ERR_OK) {
        free(j.row);
        return e->code;
    }
    j.fp = out.fp;
    int st = ERR_RUNTIME;
    j.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, e, png_err_cb, png_warn_cb);
    if (j.png) j.info = png_create_info_struct(j.png);
    if (!j.png || !j.info) err_set(e, ERR_RUNTIME, "libpng: cannot allocate a writer");
    else if ((st = write_rows(&j, im, e)) != ERR_OK) err_prefix(e, "%s: ", path);
    int en = errno; /* a failed fwrite in libpng's writer ("Write Error") set it */
    png_destroy_write_struct(&j.png, &j.info);
    free(j.row);
    if (st != ERR_OK && ferror(out.fp)) { /* a full disk: say so (exit 2), not "Write Error" */
        err_clear(e);
        return ofile_write_error(&out, en, e);
    }
    if (st != ERR_OK) {
        ofile_abort(&out);
        return st;
    }
    return ofile_commit(&out, e);
}

typedef struct {
    FILE *fp;
    png_structp png;
    png_infop info;
    png_bytep *rows;
} png_rjob;

static int read_rows(png_rjob *j, image_t *im, err_t *e)
{
    if (setjmp(png_jmpbuf(j->png))) return ERR_RUNTIME;
    png_init_io(j->png, j->fp);
    png_read_info(j->png, j->info);
    png_uint_32 w = png_get_image_width(j->png, j->info);
    png_uint_32 h = png_get_image_height(j->png, j->info);
    int ct = png_get_color_type(j->png, j->info);
    int bd = png_get_bit_depth(j->png, j->info);
    if (bd == 16) png_set_strip_16(j->png);
    if (ct == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(j->png);
    if (ct == PNG_COLOR_TYPE_GRAY && bd < 8) png_set_expand_gray_1_2_4_to_8(j->png);
    if (png_get_valid(j->png, j->info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(j->png);
    if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(j->png);
    if (!(ct & PNG_COLOR_MASK_ALPHA) && !png_get_valid(j->png, j->info, PNG_INFO_tRNS))
        png_set_filler(j->png, 0xff, PNG_FILLER_AFTER);
    png_read_update_info(j->png, j->info);
    if (image_alloc(im, (int)w, (int)h, e) != ERR_OK) return ERR_RUNTIME;
    j->rows = malloc(sizeof *j->rows * h);
    if (!j->rows) return err_set(e, ERR_RUNTIME, "out of memory (PNG rows)");
    for (png_uint_32 y = 0; y < h; y++) j->rows[y] = image_px(im, 0, (int)y);
    png_read_image(j->png, j->rows);
    png_read_end(j->png, NULL);
    return ERR_OK;
}

int image_read_png(image_t *im, const char *path, err_t *e)
{
    im->rgba = NULL;
    png_rjob j = {0};
    j.fp = fopen(path, "rb");
    if (!j.fp) return err_set(e, ERR_INPUT, "%s: cannot open (%s)", path, strerror(errno));
    uint8_t sig[8];
    if (fread(sig, 1, 8, j.fp) != 8 || png_sig_cmp(sig, 0, 8)) {
        fclose(j.fp);
        return err_set(e, ERR_INPUT, "%s: not a PNG file", path);
    }
    int st = ERR_RUNTIME;
    j.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, e, png_err_cb, png_warn_cb);
    if (j.png) j.info = png_create_info_struct(j.png);
    if (!j.png || !j.info) err_set(e, ERR_RUNTIME, "libpng: cannot allocate a reader");
    else {
        png_set_sig_bytes(j.png, 8);
        if ((st = read_rows(&j, im, e)) != ERR_OK) err_prefix(e, "%s: ", path);
    }
    png_destroy_read_struct(&j.png, &j.info, NULL);
    free(j.rows);
    fclose(j.fp);
    if (st != ERR_OK) image_free(im);
    return st;
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

int image_parse_colour(const char *text, const char *key, uint8_t rgba[4], err_t *e)
{
    if (strlen(text) != 7 || text[0] != '#')
        return err_set(e, ERR_INPUT, "%s: '%s' is not a #rrggbb colour", key, text);
    for (int k = 0; k < 3; k++) {
        int hi = hexval(text[1 + 2 * k]), lo = hexval(text[2 + 2 * k]);
        if (hi < 0 || lo < 0)
            return err_set(e, ERR_INPUT, "%s: '%s' is not a #rrggbb colour", key, text);
        rgba[k] = (uint8_t)(16 * hi + lo);
    }
    rgba[3] = 255;
    return ERR_OK;
}
