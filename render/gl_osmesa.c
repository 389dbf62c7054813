/* OSMesa backend (the one file that uses OSMesa and OpenGL): a GL 3.3 core context on
 * llvmpipe, drawing into our own framebuffer objects. OSMesa's default framebuffer has no
 * multisampling, so anti-aliased frames render into a 4x MSAA FBO and resolve into a
 * single-sample one that glReadPixels reads. */
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/glext.h>

#include <math.h>

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl.h"
#include "model/params.h"

struct ArmGL {
  OSMesaContext ctx;
  uint8_t dummy[16 * 16 * 4];    /* OSMesa needs a colour buffer to make current */
  GLuint prog, vao, vbo;
  GLint u_vp, u_eye;
  GLuint prog_soft;              /* the translucent polygons' (fs_soft_src) */
  GLint u_vp_soft;
  long vbo_bytes;
  /* framebuffers: [0] multisampled, [1] single-sample (resolve target / direct) */
  GLuint fbo[2], color[2], depth[2];
  int fb_w, fb_h, fb_ms;         /* the size they were made for */
  /* what the framebuffers hold outside the last redrawn rectangle: the static part
   * (background, grid) of the last frame's camera, size and sample count */
  int have_last;
  float last_vp[16];
  int last_samples;
  int last_rect[4];              /* x0, y0, x1, y1 in GL pixels (bottom-up), exclusive */
  uint8_t *readback;             /* bottom-up rows */
  long readback_bytes;
  char renderer[128];
};

static const char *vs_src =
    "#version 330 core\n"
    "layout(location = 0) in vec3 pos;\n"
    "layout(location = 1) in vec3 nrm;\n"
    "layout(location = 2) in vec4 col;\n"
    "uniform mat4 vp;\n"
    "out vec3 v_n; out vec4 v_c; out vec3 v_w;\n"
    "void main() { gl_Position = vp * vec4(pos, 1.0); v_n = nrm; v_c = col; v_w = pos; }\n";

/* a key light above the camera (no sideways component, so mirror-symmetric states
 * render mirror-symmetric) with a Blinn-Phong highlight */
static const char *fs_src =
    "#version 330 core\n"
    "in vec3 v_n; in vec4 v_c; in vec3 v_w;\n"
    "uniform vec3 eye;\n"
    "out vec4 frag;\n"
    "void main() {\n"
    "  vec3 n = normalize(v_n), v = normalize(eye - v_w);\n"
    "  if (dot(n, v) < 0.0) n = -n;\n"
    "  vec3 l = normalize(vec3(0.0, 0.55, 1.0));\n"
    "  float d = max(dot(n, l), 0.0);\n"
    "  float s = pow(max(dot(n, normalize(l + v)), 0.0), 48.0);\n"
    "  frag = vec4(v_c.rgb * (0.32 + 0.68 * d) + vec3(0.22 * s), v_c.a);\n"
    "}\n";

/* translucent surfaces (a plane's patch, a section) lit softly by the same light, with
 * no highlight, so that their colour reads at any angle; a program of their own, so that
 * the solids' shading stays exactly what it was */
static const char *fs_soft_src =
    "#version 330 core\n"
    "in vec3 v_n; in vec4 v_c; in vec3 v_w;\n"
    "out vec4 frag;\n"
    "void main() {\n"
    "  float d = abs(dot(normalize(v_n), normalize(vec3(0.0, 0.55, 1.0))));\n"
    "  frag = vec4(v_c.rgb * (0.75 + 0.25 * d), v_c.a);\n"
    "}\n";

static GLuint compile(GLenum type, const char *src, ArmError *err) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, NULL);
  glCompileShader(s);
  GLint ok;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[256];
    glGetShaderInfoLog(s, sizeof log, NULL, log);
    arm_fail(err, "", "render: shader: %s", log);
    glDeleteShader(s);
    return 0;
  }
  return s;
}

