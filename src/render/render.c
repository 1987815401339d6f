#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GL/glcorearb.h>

#include "render.h"

/* GL version the shaders are written for (#version 450 core). */
#define RENDER_GL_MAJOR 4
#define RENDER_GL_MINOR 5

/* Depth range padding: the near/far planes sit this fraction beyond the
 * scene's depth extent so no sphere touches a clipping plane. */
#define RENDER_DEPTH_PAD 0.05

/* Every GL entry point the renderer uses, loaded through glctx_proc (a core
 * profile exports nothing past GL 1.x by symbol). */
#define RENDER_GL_FUNCS(X)                                                      \
    X(PFNGLGETSTRINGPROC, GetString) X(PFNGLGETERRORPROC, GetError)             \
    X(PFNGLGETINTEGERVPROC, GetIntegerv) X(PFNGLVIEWPORTPROC, Viewport)         \
    X(PFNGLCLEARCOLORPROC, ClearColor) X(PFNGLCLEARDEPTHPROC, ClearDepth)       \
    X(PFNGLCLEARPROC, Clear) X(PFNGLENABLEPROC, Enable) X(PFNGLDISABLEPROC, Disable) \
    X(PFNGLDEPTHFUNCPROC, DepthFunc) X(PFNGLREADPIXELSPROC, ReadPixels)         \
    X(PFNGLPIXELSTOREIPROC, PixelStorei) X(PFNGLFINISHPROC, Finish)             \
    X(PFNGLREADBUFFERPROC, ReadBuffer) X(PFNGLMINSAMPLESHADINGPROC, MinSampleShading) \
    X(PFNGLCREATESHADERPROC, CreateShader) X(PFNGLSHADERSOURCEPROC, ShaderSource) \
    X(PFNGLCOMPILESHADERPROC, CompileShader) X(PFNGLGETSHADERIVPROC, GetShaderiv) \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog) X(PFNGLDELETESHADERPROC, DeleteShader) \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram) X(PFNGLATTACHSHADERPROC, AttachShader) \
    X(PFNGLLINKPROGRAMPROC, LinkProgram) X(PFNGLGETPROGRAMIVPROC, GetProgramiv)   \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                             \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram) X(PFNGLUSEPROGRAMPROC, UseProgram)   \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                          \
    X(PFNGLUNIFORM1FPROC, Uniform1f) X(PFNGLUNIFORM2FPROC, Uniform2f)           \
    X(PFNGLUNIFORM3FPROC, Uniform3f) X(PFNGLUNIFORM4FPROC, Uniform4f)            \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays) X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                           \
    X(PFNGLGENBUFFERSPROC, GenBuffers) X(PFNGLBINDBUFFERPROC, BindBuffer)         \
    X(PFNGLBUFFERDATAPROC, BufferData) X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)   \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                 \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                         \
    X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                         \
    X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)                         \
    X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)                     \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers) X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer) \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                 \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                   \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                           \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers) X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer) \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                         \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)   \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                         \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)

typedef struct {
#define RENDER_GL_FIELD(type, name) type name;
    RENDER_GL_FUNCS(RENDER_GL_FIELD)
#undef RENDER_GL_FIELD
} render_gl;

/* One instance as the GPU reads it: view-space centre and radius (um) and
 * an 8-bit colour. */
typedef struct {
    float sphere[4];
    uint8_t rgba[4];
} render_instance;

struct render {
    render_opts o;
    const render_method *method;
    glctx_t ctx;
    render_gl gl;
    GLuint prog, vao, inst_vbo, mesh_vbo, mesh_ibo;
    GLsizei mesh_nidx;
    GLuint fbo_ms, rb_ms_colour, rb_ms_depth, fbo_res, rb_res_colour;
    GLint u_scale, u_zmid, u_zinv, u_light, u_half, u_mat;
    render_instance *inst;
    size_t inst_cap;
    uint8_t *readback;
    char info[256];
};

/* ---- shaders ------------------------------------------------------------ */

static const char *const glsl_head = "#version 450 core\n";

/* Shared lighting: Lambert + Blinn-Phong for an orthographic viewer (view
 * direction +z in view space). */
