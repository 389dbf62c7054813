/* The C API's frames (include/armsim/render.h): `armsim render`'s still, into memory. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/api.h"
#include "model/equilibrium.h"
#include "render.h"

struct armsim_renderer {
  ArmRenderer *r;
  int max_modules;            /* what r was made for; a longer arm makes it anew */
};

armsim_renderer *armsim_renderer_create(armsim_error *err) {
  armsim_renderer *ar = calloc(1, sizeof *ar);
  if (!ar && err) snprintf(err->message, sizeof err->message, "render: out of memory");
  return ar; /* the context comes with the first frame, sized to its arm */
}

void armsim_renderer_free(armsim_renderer *r) {
  if (!r) return;
  arm_renderer_free(r->r);
  free(r);
}

static int fail(armsim_error *err, const char *field, const char *message) {
  if (err) {
    snprintf(err->field, sizeof err->field, "%s", field);
    snprintf(err->message, sizeof err->message, "%s", message);
  }
  return -1;
}

int armsim_render(armsim_renderer *r, const armsim_model *m, const double *q, const double *p_kpa, int width,
                  int height, const double *camera, int labels, unsigned char *rgb, armsim_error *err) {
  if (err) err->field[0] = err->message[0] = '\0';
  if (!r || !m || !rgb) return fail(err, "", "render: NULL");
  const ArmModel *am = m->m;
  char msg[256];
  if (width < 16 || width > ARM_GL_MAX_SIZE || height < 16 || height > ARM_GL_MAX_SIZE) {
    snprintf(msg, sizeof msg, "width, height: %d x %d px; whole numbers of pixels in [16, %d]", width, height,
             ARM_GL_MAX_SIZE);
    return fail(err, width < 16 || width > ARM_GL_MAX_SIZE ? "width" : "height", msg);
  }
  /* render --camera's ranges */
  if (camera && !(fabs(camera[0]) <= 360 && fabs(camera[1]) <= 89 && camera[2] >= 0.05 && camera[2] <= 100)) {
    snprintf(msg, sizeof msg, "camera: azimuth %g in [-360, 360] deg, elevation %g in [-89, 89] deg, distance %g "
             "in [0.05, 100] m", camera[0], camera[1], camera[2]);
    return fail(err, "camera", msg);
  }
  double p[ARM_MAX_PRESSURES];
  for (int i = 0; i < am->np; i++) p[i] = p_kpa ? p_kpa[i] : am->par.p_atm;
  if (arm_api_check_pressures(am, p, am->np, err)) return -1;
  ArmData *d = arm_data_create(am);
  if (!d) return fail(err, "", "render: out of memory");
  int rc = -1;
  ArmEquilibrium info;
  arm_data_set_pressure_vector(d, p, am->np, (ArmError *)err);
  if (q ? arm_api_q_from_view(am, q, "q", d->q, err) || (am->contact && arm_check_clear(am, d, d->q, "q", (ArmError *)err))
        : arm_equilibrium(am, d, p, NULL, d->q, &info, (ArmError *)err))
    goto done;
  if (!r->r || r->max_modules < am->n) {
    arm_renderer_free(r->r);
    r->max_modules = 0;
    if (!(r->r = arm_renderer_create(am->n, (ArmError *)err))) goto done;
    r->max_modules = am->n;
  }
  ArmCamera cam;
  arm_camera_for_model(&cam, am, width, height);
  if (camera) {
    cam.azimuth_deg = camera[0];
    cam.elevation_deg = camera[1];
    cam.distance_m = camera[2];
    cam.fit_extent = 0; /* the camera asked for, as it is */
    arm_camera_update(&cam);
  }
  if (arm_render_still(r->r, am, d, NULL, p, &cam, 4, labels != 0, NAN, (ArmError *)err)) goto done;
  const uint8_t *rgba = r->r->rgba;
  for (size_t i = 0, n = (size_t)width * (size_t)height; i < n; i++) memcpy(rgb + 3 * i, rgba + 4 * i, 3);
  rc = 0;
done:
  arm_data_free(d);
  return rc;
}
