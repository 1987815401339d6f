/* dustrim-render: pictures of one collision (paper, Figs. 1 and 2).
 *
 *   dustrim-render [--config render.conf] [--set k=v]... -o DIR COLLISION.h5
 *       the figure panels: DIR/panel-a..f.png (side views a-c and top views
 *       d-f of the snapshot frames, projectile purple), DIR/fate-a.png and
 *       DIR/fate-b.png (the fate frame coloured lost / displaced /
 *       undisturbed, and the same without the displaced grains), and
 *       DIR/panels.gp (pixel size and scale-bar length for the gnuplot
 *       compositions figures/snapshots.gp and figures/fates.gp), written last.
 *   dustrim-render --sequence ... -o DIR COLLISION.h5
 *       one PNG per stored frame whose name starts with frames.sequence_prefix,
 *       in time order: DIR/frame-0000.png ..., then DIR/frames.txt.
 *   dustrim-render --select OUTCOMES.h5 [--config render.conf]
 *       print the campaign index of the collision render.conf selects
 *       (select.by = index or ke), for the collide stage to keep its frames.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "conf.h"
#include "campaign.h"
#include "outcome.h"
#include "glctx.h"
#include "h5io.h"
#include "image.h"
#include "progress.h"
#include "record.h"
#include "render.h"
#include "snap.h"

#define PROG "dustrim-render"
#define NSNAP 3          /* Fig. 1: three moments, side and top */
#define LIST_MAX 8       /* frames named in frames.snapshots */
/* Scale bar: the largest 1-2-5 length not above this fraction of the width. */
#define SCALEBAR_FRACTION 0.3

typedef struct {
    render_opts r;               /* render.* and light.* land here */
    double half_width;           /* m */
    double side_bottom;          /* m */
    double slab;                 /* m, 0 = all grains (snapshots and animation) */
    double fate_slab;            /* m, the same for the fate panels */
    char c_bg[CONF_STR_MAX], c_pile[CONF_STR_MAX], c_proj[CONF_STR_MAX], c_chond[CONF_STR_MAX];
    char c_lost[CONF_STR_MAX], c_disp[CONF_STR_MAX], c_undist[CONF_STR_MAX];
    char fate_projectile[CONF_STR_MAX];
    char fate_view[CONF_STR_MAX];
    char snapshots[CONF_STR_MAX];
    char fate_frame[CONF_STR_MAX];
    char sequence_prefix[CONF_STR_MAX];
    long sequence_stride;        /* 1 */
    long sequence_count;         /* 1, frames the collide replay keeps (dustrim-collide --frames N) */
    long time_bar;               /* px, height of the animation's time bar; 0: none */
    char select_by[CONF_STR_MAX];
    long select_index;           /* 1 */
    double select_ke;            /* J */
} rc;