static const char *const glsl_light =
    "uniform vec3 u_light;  // unit direction to the light\n"
    "uniform vec3 u_half;   // unit half vector between light and viewer\n"
    "uniform vec4 u_mat;    // ambient, diffuse, specular, shininess\n"
    "vec3 shade(vec3 base, vec3 n) {\n"
    "  float d = max(dot(n, u_light), 0.0);\n"
    "  float s = pow(max(dot(n, u_half), 0.0), u_mat.w);\n"
    "  return clamp(base * (u_mat.x + u_mat.y * d) + vec3(u_mat.z * s), 0.0, 1.0);\n"
    "}\n";

static const char *const glsl_common_vs =
    "layout(location = 0) in vec4 a_sphere;  // view-space centre (um) and radius (um)\n"
    "layout(location = 1) in vec4 a_colour;\n"
    "uniform vec2 u_scale;  // 1 / half extent (um) in x and y\n"
    "uniform float u_zmid;  // view z of the depth range's middle (um)\n"
    "uniform float u_zinv;  // 1 / half depth range (um)\n"
    "vec4 clip(vec3 p) { return vec4(p.xy * u_scale, -(p.z - u_zmid) * u_zinv, 1.0); }\n";

static const char *const impostor_vs =
    "out vec2 v_uv;\n"
    "flat out vec4 v_sphere;\n"
    "flat out vec4 v_colour;\n"
    "const vec2 corner[4] = vec2[4](vec2(-1, -1), vec2(1, -1), vec2(-1, 1), vec2(1, 1));\n"
    "void main() {\n"
    "  vec2 c = corner[gl_VertexID];\n"
    "  v_uv = c;\n"
    "  v_sphere = a_sphere;\n"
    "  v_colour = a_colour;\n"
    "  gl_Position = clip(vec3(a_sphere.xy + a_sphere.w * c, a_sphere.z + a_sphere.w));\n"
    "}\n";

static const char *const impostor_fs =
    "in vec2 v_uv;\n"
    "flat in vec4 v_sphere;\n"
    "flat in vec4 v_colour;\n"
    "uniform float u_zmid;\n"
    "uniform float u_zinv;\n"
    "out vec4 o_colour;\n"
    "void main() {\n"
    "  float d2 = dot(v_uv, v_uv);\n"
    "  if (d2 > 1.0) discard;          // outside the silhouette\n"
    "  vec3 n = vec3(v_uv, sqrt(1.0 - d2));  // ray-sphere hit of an orthographic ray\n"
    "  float z = v_sphere.z + v_sphere.w * n.z;\n"
    "  gl_FragDepth = 0.5 - 0.5 * (z - u_zmid) * u_zinv;\n"
    "  o_colour = vec4(shade(v_colour.rgb, n), 1.0);\n"
    "}\n";

static const char *const mesh_vs =
    "layout(location = 2) in vec3 a_unit;  // vertex of the unit sphere = normal\n"
    "out vec3 v_normal;\n"
    "flat out vec4 v_colour;\n"
    "void main() {\n"
    "  v_normal = a_unit;\n"
    "  v_colour = a_colour;\n"
    "  gl_Position = clip(a_sphere.xyz + a_sphere.w * a_unit);\n"
    "}\n";

static const char *const mesh_fs =
    "in vec3 v_normal;\n"
    "flat in vec4 v_colour;\n"
    "out vec4 o_colour;\n"
    "void main() { o_colour = vec4(shade(v_colour.rgb, normalize(v_normal)), 1.0); }\n";

static int compile(render_t *r, GLenum kind, const char *const *src, int nsrc, GLuint *out,
                   err_t *e)
{
    render_gl *gl = &r->gl;
    GLuint s = gl->CreateShader(kind);
    gl->ShaderSource(s, nsrc, src, NULL);
    gl->CompileShader(s);
    GLint ok = 0;
    gl->GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[512] = "";
        gl->GetShaderInfoLog(s, sizeof log, NULL, log);
        gl->DeleteShader(s);
        for (char *p = log; *p; p++)
            if (*p == '\n') *p = ' ';
        return err_set(e, ERR_RUNTIME, "render: shader does not compile: %s", log);
    }
    *out = s;
    return ERR_OK;
}