/* the program of vertex shader vs and the fragment shader of source fs; 0 with err filled */
static GLuint program(GLuint vs, const char *fs_source, ArmError *err) {
  GLuint fs = compile(GL_FRAGMENT_SHADER, fs_source, err);
  if (!fs) return 0;
  GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(fs);
  GLint ok;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    arm_fail(err, "", "render: shader program did not link");
    glDeleteProgram(p);
    return 0;
  }
  return p;
}

ArmGL *arm_gl_create(ArmError *err) {
  ArmGL *g = calloc(1, sizeof *g);
  if (!g) { arm_fail(err, "", "render: out of memory"); return NULL; }
  static const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                                OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                                OSMESA_CONTEXT_MAJOR_VERSION, 3,
                                OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  g->ctx = OSMesaCreateContextAttribs(attribs, NULL);
  if (!g->ctx) {
    arm_fail(err, "", "render: OSMesa could not create a GL 3.3 core context");
    free(g);
    return NULL;
  }
  if (!OSMesaMakeCurrent(g->ctx, g->dummy, GL_UNSIGNED_BYTE, 16, 16)) {
    arm_fail(err, "", "render: OSMesaMakeCurrent failed");
    arm_gl_free(g);
    return NULL;
  }
  snprintf(g->renderer, sizeof g->renderer, "%s (%s)", (const char *)glGetString(GL_VERSION),
           (const char *)glGetString(GL_RENDERER));
  GLuint vs = compile(GL_VERTEX_SHADER, vs_src, err);
  if (vs) {
    g->prog = program(vs, fs_src, err);
    g->prog_soft = g->prog ? program(vs, fs_soft_src, err) : 0;
    glDeleteShader(vs);
  }
  if (!g->prog_soft) {
    arm_gl_free(g);
    return NULL;
  }
  g->u_vp = glGetUniformLocation(g->prog, "vp");
  g->u_eye = glGetUniformLocation(g->prog, "eye");
  g->u_vp_soft = glGetUniformLocation(g->prog_soft, "vp");
  glGenVertexArrays(1, &g->vao);
  glGenBuffers(1, &g->vbo);
  glBindVertexArray(g->vao);
  glBindBuffer(GL_ARRAY_BUFFER, g->vbo);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ArmVertex), (void *)offsetof(ArmVertex, pos));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(ArmVertex), (void *)offsetof(ArmVertex, normal));
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(ArmVertex), (void *)offsetof(ArmVertex, color));
  return g;
}

static void free_framebuffers(ArmGL *g) {
  glDeleteFramebuffers(2, g->fbo);
  glDeleteRenderbuffers(2, g->color);
  glDeleteRenderbuffers(2, g->depth);
  memset(g->fbo, 0, sizeof g->fbo);
  memset(g->color, 0, sizeof g->color);
  memset(g->depth, 0, sizeof g->depth);
  g->fb_w = g->fb_h = 0;
}

void arm_gl_free(ArmGL *g) {
  if (!g) return;
  if (g->ctx && OSMesaMakeCurrent(g->ctx, g->dummy, GL_UNSIGNED_BYTE, 16, 16)) {
    free_framebuffers(g);
    glDeleteBuffers(1, &g->vbo);
    glDeleteVertexArrays(1, &g->vao);
    if (g->prog) glDeleteProgram(g->prog);
    if (g->prog_soft) glDeleteProgram(g->prog_soft);
  }
  if (g->ctx) OSMesaDestroyContext(g->ctx);
  free(g->readback);
  free(g);
}

const char *arm_gl_renderer(ArmGL *g) { return g->renderer; }

static int make_fbo(ArmGL *g, int k, int w, int h, int samples) {
  glGenFramebuffers(1, &g->fbo[k]);
  glGenRenderbuffers(1, &g->color[k]);
  glGenRenderbuffers(1, &g->depth[k]);
  glBindFramebuffer(GL_FRAMEBUFFER, g->fbo[k]);
  glBindRenderbuffer(GL_RENDERBUFFER, g->color[k]);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g->color[k]);
  glBindRenderbuffer(GL_RENDERBUFFER, g->depth[k]);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g->depth[k]);
  return glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE ? 0 : -1;
}

