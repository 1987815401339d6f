/* render: spheres to an image, off-screen, with OpenGL 4.5 core profile.
 *
 * A scene is a list of spheres (centre m, radius m, colour) seen by an
 * orthographic camera (an orthonormal right/up/back frame, a look-at centre
 * and the half width of the view in m; the half height follows from the
 * image's aspect ratio), so one pixel is the same length everywhere in the
 * panel and a scale bar is exact.
 *
 * Two drawing methods (render_methods, chosen by name):
 *  - "impostor": one quad per sphere, expanded in the vertex shader from the
 *    instance's centre and radius; the fragment shader intersects the view
 *    ray with the sphere, discards the corners, writes the true depth
 *    (gl_FragDepth) and lights the true normal (Lambert + Blinn-Phong);
 *  - "mesh": an instanced UV sphere of mesh_segments longitudes, lit per
 *    fragment with the same model (the reference the impostor is checked and
 *    timed against).
 * Drawing goes to a multisampled framebuffer object (samples per pixel a
 * config key, 4 by default), resolved with glBlitFramebuffer and read back
 * with glReadPixels.  With sample shading on, the impostor's fragment shader
 * runs per sample so its silhouettes are antialiased like real geometry.
 *
 * Positions are converted to view space on the CPU in micrometres
 * (RENDER_VIEW_UNIT) so the single-precision GPU coordinates stay of order
 * 1 ... 1000.
 */
#ifndef DUSTRIM_RENDER_H
#define DUSTRIM_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "conf.h"
#include "err.h"
#include "glctx.h"
#include "image.h"

/* View-space length unit: 1 um (grains are 0.5-10 um, the chondrule 500 um). */
#define RENDER_VIEW_UNIT 1e-6

typedef struct {
    /* long and int as the conf parser writes them (CONF_INT, CONF_BOOL) */
    long width, height;       /* pixels */
    long samples;             /* multisample count per pixel (1 = off) */
    int sample_shading;       /* 1: impostor shaded per sample (antialiased silhouettes) */
    long mesh_segments;       /* longitudes of the "mesh" sphere (latitudes = half) */
    char method[CONF_STR_MAX];  /* "impostor" or "mesh" (a conf string field) */
    char backend[CONF_STR_MAX]; /* glctx back end, "osmesa" */
    double light[3];          /* direction towards the light in view space (right, up, back), 1 */
    double ambient;           /* 1, ambient fraction of the base colour */
    double diffuse;           /* 1, Lambert fraction */
    double specular;          /* 1, Blinn-Phong highlight strength */
    double shininess;         /* 1, Blinn-Phong exponent */
} render_opts;

typedef struct {
    double centre[3];         /* m, world point at the image centre (depth irrelevant) */
    double right[3], up[3], back[3]; /* 1, orthonormal; back points towards the viewer */
    double half_width;        /* m, half the horizontal extent of the view */
} render_camera;

typedef struct {
    size_t n;                 /* spheres */
    const double *pos;        /* m, n x 3 */
    const double *radius;     /* m, n */
    const uint8_t *rgba;      /* n x 4; spheres with alpha 0 are not drawn */
    uint8_t background[4];    /* clear colour */
} render_scene;

typedef struct render render_t;

typedef struct {
    const char *name;         /* render.method */
    const char *doc;
    int (*setup)(render_t *r, err_t *e);
    void (*draw)(render_t *r, size_t n);
} render_method;

extern const render_method render_methods[];
extern const size_t render_nmethods;
const render_method *render_find_method(const char *name);

/* Create the context, compile the shaders and the framebuffers. */
int render_open(render_t **r, const render_opts *o, err_t *e);
void render_close(render_t *r);

/* Draw the scene into im (allocated by the caller at the opts' size). */
int render_draw(render_t *r, const render_camera *cam, const render_scene *s, image_t *im,
                err_t *e);

/* Metres per pixel of a camera at these options (width = 2 half_width). */
double render_pixel_size(const render_opts *o, const render_camera *cam);

/* "GL_RENDERER / GL_VERSION" of the open context, for logs. */
const char *render_gl_info(const render_t *r);

/* Standard cameras: side view (looking along +y: x right, z up) and top view
 * (looking down -z: x right, y up), centred on centre. */
void render_camera_side(render_camera *c, const double centre[3], double half_width);
void render_camera_top(render_camera *c, const double centre[3], double half_width);

#endif