#define R(field) offsetof(rc, r) + offsetof(render_opts, field)
#define F(field) offsetof(rc, field)
static const conf_key rc_keys[] = {
    {"render", "backend", CONF_STR, "", "osmesa", 0, 0, "osmesa", R(backend),
     "off-screen GL back end (src/render/glctx.c table)"},
    {"render", "method", CONF_STR, "", "impostor", 0, 0, "impostor|mesh", R(method),
     "sphere drawing: ray-cast impostor quads, or instanced triangle meshes"},
    {"render", "width", CONF_INT, "px", "800", 16, 8192, NULL, R(width), "panel width"},
    {"render", "height", CONF_INT, "px", "800", 16, 8192, NULL, R(height), "panel height"},
    {"render", "samples", CONF_INT, "1", "4", 1, 64, NULL, R(samples),
     "multisample count per pixel (the driver's maximum is checked at start)"},
    {"render", "sample_shading", CONF_BOOL, "", "true", 0, 1, NULL, R(sample_shading),
     "shade impostors per sample so their silhouettes are antialiased"},
    {"render", "mesh_segments", CONF_INT, "1", "24", 4, 256, NULL, R(mesh_segments),
     "longitudes of the mesh sphere (method mesh)"},
    {"light", "dir_x", CONF_REAL, "1", "-0.4", -10, 10, NULL, R(light[0]), "light direction, screen right"},
    {"light", "dir_y", CONF_REAL, "1", "0.6", -10, 10, NULL, R(light[1]), "light direction, screen up"},
    {"light", "dir_z", CONF_REAL, "1", "1", 0.01, 10, NULL, R(light[2]), "light direction, towards viewer"},
    {"light", "ambient", CONF_REAL, "1", "0.3", 0, 1, NULL, R(ambient), "ambient share of the colour"},
    {"light", "diffuse", CONF_REAL, "1", "0.75", 0, 1, NULL, R(diffuse), "Lambert share of the colour"},
    {"light", "specular", CONF_REAL, "1", "0.25", 0, 1, NULL, R(specular), "Blinn-Phong highlight"},
    {"light", "shininess", CONF_REAL, "1", "40", 1, 1000, NULL, R(shininess), "Blinn-Phong exponent"},
    {"view", "half_width", CONF_REAL, "m", "70e-6", 1e-7, 1e-2, NULL, F(half_width),
     "half the horizontal extent of every panel (pile radius 50 um plus margin)"},
    {"view", "side_bottom", CONF_REAL, "m", "-15e-6", -1e-2, 1e-2, NULL, F(side_bottom),
     "height of the side views' lower edge above the surface point under the pile axis"},
    {"view", "slab", CONF_REAL, "m", "0", 0, 1, NULL, F(slab),
     "side views show only grains with |y| < slab/2 (a cut through the pile); 0 shows all"},
    {"colours", "background", CONF_STR, "", "#ffffff", 0, 0, NULL, F(c_bg), "background"},
    {"colours", "pile", CONF_STR, "", "#c9b48f", 0, 0, NULL, F(c_pile), "rim grains in snapshots"},
    {"colours", "projectile", CONF_STR, "", "#8e44ad", 0, 0, NULL, F(c_proj),
     "projectile monomers (paper: purple; style.gp line type 5)"},
    {"colours", "chondrule", CONF_STR, "", "#7d8590", 0, 0, NULL, F(c_chond), "chondrule surface"},
    {"colours", "lost", CONF_STR, "", "#c0392b", 0, 0, NULL, F(c_lost), "lost grains (paper: red)"},
    {"colours", "displaced", CONF_STR, "", "#f1c40f", 0, 0, NULL, F(c_disp),
     "displaced grains (paper: yellow)"},
    {"colours", "undisturbed", CONF_STR, "", "#2e8b57", 0, 0, NULL, F(c_undist),
     "undisturbed grains (paper: green)"},
    {"fate", "projectile", CONF_STR, "", "purple", 0, 0, "purple|fate|hide", F(fate_projectile),
     "projectile monomers in the fate panels: purple, coloured by their fate, or hidden"},
    {"fate", "slab", CONF_REAL, "m", "0", 0, 1, NULL, F(fate_slab),
     "fate panels in side view show only grains with |y| < slab/2 (a cut that shows the "
     "displaced grains inside the pile); 0 shows all"},
    {"fate", "view", CONF_STR, "", "side", 0, 0, "side|top", F(fate_view), "camera of the fate panels"},
    {"frames", "snapshots", CONF_STR, "", "first_contact,mid,end", 0, 0, NULL, F(snapshots),
     "the three frames of Fig. 1, comma-separated, in panel order"},
    {"frames", "fate_frame", CONF_STR, "", "end", 0, 0, NULL, F(fate_frame),
     "frame whose grains are classified against the initial state for Fig. 2"},
    {"frames", "sequence_prefix", CONF_STR, "", "seq_", 0, 0, NULL, F(sequence_prefix),
     "animation: frames whose names start with this (seq_: the evenly spaced frames of "
     "dustrim-collide --frames N; * = every stored frame, in time order)"},
    {"frames", "sequence_count", CONF_INT, "1", "24", 0, 1000, NULL, F(sequence_count),
     "animation: frames the render stage's replay keeps, evenly over run.t_end "
     "(dustrim-collide --frames N; read by pipeline/6-render.mk)"},
    {"frames", "time_bar", CONF_INT, "px", "4", 0, 64, NULL, F(time_bar),
     "animation: height of the bar along the lower edge whose length is the frame's time over "
     "the last frame's (so frames of a scene at rest still tell the time); 0: none"},
    {"frames", "sequence_stride", CONF_INT, "1", "1", 1, 10000, NULL, F(sequence_stride),
     "animation: render every n-th of those frames"},
    {"select", "by", CONF_STR, "", "ke", 0, 0, "index|ke", F(select_by),
     "which campaign collision to render: by campaign index, or the one closest in log KE"},
    {"select", "index", CONF_INT, "1", "0", 0, 1e15, NULL, F(select_index), "collision index (by = index)"},
    {"select", "ke", CONF_REAL, "J", "1.53e-8", 1e-30, 1, NULL, F(select_ke),
     "target kinetic energy (by = ke; paper Fig. 1: 1.53e-8 J)"},
};
static const conf_schema rc_schema = {"render",
                                      "dustrim-render: snapshot panels, fate panels and animation "
                                      "frames of one collision",
                                      rc_keys, sizeof rc_keys / sizeof rc_keys[0]};