static int link(render_t *r, const char *const *vs, int nvs, const char *const *fs, int nfs,
                err_t *e)
{
    render_gl *gl = &r->gl;
    GLuint v = 0, f = 0;
    ERR_TRY(compile(r, GL_VERTEX_SHADER, vs, nvs, &v, e));
    int st = compile(r, GL_FRAGMENT_SHADER, fs, nfs, &f, e);
    if (st != ERR_OK) {
        gl->DeleteShader(v);
        return st;
    }
    r->prog = gl->CreateProgram();
    gl->AttachShader(r->prog, v);
    gl->AttachShader(r->prog, f);
    gl->LinkProgram(r->prog);
    gl->DeleteShader(v);
    gl->DeleteShader(f);
    GLint ok = 0;
    gl->GetProgramiv(r->prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[512] = "";
        gl->GetProgramInfoLog(r->prog, sizeof log, NULL, log);
        return err_set(e, ERR_RUNTIME, "render: shaders do not link: %s", log);
    }
    r->u_scale = gl->GetUniformLocation(r->prog, "u_scale");
    r->u_zmid = gl->GetUniformLocation(r->prog, "u_zmid");
    r->u_zinv = gl->GetUniformLocation(r->prog, "u_zinv");
    r->u_light = gl->GetUniformLocation(r->prog, "u_light");
    r->u_half = gl->GetUniformLocation(r->prog, "u_half");
    r->u_mat = gl->GetUniformLocation(r->prog, "u_mat");
    return ERR_OK;
}

/* Instance attributes 0 (sphere) and 1 (colour) from the instance buffer. */
static void bind_instances(render_t *r)
{
    render_gl *gl = &r->gl;
    gl->BindBuffer(GL_ARRAY_BUFFER, r->inst_vbo);
    gl->EnableVertexAttribArray(0);
    gl->VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(render_instance),
                            (const void *)offsetof(render_instance, sphere));
    gl->VertexAttribDivisor(0, 1);
    gl->EnableVertexAttribArray(1);
    gl->VertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(render_instance),
                            (const void *)offsetof(render_instance, rgba));
    gl->VertexAttribDivisor(1, 1);
}

/* ---- methods ------------------------------------------------------------ */

static int impostor_setup(render_t *r, err_t *e)
{
    const char *vs[] = {glsl_head, glsl_common_vs, impostor_vs};
    const char *fs[] = {glsl_head, glsl_light, impostor_fs};
    ERR_TRY(link(r, vs, 3, fs, 3, e));
    r->gl.BindVertexArray(r->vao);
    bind_instances(r);
    return ERR_OK;
}

static void impostor_draw(render_t *r, size_t n)
{
    if (r->o.sample_shading && r->o.samples > 1) {
        r->gl.Enable(GL_SAMPLE_SHADING);
        r->gl.MinSampleShading(1.0f);
    }
    r->gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, (GLsizei)n);
    r->gl.Disable(GL_SAMPLE_SHADING);
}

static int mesh_setup(render_t *r, err_t *e)
{
    const char *vs[] = {glsl_head, glsl_common_vs, mesh_vs};
    const char *fs[] = {glsl_head, glsl_light, mesh_fs};
    ERR_TRY(link(r, vs, 3, fs, 3, e));
    int nlon = (int)r->o.mesh_segments, nlat = nlon / 2;
    size_t nv = (size_t)(nlon + 1) * (size_t)(nlat + 1);
    size_t ni = (size_t)6 * (size_t)nlon * (size_t)nlat;
    float *v = err_malloc(e, nv, 3 * sizeof *v, "sphere mesh vertices");
    GLuint *idx = err_malloc(e, ni, sizeof *idx, "sphere mesh indices");
    if (!v || !idx) {
        free(v);
        free(idx);
        return ERR_RUNTIME;
    }
    for (int a = 0; a <= nlat; a++) {
        double th = M_PI * a / nlat;
        for (int b = 0; b <= nlon; b++) {
            double ph = 2 * M_PI * b / nlon;
            float *p = v + 3 * ((size_t)a * (nlon + 1) + b);
            p[0] = (float)(sin(th) * cos(ph));
            p[1] = (float)(sin(th) * sin(ph));
            p[2] = (float)cos(th);
        }
    }
    size_t k = 0;
    for (int a = 0; a < nlat; a++)
        for (int b = 0; b < nlon; b++) {
            GLuint i0 = (GLuint)(a * (nlon + 1) + b), i1 = i0 + 1;
            GLuint i2 = i0 + (GLuint)(nlon + 1), i3 = i2 + 1;
            GLuint t[6] = {i0, i2, i1, i1, i2, i3};
            memcpy(idx + k, t, sizeof t);
            k += 6;
        }
    render_gl *gl = &r->gl;
    gl->BindVertexArray(r->vao);
    gl->GenBuffers(1, &r->mesh_vbo);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->mesh_vbo);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(nv * 3 * sizeof *v), v, GL_STATIC_DRAW);
    gl->EnableVertexAttribArray(2);
    gl->VertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), NULL);
    gl->GenBuffers(1, &r->mesh_ibo);
    gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->mesh_ibo);
    gl->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(ni * sizeof *idx), idx, GL_STATIC_DRAW);
    r->mesh_nidx = (GLsizei)ni;
    free(v);
    free(idx);
    bind_instances(r);
    return ERR_OK;
}