static int ensure_framebuffers(ArmGL *g, int w, int h, ArmError *err) {
  if (g->fb_w == w && g->fb_h == h) return 0;
  free_framebuffers(g);
  g->have_last = 0;
  if (make_fbo(g, 0, w, h, 4) || make_fbo(g, 1, w, h, 0)) {
    free_framebuffers(g);
    return arm_fail(err, "", "render: %dx%d framebuffer incomplete", w, h);
  }
  long bytes = 4L * w * h;
  if (bytes > g->readback_bytes) {
    uint8_t *grown = realloc(g->readback, (size_t)bytes);
    if (!grown) {
      free_framebuffers(g);
      return arm_fail(err, "", "render: out of memory for %dx%d", w, h);
    }
    g->readback = grown;
    g->readback_bytes = bytes;
  }
  g->fb_w = w;
  g->fb_h = h;
  return 0;
}

/* The pixels the solids (everything after the flat grid) can touch, from their vertices
 * projected on the CPU, with a margin for anti-aliasing; the whole frame if any vertex
 * is behind the camera. */
static void solids_rect(const ArmMesh *mesh, const ArmCamera *cam, int r[4]) {
  const float *M = cam->view_proj;
  const int w = cam->width, h = cam->height;
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (int i = mesh->n_two_sided; i < mesh->nv; i++) {
    const float *p = mesh->v[i].pos;
    double cx = M[0] * p[0] + M[4] * p[1] + M[8] * p[2] + M[12];
    double cy = M[1] * p[0] + M[5] * p[1] + M[9] * p[2] + M[13];
    double cw = M[3] * p[0] + M[7] * p[1] + M[11] * p[2] + M[15];
    if (cw <= 1e-6) {
      r[0] = r[1] = 0;
      r[2] = w;
      r[3] = h;
      return;
    }
    double px = (cx / cw + 1) * 0.5 * w, py = (cy / cw + 1) * 0.5 * h;
    if (px < x0) x0 = px;
    if (px > x1) x1 = px;
    if (py < y0) y0 = py;
    if (py > y1) y1 = py;
  }
  r[0] = (int)floor(x0) - 3;
  r[1] = (int)floor(y0) - 3;
  r[2] = (int)ceil(x1) + 3;
  r[3] = (int)ceil(y1) + 3;
  if (r[0] < 0) r[0] = 0;
  if (r[1] < 0) r[1] = 0;
  if (r[2] > w) r[2] = w;
  if (r[3] > h) r[3] = h;
  if (r[2] < r[0]) r[2] = r[0];
  if (r[3] < r[1]) r[3] = r[1];
}