typedef struct {
    uint8_t bg[4], pile[4], proj[4], chond[4], fate[OUTCOME_LOOSE + 1][4]; /* by outcome class */
} palette;

typedef struct {
    const char *conf_path;       /* for messages */
    rc c;
    palette pal;
    outcome_params op;           /* the outcome analysis's thresholds (--campaign) */
    char snap_names[NSNAP][SNAP_NAME_MAX];
} job;

/* Where a value checked after loading came from, for messages. */
static const char *where(const job *j) { return j->conf_path ? j->conf_path : "(defaults or --set)"; }

/* Colours and the frame list, checked before anything is drawn. */
static int setup(job *j, err_t *e)
{
    rc *c = &j->c;
    struct { const char *txt, *key; uint8_t *dst; } cols[] = {
        {c->c_bg, "colours.background", j->pal.bg}, {c->c_pile, "colours.pile", j->pal.pile},
        {c->c_proj, "colours.projectile", j->pal.proj}, {c->c_chond, "colours.chondrule", j->pal.chond},
        {c->c_lost, "colours.lost", j->pal.fate[OUTCOME_LOST]},
        {c->c_lost, "colours.lost", j->pal.fate[OUTCOME_LOOSE]}, /* unlinked before: as lost */
        {c->c_disp, "colours.displaced", j->pal.fate[OUTCOME_DISPLACED]},
        {c->c_undist, "colours.undisturbed", j->pal.fate[OUTCOME_UNDISTURBED]}};
    for (size_t k = 0; k < sizeof cols / sizeof cols[0]; k++)
        if (image_parse_colour(cols[k].txt, cols[k].key, cols[k].dst, e))
            return err_prefix(e, "%s: ", where(j));
    char buf[CONF_STR_MAX];
    snprintf(buf, sizeof buf, "%s", c->snapshots);
    int n = 0;
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        while (*tok == ' ') tok++;
        size_t len = strlen(tok);
        while (len && tok[len - 1] == ' ') tok[--len] = '\0';
        if (n >= NSNAP || len == 0 || len >= SNAP_NAME_MAX)
            return err_set(e, ERR_INPUT, "%s: frames.snapshots: '%s' must name exactly %d frames",
                           where(j), c->snapshots, NSNAP);
        strcpy(j->snap_names[n++], tok);
    }
    if (n != NSNAP)
        return err_set(e, ERR_INPUT, "%s: frames.snapshots: '%s' must name exactly %d frames",
                       where(j), c->snapshots, NSNAP);
    return ERR_OK;
}