static void mesh_draw(render_t *r, size_t n)
{
    r->gl.DrawElementsInstanced(GL_TRIANGLES, r->mesh_nidx, GL_UNSIGNED_INT, NULL, (GLsizei)n);
}

const render_method render_methods[] = {
    {"impostor", "one screen-aligned quad per sphere; per-pixel ray-sphere hit, true depth and "
                 "normal (fast, exact silhouettes)", impostor_setup, impostor_draw},
    {"mesh", "instanced UV-sphere triangle mesh of render.mesh_segments longitudes (reference)",
     mesh_setup, mesh_draw},
};
const size_t render_nmethods = sizeof render_methods / sizeof render_methods[0];

const render_method *render_find_method(const char *name)
{
    for (size_t i = 0; i < render_nmethods; i++)
        if (!strcmp(render_methods[i].name, name)) return &render_methods[i];
    return NULL;
}

/* ---- set-up ------------------------------------------------------------- */

static int load_gl(render_t *r, err_t *e)
{
#define RENDER_GL_LOAD(type, name)                                                \
    r->gl.name = (type)glctx_proc(&r->ctx, "gl" #name);                           \
    if (!r->gl.name) return err_set(e, ERR_RUNTIME, "render: GL entry point gl%s missing", #name);
    RENDER_GL_FUNCS(RENDER_GL_LOAD)
#undef RENDER_GL_LOAD
    return ERR_OK;
}

static int make_fbos(render_t *r, err_t *e)
{
    render_gl *gl = &r->gl;
    GLint maxs = 0;
    gl->GetIntegerv(GL_MAX_SAMPLES, &maxs);
    if (r->o.samples > maxs)
        return err_set(e, ERR_INPUT, "render.samples: %ld exceeds the driver's maximum %d",
                       r->o.samples, (int)maxs);
    GLsizei w = (GLsizei)r->o.width, h = (GLsizei)r->o.height;
    GLsizei s = r->o.samples > 1 ? (GLsizei)r->o.samples : 0;
    gl->GenRenderbuffers(1, &r->rb_ms_colour);
    gl->BindRenderbuffer(GL_RENDERBUFFER, r->rb_ms_colour);
    gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_RGBA8, w, h);
    gl->GenRenderbuffers(1, &r->rb_ms_depth);
    gl->BindRenderbuffer(GL_RENDERBUFFER, r->rb_ms_depth);
    gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_DEPTH_COMPONENT32F, w, h);
    gl->GenFramebuffers(1, &r->fbo_ms);
    gl->BindFramebuffer(GL_FRAMEBUFFER, r->fbo_ms);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                r->rb_ms_colour);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                r->rb_ms_depth);
    if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return err_set(e, ERR_RUNTIME, "render: multisampled framebuffer incomplete");
    gl->GenRenderbuffers(1, &r->rb_res_colour);
    gl->BindRenderbuffer(GL_RENDERBUFFER, r->rb_res_colour);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl->GenFramebuffers(1, &r->fbo_res);
    gl->BindFramebuffer(GL_FRAMEBUFFER, r->fbo_res);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                r->rb_res_colour);
    if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return err_set(e, ERR_RUNTIME, "render: resolve framebuffer incomplete");
    return ERR_OK;
}

static int gl_check(render_t *r, const char *where, err_t *e)
{
    GLenum g = r->gl.GetError();
    if (g != GL_NO_ERROR)
        return err_set(e, ERR_RUNTIME, "render: GL error 0x%04x during %s", (unsigned)g, where);
    return ERR_OK;
}

