#include <string.h>

#include <GL/osmesa.h>

#include "glctx.h"

/* ---- OSMesa (Mesa llvmpipe, software) ---------------------------------- */

static int osmesa_create(glctx_t *c, int major, int minor, err_t *e)
{
    /* Core profile of the requested version; no depth or stencil in the
     * default buffer: the renderer draws into its own framebuffer objects. */
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                           OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, major,
                           OSMESA_CONTEXT_MINOR_VERSION, minor,
                           0};
    OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!ctx)
        return err_set(e, ERR_RUNTIME, "osmesa: cannot create a GL %d.%d core-profile context",
                       major, minor);
    if (!OSMesaMakeCurrent(ctx, c->pixel, GL_UNSIGNED_BYTE, 1, 1)) {
        OSMesaDestroyContext(ctx);
        return err_set(e, ERR_RUNTIME, "osmesa: cannot make the context current");
    }
    c->handle = ctx;
    return ERR_OK;
}

static void osmesa_destroy(glctx_t *c)
{
    if (c->handle) OSMesaDestroyContext((OSMesaContext)c->handle);
    c->handle = NULL;
}

static glctx_fn osmesa_proc(const glctx_t *c, const char *name)
{
    (void)c;
    return (glctx_fn)OSMesaGetProcAddress(name);
}

/* ---- the table ---------------------------------------------------------- */

const glctx_backend glctx_backends[] = {
    {"osmesa",
     "Mesa OSMesa off-screen context (llvmpipe software rasteriser, core profile); "
     "deterministic for a fixed LP_NUM_THREADS",
     osmesa_create, osmesa_destroy, osmesa_proc},
};
const size_t glctx_nbackends = sizeof glctx_backends / sizeof glctx_backends[0];

const char *glctx_choices(void) { return "osmesa"; }

const glctx_backend *glctx_find(const char *name)
{
    for (size_t i = 0; i < glctx_nbackends; i++)
        if (!strcmp(glctx_backends[i].name, name)) return &glctx_backends[i];
    return NULL;
}

int glctx_create(glctx_t *c, const char *backend, int major, int minor, err_t *e)
{
    memset(c, 0, sizeof *c);
    const glctx_backend *b = glctx_find(backend);
    if (!b) return err_set(e, ERR_INPUT, "render.backend: unknown GL back end '%s'", backend);
    c->backend = b;
    return b->create(c, major, minor, e);
}

void glctx_destroy(glctx_t *c)
{
    if (c->backend && c->backend->destroy) c->backend->destroy(c);
    c->backend = NULL;
}

glctx_fn glctx_proc(const glctx_t *c, const char *name) { return c->backend->proc(c, name); }