static int frame_index(const job *j, const snap_t *s, const char *key, const char *name, size_t *k,
                       err_t *e)
{
    long i = snap_find(s, name);
    if (i < 0) {
        char names[1024];
        snap_names(s, names, sizeof names);
        if (strlen(names) > 200) strcpy(names + 196, "...");
        return err_set(e, ERR_INPUT, "%s: %s: no frame '%s' in %s (it has: %s)", where(j), key,
                       name, s->f.path, names);
    }
    *k = (size_t)i;
    return ERR_OK;
}

/* Spheres of one picture: grains (with colours) plus the chondrule last. */
typedef struct {
    double *pos, *rad;
    uint8_t *rgba;
    size_t n;
} sphere_buf;

static int spheres_alloc(sphere_buf *b, size_t n, err_t *e)
{
    b->n = n + 1;
    b->pos = err_malloc(e, b->n, 3 * sizeof *b->pos, "sphere positions");
    b->rad = err_malloc(e, b->n, sizeof *b->rad, "sphere radii");
    b->rgba = err_malloc(e, b->n, 4, "sphere colours");
    return (b->pos && b->rad && b->rgba) ? ERR_OK : ERR_RUNTIME;
}

static void spheres_free(sphere_buf *b)
{
    free(b->pos);
    free(b->rad);
    free(b->rgba);
}

/* Fill from a frame; colour per grain from origin and (optionally) fate.
 * fate_mode: 0 origin colours; 1 fate colours; 2 fate colours, displaced hidden. */
static void fill(const job *j, const snap_t *s, const double *pos, const uint8_t *fate,
                 int fate_mode, int side, sphere_buf *b)
{
    const palette *p = &j->pal;
    for (size_t i = 0; i < s->n; i++) {
        memcpy(b->pos + 3 * i, pos + 3 * i, 3 * sizeof *pos);
        b->rad[i] = s->radius[i];
        const uint8_t *col = s->origin[i] ? p->proj : p->pile;
        int show = 1;
        if (fate_mode) {
            int proj = s->origin[i] != 0;
            if (!proj || !strcmp(j->c.fate_projectile, "fate")) col = p->fate[fate[i]];
            if (proj && !strcmp(j->c.fate_projectile, "hide")) show = 0;
            if (fate_mode == 2 && fate[i] == OUTCOME_DISPLACED && (!proj || col != p->proj)) show = 0;
        }
        double slab = fate_mode ? j->c.fate_slab : j->c.slab;
        if (side && slab > 0 && fabs(pos[3 * i + 1]) > 0.5 * slab) show = 0;
        memcpy(b->rgba + 4 * i, col, 4);
        if (!show) b->rgba[4 * i + 3] = 0;
    }
    size_t c = s->n;
    b->pos[3 * c] = b->pos[3 * c + 1] = 0;
    b->pos[3 * c + 2] = -s->chondrule_radius;
    b->rad[c] = s->chondrule_radius;
    memcpy(b->rgba + 4 * c, p->chond, 4);
}

static void camera(const job *j, int side, render_camera *cam)
{
    double hh = j->c.half_width * j->c.r.height / j->c.r.width;
    double cs[3] = {0, 0, j->c.side_bottom + hh}, ct[3] = {0, 0, 0};
    if (side) render_camera_side(cam, cs, j->c.half_width);
    else render_camera_top(cam, ct, j->c.half_width);
}

/* Draw and write one panel; *draw_s accumulates the drawing time (s,
 * render_draw only: upload, rasterise, resolve, read back). */
static int draw_png(render_t *r, const job *j, const sphere_buf *b, int side, image_t *im,
                    const char *dir, const char *name, double *draw_s, err_t *e)
{
    render_camera cam;
    camera(j, side, &cam);
    render_scene sc = {b->n, b->pos, b->rad, b->rgba, {0}};
    memcpy(sc.background, j->pal.bg, 4);
    double t0 = progress_now();
    ERR_TRY(render_draw(r, &cam, &sc, im, e));
    *draw_s += progress_now() - t0;
    char path[H5IO_PATH_MAX];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return image_write_png(im, path, e);
}