int render_open(render_t **out, const render_opts *o, err_t *e)
{
    *out = NULL;
    const render_method *m = render_find_method(o->method);
    if (!m) return err_set(e, ERR_INPUT, "render.method: unknown method '%s'", o->method);
    render_t *r = err_malloc(e, 1, sizeof *r, "renderer");
    if (!r) return ERR_RUNTIME;
    r->o = *o;
    r->method = m;
    int st;
    ERR_TRY_GOTO(st, glctx_create(&r->ctx, o->backend, RENDER_GL_MAJOR, RENDER_GL_MINOR, e), fail);
    ERR_TRY_GOTO(st, load_gl(r, e), fail);
    snprintf(r->info, sizeof r->info, "%s / %s", (const char *)r->gl.GetString(GL_RENDERER),
             (const char *)r->gl.GetString(GL_VERSION));
    r->readback = err_malloc(e, (size_t)o->width * (size_t)o->height, 4, "read-back buffer");
    if (!r->readback) {
        st = ERR_RUNTIME;
        goto fail;
    }
    ERR_TRY_GOTO(st, make_fbos(r, e), fail);
    r->gl.GenVertexArrays(1, &r->vao);
    r->gl.GenBuffers(1, &r->inst_vbo);
    ERR_TRY_GOTO(st, m->setup(r, e), fail);
    ERR_TRY_GOTO(st, gl_check(r, "set-up", e), fail);
    *out = r;
    return ERR_OK;
fail:
    render_close(r);
    return st;
}

void render_close(render_t *r)
{
    if (!r) return;
    if (r->ctx.backend && r->gl.DeleteProgram) {
        render_gl *gl = &r->gl;
        if (r->prog) gl->DeleteProgram(r->prog);
        GLuint bufs[3] = {r->inst_vbo, r->mesh_vbo, r->mesh_ibo};
        gl->DeleteBuffers(3, bufs);
        if (r->vao) gl->DeleteVertexArrays(1, &r->vao);
        GLuint fbos[2] = {r->fbo_ms, r->fbo_res};
        gl->DeleteFramebuffers(2, fbos);
        GLuint rbs[3] = {r->rb_ms_colour, r->rb_ms_depth, r->rb_res_colour};
        gl->DeleteRenderbuffers(3, rbs);
    }
    glctx_destroy(&r->ctx);
    free(r->inst);
    free(r->readback);
    free(r);
}

const char *render_gl_info(const render_t *r) { return r->info; }

/* ---- cameras ------------------------------------------------------------ */

static void set3(double *d, double x, double y, double z)
{
    d[0] = x;
    d[1] = y;
    d[2] = z;
}

void render_camera_side(render_camera *c, const double centre[3], double half_width)
{
    memcpy(c->centre, centre, sizeof c->centre);
    set3(c->right, 1, 0, 0);
    set3(c->up, 0, 0, 1);
    set3(c->back, 0, -1, 0);  /* the viewer stands at -y looking along +y */
    c->half_width = half_width;
}

void render_camera_top(render_camera *c, const double centre[3], double half_width)
{
    memcpy(c->centre, centre, sizeof c->centre);
    set3(c->right, 1, 0, 0);
    set3(c->up, 0, 1, 0);
    set3(c->back, 0, 0, 1);   /* the viewer stands above, looking down -z */
    c->half_width = half_width;
}

double render_pixel_size(const render_opts *o, const render_camera *cam)
{
    return 2 * cam->half_width / o->width;
}

/* ---- drawing ------------------------------------------------------------ */

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