int arm_gl_draw(ArmGL *g, const ArmMesh *mesh, const ArmCamera *cam, int samples,
                uint8_t *rgba, ArmError *err) {
  const int w = cam->width, h = cam->height;
  if (w < 1 || h < 1 || w > ARM_GL_MAX_SIZE || h > ARM_GL_MAX_SIZE)
    return arm_fail(err, "", "render: size %dx%d is outside 1..%d", w, h, ARM_GL_MAX_SIZE);
  if (!OSMesaMakeCurrent(g->ctx, g->dummy, GL_UNSIGNED_BYTE, 16, 16))
    return arm_fail(err, "", "render: OSMesaMakeCurrent failed");
  if (ensure_framebuffers(g, w, h, err)) return -1;
  const int ms = samples > 1;
  /* Only the solids move between frames of one camera: outside the rectangle they
   * covered last frame or cover now, both framebuffers already hold the right pixels.
   * Clearing, drawing and resolving that rectangle alone is what makes 4x MSAA
   * affordable on llvmpipe, whose cost is per pixel. */
  int rect[4];
  solids_rect(mesh, cam, rect);
  if (g->have_last && g->last_samples == samples && !memcmp(g->last_vp, cam->view_proj, sizeof g->last_vp)) {
    const int *l = g->last_rect;
    int u[4] = {rect[0] < l[0] ? rect[0] : l[0], rect[1] < l[1] ? rect[1] : l[1],
                rect[2] > l[2] ? rect[2] : l[2], rect[3] > l[3] ? rect[3] : l[3]};
    memcpy(g->last_rect, rect, sizeof rect);
    memcpy(rect, u, sizeof u);
  } else {
    memcpy(g->last_rect, rect, sizeof rect);
    rect[0] = rect[1] = 0;
    rect[2] = w;
    rect[3] = h;
  }
  memcpy(g->last_vp, cam->view_proj, sizeof g->last_vp);
  g->last_samples = samples;
  g->have_last = 1;
  glBindFramebuffer(GL_FRAMEBUFFER, g->fbo[ms ? 0 : 1]);
  glViewport(0, 0, w, h);
  glEnable(GL_SCISSOR_TEST);
  glScissor(rect[0], rect[1], rect[2] - rect[0], rect[3] - rect[1]);
  glEnable(GL_DEPTH_TEST);
  glClearColor(mesh->background.r, mesh->background.g, mesh->background.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(g->prog);
  glUniformMatrix4fv(g->u_vp, 1, GL_FALSE, cam->view_proj);
  glUniform3f(g->u_eye, (float)cam->eye[0], (float)cam->eye[1], (float)cam->eye[2]);
  glBindVertexArray(g->vao);
  glBindBuffer(GL_ARRAY_BUFFER, g->vbo);
  long bytes = (long)sizeof(ArmVertex) * mesh->nv;
  if (bytes > g->vbo_bytes) {
    glBufferData(GL_ARRAY_BUFFER, bytes, NULL, GL_STREAM_DRAW);
    g->vbo_bytes = bytes;
  }
  glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, mesh->v);
  /* closed solids are culled from behind: half the triangles to rasterize */
  glDisable(GL_CULL_FACE);
  if (mesh->n_two_sided) glDrawArrays(GL_TRIANGLES, 0, mesh->n_two_sided);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glDrawArrays(GL_TRIANGLES, mesh->n_two_sided, mesh->n_opaque - mesh->n_two_sided);
  /* the polygons last, blended over what lies behind them (seen from either side, and
   * writing no depth, so that one does not hide another behind it); the image's alpha
   * stays 1 */
  if (mesh->n_overlay > mesh->n_opaque) {
    glUseProgram(g->prog_soft);
    glUniformMatrix4fv(g->u_vp_soft, 1, GL_FALSE, cam->view_proj);
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
    glDepthMask(GL_FALSE);
    glDrawArrays(GL_TRIANGLES, mesh->n_opaque, mesh->n_overlay - mesh->n_opaque);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_CULL_FACE);
    glUseProgram(g->prog);
  }
  /* the overlay over all of it: a fresh depth buffer (within the redrawn rectangle,
   * which holds every solid), so that its solids still hide one another */
  if (mesh->nv > mesh->n_overlay) {
    glClear(GL_DEPTH_BUFFER_BIT);
    glDrawArrays(GL_TRIANGLES, mesh->n_overlay, mesh->nv - mesh->n_overlay);
  }
  if (ms) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, g->fbo[0]);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, g->fbo[1]);
    glBlitFramebuffer(rect[0], rect[1], rect[2], rect[3], rect[0], rect[1], rect[2], rect[3],
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glDisable(GL_SCISSOR_TEST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, g->fbo[1]);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, g->readback);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  GLenum e = glGetError();
  if (e != GL_NO_ERROR) return arm_fail(err, "", "render: GL error 0x%x", e);
  /* GL rows run bottom-up; images run top-down */
  const size_t row = 4 * (size_t)w;
  for (int y = 0; y < h; y++) memcpy(rgba + row * y, g->readback + row * (h - 1 - y), row);
  return 0;
}