/* An animation frame: the side view, and along its lower edge a bar of
 * frames.time_bar px whose length is frac (the frame's time over the last
 * frame's) of the width, in the projectile colour. */
static int draw_seq_png(render_t *r, const job *j, const sphere_buf *b, image_t *im,
                        const char *dir, const char *name, double frac, double *draw_s, err_t *e)
{
    render_camera cam;
    camera(j, 1, &cam);
    render_scene sc = {b->n, b->pos, b->rad, b->rgba, {0}};
    memcpy(sc.background, j->pal.bg, 4);
    double t0 = progress_now();
    ERR_TRY(render_draw(r, &cam, &sc, im, e));
    *draw_s += progress_now() - t0;
    int len = (int)lround(fmin(fmax(frac, 0.0), 1.0) * im->width);
    for (int y = im->height - (int)j->c.time_bar; y < im->height; y++)
        for (int x = 0; y >= 0 && x < len; x++) memcpy(image_px(im, x, y), j->pal.proj, 4);
    char path[H5IO_PATH_MAX];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return image_write_png(im, path, e);
}

static double nice_length(double max)
{
    double p = pow(10, floor(log10(max)));
    const double steps[] = {5, 2, 1};
    for (int k = 0; k < 3; k++)
        if (steps[k] * p <= max) return steps[k] * p;
    return p;
}

/* Text written to a locked unique temporary and renamed (src/core/ofile.h). */
static int write_text(const char *path, const char *text, err_t *e)
{
    ofile_t out;
    ERR_TRY(ofile_open(&out, path, e));
    fputs(text, out.fp); /* checked by ofile_commit */
    return ofile_commit(&out, e);
}

