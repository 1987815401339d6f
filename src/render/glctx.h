/* glctx: an off-screen OpenGL context behind a small back-end table.
 *
 * dustrim renders without a display.  Today the one back end is OSMesa
 * (Mesa's software rasteriser llvmpipe, core profile 4.5); an EGL surfaceless
 * back end (EGL_MESA_platform_surfaceless, for GPU drivers) can be added as
 * one more row of glctx_backends without touching the renderer: the renderer
 * only asks for a current core-profile context and loads every GL entry point
 * through glctx_proc.  Rendering goes to framebuffer objects, so no back end
 * needs a default framebuffer of the image's size.
 */
#ifndef DUSTRIM_GLCTX_H
#define DUSTRIM_GLCTX_H

#include <stddef.h>

#include "err.h"

typedef void (*glctx_fn)(void);

typedef struct glctx glctx_t;

typedef struct {
    const char *name;   /* chosen by name in render.conf (render.backend) */
    const char *doc;    /* one sentence for docs/render.md */
    /* Create a current context of at least GL major.minor core profile. */
    int (*create)(glctx_t *c, int major, int minor, err_t *e);
    void (*destroy)(glctx_t *c);
    /* Address of a GL entry point, NULL if unknown. */
    glctx_fn (*proc)(const glctx_t *c, const char *name);
} glctx_backend;

struct glctx {
    const glctx_backend *backend;  /* the row in use */
    void *handle;                  /* back end's context object */
    unsigned char pixel[4];        /* 1 x 1 RGBA default buffer some back ends need bound */
};

extern const glctx_backend glctx_backends[];
extern const size_t glctx_nbackends;

/* "osmesa|..." for the conf schema's choices (static text). */
const char *glctx_choices(void);

/* Look a back end up by name; NULL if unknown. */
const glctx_backend *glctx_find(const char *name);

/* Create a current context with the named back end (ERR_INPUT for an unknown
 * name, ERR_RUNTIME when the driver refuses). */
int glctx_create(glctx_t *c, const char *backend, int major, int minor, err_t *e);
void glctx_destroy(glctx_t *c);
glctx_fn glctx_proc(const glctx_t *c, const char *name);

#endif