int render_draw(render_t *r, const render_camera *cam, const render_scene *s, image_t *im,
                err_t *e)
{
    if (im->width != r->o.width || im->height != r->o.height)
        return err_set(e, ERR_RUNTIME, "render: image is %d x %d, renderer %ld x %ld", im->width,
                       im->height, r->o.width, r->o.height);
    if (!(cam->half_width > 0))
        return err_set(e, ERR_INPUT, "render: camera half width %g must be positive",
                       cam->half_width);
    if (s->n > r->inst_cap) {
        render_instance *p = realloc(r->inst, s->n * sizeof *p);
        if (!p) return err_set(e, ERR_RUNTIME, "out of memory for %zu sphere instances", s->n);
        r->inst = p;
        r->inst_cap = s->n;
    }
    double hw = cam->half_width / RENDER_VIEW_UNIT;
    double hh = hw * (double)r->o.height / (double)r->o.width;
    size_t n = 0;
    double zlo = INFINITY, zhi = -INFINITY;
    for (size_t i = 0; i < s->n; i++) {
        if (s->rgba[4 * i + 3] == 0) continue;
        double d[3];
        for (int k = 0; k < 3; k++) d[k] = (s->pos[3 * i + k] - cam->centre[k]) / RENDER_VIEW_UNIT;
        double rad = s->radius[i] / RENDER_VIEW_UNIT;
        if (!isfinite(d[0] + d[1] + d[2] + rad) || !(rad > 0))
            return err_set(e, ERR_INPUT, "render: sphere %zu has a bad position or radius", i);
        double vx = dot3(d, cam->right), vy = dot3(d, cam->up), vz = dot3(d, cam->back);
        /* spheres wholly outside the view are culled: less work, and a grain
         * flown far away does not stretch the depth range */
        if (fabs(vx) - rad > hw || fabs(vy) - rad > hh) continue;
        render_instance *in = &r->inst[n++];
        in->sphere[0] = (float)vx;
        in->sphere[1] = (float)vy;
        in->sphere[2] = (float)vz;
        in->sphere[3] = (float)rad;
        memcpy(in->rgba, s->rgba + 4 * i, 4);
        if (vz - rad < zlo) zlo = vz - rad;
        if (vz + rad > zhi) zhi = vz + rad;
    }
    double zmid = n ? 0.5 * (zlo + zhi) : 0, zhalf = n ? 0.5 * (zhi - zlo) : 1;
    zhalf = zhalf * (1 + RENDER_DEPTH_PAD) + 1;  /* + 1 um keeps a flat scene non-degenerate */

    render_gl *gl = &r->gl;
    gl->BindFramebuffer(GL_FRAMEBUFFER, r->fbo_ms);
    GLint w = (GLint)r->o.width, h = (GLint)r->o.height;
    gl->Viewport(0, 0, w, h);
    gl->ClearColor(s->background[0] / 255.0f, s->background[1] / 255.0f,
                   s->background[2] / 255.0f, 1.0f);
    gl->ClearDepth(1.0);
    gl->Enable(GL_DEPTH_TEST);
    gl->DepthFunc(GL_LESS);
    gl->Enable(GL_MULTISAMPLE);
    gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (n) {
        gl->UseProgram(r->prog);
        gl->Uniform2f(r->u_scale, (float)(1 / hw), (float)(1 / hh));
        gl->Uniform1f(r->u_zmid, (float)zmid);
        gl->Uniform1f(r->u_zinv, (float)(1 / zhalf));
        double l[3], ln = sqrt(dot3(r->o.light, r->o.light));
        for (int k = 0; k < 3; k++) l[k] = r->o.light[k] / ln;
        double hv[3] = {l[0], l[1], l[2] + 1}, hn = sqrt(dot3(hv, hv));
        gl->Uniform3f(r->u_light, (float)l[0], (float)l[1], (float)l[2]);
        gl->Uniform3f(r->u_half, (float)(hv[0] / hn), (float)(hv[1] / hn), (float)(hv[2] / hn));
        gl->Uniform4f(r->u_mat, (float)r->o.ambient, (float)r->o.diffuse, (float)r->o.specular,
                      (float)r->o.shininess);
        gl->BindVertexArray(r->vao);
        gl->BindBuffer(GL_ARRAY_BUFFER, r->inst_vbo);
        gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(n * sizeof *r->inst), r->inst, GL_STREAM_DRAW);
        r->method->draw(r, n);
    }
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_ms);
    gl->BindFramebuffer(GL_DRAW_FRAMEBUFFER, r->fbo_res);
    gl->BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_res);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl->ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, r->readback);
    ERR_TRY(gl_check(r, "drawing", e));
    size_t row = (size_t)r->o.width * 4;
    for (int y = 0; y < h; y++)  /* GL rows run bottom-up, images top-down */
        memcpy(image_px(im, 0, y), r->readback + (size_t)(h - 1 - y) * row, row);
    return ERR_OK;
}