static int panels(job *j, snap_t *s, render_t *r, const char *dir, err_t *e)
{
    size_t ks[NSNAP], kf = 0;
    for (int k = 0; k < NSNAP; k++)
        ERR_TRY(frame_index(j, s, "frames.snapshots", j->snap_names[k], &ks[k], e));
    ERR_TRY(frame_index(j, s, "frames.fate_frame", j->c.fate_frame, &kf, e));
    image_t im = {0};
    sphere_buf b = {0};
    double *pos = NULL, *vel = NULL;
    uint8_t *fate = NULL;
    double draw_s = 0;
    int st;
    ERR_TRY_GOTO(st, image_alloc(&im, (int)j->c.r.width, (int)j->c.r.height, e), done);
    ERR_TRY_GOTO(st, spheres_alloc(&b, s->n, e), done);
    const char letters[] = "abcdef";
    for (int k = 0; k < NSNAP; k++) {
        ERR_TRY_GOTO(st, snap_read(s, ks[k], &pos, &vel, e), done);
        for (int side = 1; side >= 0; side--) {
            char name[32];
            snprintf(name, sizeof name, "panel-%c.png", letters[k + (side ? 0 : NSNAP)]);
            fill(j, s, pos, NULL, 0, side, &b);
            ERR_TRY_GOTO(st, draw_png(r, j, &b, side, &im, dir, name, &draw_s, e), done);
        }
        free(pos);
        free(vel);
        pos = vel = NULL;
    }
    ERR_TRY_GOTO(st, snap_read(s, kf, &pos, &vel, e), done);
    fate = err_malloc(e, s->n, 1, "fates");
    if (!fate) {
        st = ERR_RUNTIME;
        goto done;
    }
    /* the outcome module's classes, the ones the record counts (docs/render.md) */
    ERR_TRY_GOTO(st, outcome_classify_frame(&j->op, s->f.path, s->n, pos, fate, NULL, e), done);
    size_t count[OUTCOME_LOOSE + 1] = {0};
    for (size_t i = 0; i < s->n; i++)
        if (!s->origin[i]) count[fate[i]]++;
    int fside = !strcmp(j->c.fate_view, "side");
    fill(j, s, pos, fate, 1, fside, &b);
    ERR_TRY_GOTO(st, draw_png(r, j, &b, fside, &im, dir, "fate-a.png", &draw_s, e), done);
    fill(j, s, pos, fate, 2, fside, &b);
    ERR_TRY_GOTO(st, draw_png(r, j, &b, fside, &im, dir, "fate-b.png", &draw_s, e), done);
    /* the scale file, last: it stands for the whole set of panels */
    double px = render_pixel_size(&j->c.r, &(render_camera){.half_width = j->c.half_width});
    double bar = nice_length(SCALEBAR_FRACTION * 2 * j->c.half_width);
    char text[2048];
    snprintf(text, sizeof text,
             "# written by " PROG " from %s; loaded by figures/snapshots.gp and fates.gp\n"
             "panel_w = %ld      # px\npanel_h = %ld      # px\n"
             "um_per_px = %.6g  # um per pixel, every panel\n"
             "bar_um = %.6g     # scale bar length, um\n"
             "snap_frames = \"%s %s %s\"\nsnap_times_us = \"%.3g %.3g %.3g\"\n"
             "fate_frame = \"%s\"\nfate_view = \"%s\"\n"
             "n_pile = %zu\nn_undisturbed = %zu\nn_displaced = %zu\nn_lost = %zu\nn_loose = %zu\n"
             "colour_background = \"%s\"\ncolour_projectile = \"%s\"\n"
             "colour_lost = \"%s\"\ncolour_displaced = \"%s\"\ncolour_undisturbed = \"%s\"\n"
             "fate_projectile = \"%s\"\n",
             s->f.path, j->c.r.width, j->c.r.height, px / 1e-6, bar / 1e-6, j->snap_names[0],
             j->snap_names[1], j->snap_names[2], s->frames[ks[0]].time / 1e-6,
             s->frames[ks[1]].time / 1e-6, s->frames[ks[2]].time / 1e-6, j->c.fate_frame,
             j->c.fate_view, s->n_pile, count[OUTCOME_UNDISTURBED], count[OUTCOME_DISPLACED],
             count[OUTCOME_LOST], count[OUTCOME_LOOSE], j->c.c_bg, j->c.c_proj, j->c.c_lost, j->c.c_disp, j->c.c_undist,
             j->c.fate_projectile);
    char path[H5IO_PATH_MAX];
    snprintf(path, sizeof path, "%s/panels.gp", dir);
    ERR_TRY_GOTO(st, write_text(path, text, e), done);
    fprintf(stderr, PROG ": 8 panels of %zu spheres in %s, %.1f ms per panel drawn (%s); pile "
            "grains: %zu undisturbed, %zu displaced, %zu lost\n", s->n + 1, dir, 1e3 * draw_s / 8,
            render_gl_info(r), count[OUTCOME_UNDISTURBED], count[OUTCOME_DISPLACED], count[OUTCOME_LOST]);
done:
    image_free(&im);
    spheres_free(&b);
    free(pos);
    free(vel);
    free(fate);
    return st;
}

static int sequence(job *j, snap_t *s, render_t *r, const char *dir, err_t *e)
{
    const char *prefix = strcmp(j->c.sequence_prefix, "*") ? j->c.sequence_prefix : "";
    size_t plen = strlen(prefix), nsel = 0;
    for (size_t k = 0; k < s->nframes; k++)
        nsel += !strncmp(s->frames[k].name, prefix, plen);
    if (nsel == 0)
        return err_set(e, ERR_INPUT, "%s: frames.sequence_prefix: no frame of %s starts with '%s'",
                       where(j), s->f.path, j->c.sequence_prefix);
    image_t im = {0};
    sphere_buf b = {0};
    double *pos = NULL, *vel = NULL;
    char *list = NULL;
    double draw_s = 0;
    int st;
    ERR_TRY_GOTO(st, image_alloc(&im, (int)j->c.r.width, (int)j->c.r.height, e), done);
    ERR_TRY_GOTO(st, spheres_alloc(&b, s->n, e), done);
    size_t cap = 64 * (nsel + 2), used = 0;
    list = err_malloc(e, cap, 1, "frame list");
    if (!list) {
        st = ERR_RUNTIME;
        goto done;
    }
    used += (size_t)snprintf(list, cap, "# frame file, frame name, time (us)\n");
    size_t sel = 0, out = 0;
    double tlast = 0;
    for (size_t k = 0; k < s->nframes; k++)
        if (!strncmp(s->frames[k].name, prefix, plen)) tlast = s->frames[k].time;
    for (size_t k = 0; k < s->nframes; k++) {
        if (strncmp(s->frames[k].name, prefix, plen)) continue;
        if (sel++ % (size_t)j->c.sequence_stride) continue;
        ERR_TRY_GOTO(st, snap_read(s, k, &pos, &vel, e), done);
        fill(j, s, pos, NULL, 0, 1, &b);
        char name[32];
        snprintf(name, sizeof name, "frame-%04zu.png", out++);
        double frac = tlast > 0 ? s->frames[k].time / tlast : 1.0;
        ERR_TRY_GOTO(st, draw_seq_png(r, j, &b, &im, dir, name, frac, &draw_s, e), done);
        used += (size_t)snprintf(list + used, cap - used, "%s %s %.6g\n", name, s->frames[k].name,
                                 s->frames[k].time / 1e-6);
        free(pos);
        free(vel);
        pos = vel = NULL;
    }
    char path[H5IO_PATH_MAX];
    snprintf(path, sizeof path, "%s/frames.txt", dir);
    ERR_TRY_GOTO(st, write_text(path, list, e), done);
    fprintf(stderr, PROG ": %zu animation frames in %s, %.1f ms per frame drawn\n", out, dir,
            out ? 1e3 * draw_s / (double)out : 0.0);
done:
    image_free(&im);
    spheres_free(&b);
    free(pos);
    free(vel);
    free(list);
    return st;
}

static int select_collision(const job *j, const char *path, err_t *e)
{
    /* the merged table, a shard, or a one-collision file: all hold /collisions */
    const char *schemas[] = {"dustrim-outcomes", "dustrim-shard", SNAP_SCHEMA};
    h5io_file f;
    err_t first = {0};
    int opened = 0;
    size_t which = 0;
    for (size_t k = 0; k < sizeof schemas / sizeof schemas[0] && !opened; k++) {
        err_t tmp = {0};
        opened = h5io_open(&f, path, schemas[k], 1, &tmp) == ERR_OK;
        if (!opened && k == 0) first = tmp;
        if (opened) which = k;
    }
    if (!opened) return err_set(e, first.code, "%s", first.msg);
    record_t *rows = NULL;
    size_t n = 0;
    int st = record_read(&f, &rows, &n, e);
    h5io_close(&f);
    if (st) return st;
    /* the campaign table's values (issue 16): a NaN or negative KE was
     * skipped silently and another collision chosen.  (A one-collision file's
     * record is the collision's own; the synthetic test scene's has no
     * r_sigma, NaN.) */
    if (which < 2 && record_check(path, rows, n, e) != ERR_OK) {
        free(rows);
        return e->code;
    }
    long best = -1;
    double bestd = INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (!strcmp(j->c.select_by, "index")) {
            if (rows[i].index != j->c.select_index) continue;
            if (best >= 0) {
                err_set(e, ERR_INPUT, "%s: /collisions/index rows %ld and %zu both hold collision "
                                      "%ld (select.index)", path, best, i, j->c.select_index);
                free(rows);
                return e->code;
            }
            best = (long)i;
        } else if (rows[i].ke > 0 && rows[i].status == 0) {
            double d = fabs(log(rows[i].ke / j->c.select_ke));
            if (d < bestd) bestd = d, best = (long)i;
        }
    }
    if (best < 0) {
        free(rows);
        if (!strcmp(j->c.select_by, "index"))
            return err_set(e, ERR_INPUT, "%s: select.index: no collision %ld in %s", where(j),
                           j->c.select_index, path);
        return err_set(e, ERR_INPUT, "%s: no successful collision with KE > 0", path);
    }
    printf("%lld\n", (long long)rows[best].index);
    free(rows);
    return ERR_OK;
}

static void usage(FILE *o)
{
    fprintf(o, "usage: " PROG " [--config render.conf] [--set key=value]... -o DIR COLLISION.h5\n"
               "       " PROG " --sequence [--config ...] -o DIR COLLISION.h5\n"
               "       " PROG " --select OUTCOMES.h5 [--config ...]\n"
               "       " PROG " --print-sequence-count [--config ...]\n"
               "       " PROG " --config-doc | --help\n"
               "Renders Fig. 1 panels (DIR/panel-a..f.png), Fig. 2 panels (DIR/fate-a,b.png) and\n"
               "DIR/panels.gp; --sequence renders animation frames DIR/frame-NNNN.png; --select\n"
               "prints the campaign index of the collision render.conf selects;\n"
               "--print-sequence-count prints frames.sequence_count (the replay's --frames N).\n"
               "The fate panels colour the outcome analysis's classes (docs/analysis.md) with\n"
               "the [outcome] thresholds of --campaign campaign.conf (default: the keys'\n"
               "defaults): the classes the campaign's record counts.\n"
               "Exit status: 0 ok, 1 runtime failure, 2 bad input.\n");
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *out = NULL, *input = NULL, *select = NULL, *campaign = NULL;
    int seq = 0, print_count = 0;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROG);
    job j;
    memset(&j, 0, sizeof j);
    int act = CLI_RUN;
    const cli_opt opts[] = {
        CLI_COMMON_ROWS(&act, &j.conf_path, &sets),
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        {"-o", CLI_STR, .target = &out},
        {"--sequence", CLI_FLAG, .target = &seq},
        {"--select", CLI_STR, .target = &select},
        {"--print-sequence-count", CLI_FLAG, .target = &print_count},
        {"--campaign", CLI_STR, .target = &campaign},
        CLI_END,
    };
    cli_pos pos = {&input, 1, 0};
    if (cli_parse(opts, argc, argv, &pos, &e)) return cli_fail(PROG, &e);
    if (act == CLI_HELP) usage(stdout);
    if (act == CLI_DOC) conf_doc_markdown(&rc_schema, stdout);
    if (act != CLI_RUN) return 0;
    if (cli_config(&rc_schema, j.conf_path, &sets, &j.c, &e)) return cli_fail(PROG, &e);
    if (setup(&j, &e)) return cli_fail(PROG, &e);
    if (print_count) { /* for the render stage's replay: dustrim-collide --frames N */
        printf("%ld\n", j.c.sequence_count);
        return 0;
    }
    campaign_params C;
    if (campaign_load(campaign, NULL, &C, &e)) return cli_fail(PROG, &e);
    j.op = C.outcome;
    if (select) {
        if (select_collision(&j, select, &e)) return cli_fail(PROG, &e);
        return 0;
    }
    if (!input || !out) {
        err_set(&e, ERR_INPUT, "need a collision file and an output directory (-o DIR)");
        return cli_fail(PROG, &e);
    }
    struct stat sb;
    if (stat(out, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        err_set(&e, ERR_INPUT, "-o %s: not a directory", out);
        return cli_fail(PROG, &e);
    }
    snap_t s;
    if (snap_open(&s, input, &e)) return cli_fail(PROG, &e);
    if (!seq) { /* the fate panels' inputs, checked before the first panel is drawn, so that a
                 * damaged file leaves no panels behind (issue 16) */
        outcome_loaded L;
        if (outcome_load_collision(input, &L, &e)) {
            snap_close(&s);
            return cli_fail(PROG, &e);
        }
        outcome_loaded_free(&L);
    }
    render_t *r = NULL;
    int st = render_open(&r, &j.c.r, &e);
    if (st && st == ERR_INPUT) err_prefix(&e, "%s: ", where(&j));
    if (!st) st = seq ? sequence(&j, &s, r, out, &e) : panels(&j, &s, r, out, &e);
    render_close(r);
    snap_close(&s);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
