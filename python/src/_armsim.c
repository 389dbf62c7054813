/* armsim._armsim: the C API (include/armsim/armsim.h) as Python types, NumPy in and out.
 *
 * A thin layer: each type owns one C object (Params, Model, Data, Batch, Renderer); the
 * Python package (armsim/__init__.py ...) builds the user's interface on them. Rules:
 *   - arrays come in as float64 C-contiguous (a view when they already are, no copy) and
 *     go out as NumPy arrays over the C buffers where the C API allocates them;
 *   - every call that integrates, solves or renders runs with the GIL released, and the
 *     object it works on is marked busy meanwhile: a second thread using the same Data,
 *     Batch or Renderer gets RuntimeError instead of a data race;
 *   - a refusal raises armsim.Error (a ValueError) with the C API's message and its
 *     field in .field; wrong types raise TypeError. Nothing here trusts its input. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <limits.h>
#include <stdint.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <armsim/armsim.h>

PyMODINIT_FUNC PyInit__armsim(void);

static PyObject *ArmsimError; /* armsim.Error(ValueError), .field */

/* --- errors --------------------------------------------------------------------- */

/* raise armsim.Error(message) with .field; the message may echo hostile input cut at
 * any byte, so it is decoded with replacement */
static PyObject *raise_fields(const char *field, const char *message) {
  PyObject *msg = PyUnicode_DecodeUTF8(message, (Py_ssize_t)strlen(message), "replace");
  PyObject *fld = PyUnicode_DecodeUTF8(field, (Py_ssize_t)strlen(field), "replace");
  PyObject *exc = msg ? PyObject_CallOneArg(ArmsimError, msg) : NULL;
  if (exc && fld) {
    PyObject_SetAttrString(exc, "field", fld);
    PyErr_SetObject(ArmsimError, exc);
  }
  Py_XDECREF(exc);
  Py_XDECREF(msg);
  Py_XDECREF(fld);
  return NULL;
}

static PyObject *raise_error(const armsim_error *e) {
  /* a refusal that says nothing is still a refusal */
  return raise_fields(e->field, e->message[0] ? e->message : "refused (the C API gave no reason)");
}

static PyObject *raise_fmt(const char *field, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static PyObject *raise_fmt(const char *field, const char *fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return raise_fields(field, buf);
}

/* --- arguments ------------------------------------------------------------------ */

/* A number argument: a real number (int, float, NumPy scalar), finite. */
static int real_arg(PyObject *o, const char *field, double *out) {
  if (PyUnicode_Check(o) || PyBytes_Check(o) || PyBool_Check(o) || o == Py_None) {
    PyErr_Format(PyExc_TypeError, "%s: expects a number, not %.100s", field, Py_TYPE(o)->tp_name);
    return -1;
  }
  double x = PyFloat_AsDouble(o);
  if (x == -1.0 && PyErr_Occurred()) {
    if (PyErr_ExceptionMatches(PyExc_OverflowError)) { /* an int beyond a double's range */
      PyErr_Clear();
      raise_fmt(field, "%s: a value too large to be a finite number", field);
      return -1;
    }
    PyErr_Clear();
    PyErr_Format(PyExc_TypeError, "%s: expects a number, not %.100s", field, Py_TYPE(o)->tp_name);
    return -1;
  }
  if (!isfinite(x)) {
    raise_fmt(field, "%s: %g is not a finite number", field, x);
    return -1;
  }
  *out = x;
  return 0;
}

/* A whole-number argument; one beyond int's range becomes INT_MIN or INT_MAX, which the
 * C API refuses with its own range. */
static int int_arg(PyObject *o, const char *field, int *out) {
  if (PyBool_Check(o) || !PyIndex_Check(o)) {
    PyErr_Format(PyExc_TypeError, "%s: expects a whole number, not %.100s", field, Py_TYPE(o)->tp_name);
    return -1;
  }
  int overflow = 0;
  PyObject *i = PyNumber_Index(o);
  if (!i) return -1;
  long long v = PyLong_AsLongLongAndOverflow(i, &overflow);
  Py_DECREF(i);
  if (v == -1 && PyErr_Occurred()) return -1;
  if (overflow > 0 || v > INT_MAX) v = INT_MAX;
  if (overflow < 0 || v < INT_MIN) v = INT_MIN;
  *out = (int)v;
  return 0;
}

/* A text argument: a str without NUL (the C API reads up to the first), as UTF-8. */
static const char *text_arg(PyObject *o, const char *field) {
  if (!PyUnicode_Check(o)) {
    PyErr_Format(PyExc_TypeError, "%s: expects a str, not %.100s", field, Py_TYPE(o)->tp_name);
    return NULL;
  }
  Py_ssize_t n;
  const char *s = PyUnicode_AsUTF8AndSize(o, &n);
  if (!s) return NULL;
  if ((Py_ssize_t)strlen(s) != n) {
    raise_fmt(field, "%s: a text with a NUL character inside", field);
    return NULL;
  }
  return s;
}

/* float64, C-contiguous: o itself when it is such an array (no copy), else a copy; an
 * integer too large for a double (OverflowError in NumPy) is refused as not finite */
static PyArrayObject *from_any(PyObject *o, const char *field) {
  PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(o, NPY_DOUBLE, 0, 0, NPY_ARRAY_IN_ARRAY);
  if (!a && PyErr_ExceptionMatches(PyExc_OverflowError)) {
    PyErr_Clear();
    raise_fmt(field, "%s: a value too large to be a finite number", field);
  }
  return a;
}

/* n finite float64 values, C-contiguous: the array itself when it already is one (no
 * copy), else a converted copy. what: the values' description for the message. A new
 * reference, or NULL with an exception. */
static PyArrayObject *vec_arg(PyObject *o, npy_intp n, const char *field, const char *what) {
  if (!PyArray_Check(o) && (PyUnicode_Check(o) || PyBytes_Check(o) || !PySequence_Check(o))) {
    PyErr_Format(PyExc_TypeError, "%s: expects a sequence of %zd numbers (%s), not %.100s", field, (Py_ssize_t)n, what,
                 Py_TYPE(o)->tp_name);
    return NULL;
  }
  if (PyArray_Check(o)) {
    const char kind = PyArray_DESCR((PyArrayObject *)o)->kind;
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      PyErr_Format(PyExc_TypeError, "%s: expects numbers (%s), not an array of dtype %c", field, what, kind);
      return NULL;
    }
  } else if (PyList_Check(o) || PyTuple_Check(o)) {
    /* NumPy would read "300" as 300 and None as nan: refuse them as the wrong type */
    const Py_ssize_t k = PySequence_Fast_GET_SIZE(o);
    for (Py_ssize_t i = 0; i < k; i++) {
      PyObject *it = PySequence_Fast_GET_ITEM(o, i);
      if (PyUnicode_Check(it) || PyBytes_Check(it) || it == Py_None || PyBool_Check(it) ||
          (!PyNumber_Check(it) && !PyArray_Check(it))) {
        PyErr_Format(PyExc_TypeError, "%s: item %zd: expects a number, not %.100s", field, i + 1,
                     Py_TYPE(it)->tp_name);
        return NULL;
      }
    }
  }
  PyArrayObject *a = from_any(o, field);
  if (!a) return NULL;
  if (PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != n) {
    const npy_intp got = PyArray_NDIM(a) == 1 ? PyArray_DIM(a, 0) : -1;
    Py_DECREF(a);
    if (got < 0) raise_fmt(field, "%s: expects %zd finite numbers (%s) in one dimension", field, (Py_ssize_t)n, what);
    else raise_fmt(field, "%s: expects %zd finite numbers (%s), %zd given", field, (Py_ssize_t)n, what, (Py_ssize_t)got);
    return NULL;
  }
  const double *v = PyArray_DATA(a);
  for (npy_intp i = 0; i < n; i++)
    if (!isfinite(v[i])) {
      Py_DECREF(a);
      raise_fmt(field, "%s: value %zd is %g, not a finite number (%s)", field, (Py_ssize_t)i + 1, v[i], what);
      return NULL;
    }
  return a;
}

/* rows x cols finite float64 values (the same rules as vec_arg, in two dimensions) */
static PyArrayObject *mat_arg(PyObject *o, npy_intp rows, npy_intp cols, const char *field, const char *what) {
  if (PyUnicode_Check(o) || PyBytes_Check(o) || o == Py_None || (!PyArray_Check(o) && !PySequence_Check(o))) {
    PyErr_Format(PyExc_TypeError, "%s: expects an array of shape (%zd, %zd) (%s), not %.100s", field,
                 (Py_ssize_t)rows, (Py_ssize_t)cols, what, Py_TYPE(o)->tp_name);
    return NULL;
  }
  if (PyArray_Check(o)) {
    const char kind = PyArray_DESCR((PyArrayObject *)o)->kind;
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      PyErr_Format(PyExc_TypeError, "%s: expects numbers (%s), not an array of dtype %c", field, what, kind);
      return NULL;
    }
  }
  PyArrayObject *a = from_any(o, field);
  if (!a) return NULL;
  if (PyArray_NDIM(a) != 2 || PyArray_DIM(a, 0) != rows || PyArray_DIM(a, 1) != cols) {
    Py_DECREF(a);
    raise_fmt(field, "%s: expects an array of shape (%zd, %zd) (%s)", field, (Py_ssize_t)rows, (Py_ssize_t)cols, what);
    return NULL;
  }
  const double *v = PyArray_DATA(a);
  for (npy_intp i = 0; i < rows * cols; i++)
    if (!isfinite(v[i])) {
      Py_DECREF(a);
      raise_fmt(field, "%s: row %zd, column %zd is %g, not a finite number (%s)", field, (Py_ssize_t)(i / cols) + 1,
                (Py_ssize_t)(i % cols) + 1, v[i], what);
      return NULL;
    }
  return a;
}

/* an output array: float64, C-contiguous, writeable, exactly this shape (ncols 0: 1-D) */
static int out_arg(PyObject *o, npy_intp rows, npy_intp cols, const char *field) {
  if (!PyArray_Check(o)) {
    PyErr_Format(PyExc_TypeError, "%s: expects a float64 NumPy array", field);
    return -1;
  }
  PyArrayObject *a = (PyArrayObject *)o;
  const int nd = cols ? 2 : 1;
  if (PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_IS_C_CONTIGUOUS(a) || !PyArray_ISWRITEABLE(a) ||
      PyArray_NDIM(a) != nd || PyArray_DIM(a, 0) != rows || (cols && PyArray_DIM(a, 1) != cols)) {
    PyErr_Format(PyExc_TypeError, "%s: expects a writeable C-contiguous float64 array of shape (%zd%s%zd)", field,
                 (Py_ssize_t)rows, cols ? ", " : ",", cols ? (Py_ssize_t)cols : (Py_ssize_t)0);
    return -1;
  }
  return 0;
}

static PyObject *vec_new(npy_intp n) { return PyArray_SimpleNew(1, &n, NPY_DOUBLE); }

/* --- Params --------------------------------------------------------------------- */

typedef struct {
  PyObject_HEAD armsim_params *p;
} ParamsObject;

static PyTypeObject ParamsType;

static int Params_init(ParamsObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"preset", NULL};
  PyObject *preset = Py_None;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "|O", kwlist, &preset)) return -1;
  const char *name = NULL;
  if (preset != Py_None && !(name = text_arg(preset, "preset"))) return -1;
  armsim_error e = {{0}, {0}};
  armsim_params *p = armsim_params_create(name, &e);
  if (!p) {
    raise_error(&e);
    return -1;
  }
  armsim_params_free(self->p);
  self->p = p;
  return 0;
}

static void Params_dealloc(ParamsObject *self) {
  armsim_params_free(self->p);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

static int params_ok(ParamsObject *self) {
  if (self->p) return 0;
  PyErr_SetString(PyExc_RuntimeError, "Params: not initialized");
  return -1;
}

/* one text argument, one int-returning call */
#define PARAMS_TEXT_METHOD(NAME, FIELD, CALL)                                      \
  static PyObject *Params_##NAME(ParamsObject *self, PyObject *arg) {             \
    if (params_ok(self)) return NULL;                                             \
    const char *s = text_arg(arg, FIELD);                                         \
    if (!s) return NULL;                                                          \
    armsim_error e = {{0}, {0}};                                                  \
    if (CALL(self->p, s, &e)) return raise_error(&e);                             \
    Py_RETURN_NONE;                                                               \
  }
PARAMS_TEXT_METHOD(apply_json, "params", armsim_params_apply_json)
PARAMS_TEXT_METHOD(load_file, "params", armsim_params_load_file)
PARAMS_TEXT_METHOD(set_arm, "arm", armsim_params_set_arm)

#define PARAMS_INT_METHOD(NAME, FIELD, CALL)                                       \
  static PyObject *Params_##NAME(ParamsObject *self, PyObject *arg) {             \
    if (params_ok(self)) return NULL;                                             \
    int v;                                                                        \
    if (int_arg(arg, FIELD, &v)) return NULL;                                     \
    armsim_error e = {{0}, {0}};                                                  \
    if (CALL(self->p, v, &e)) return raise_error(&e);                             \
    Py_RETURN_NONE;                                                               \
  }
PARAMS_INT_METHOD(set_sections, "sections", armsim_params_set_sections)
PARAMS_INT_METHOD(set_modules, "modules", armsim_params_set_modules)

static PyObject *Params_set_gravity(ParamsObject *self, PyObject *arg) {
  if (params_ok(self)) return NULL;
  const int on = PyObject_IsTrue(arg);
  if (on < 0) return NULL;
  armsim_error e = {{0}, {0}};
  if (armsim_params_set_gravity(self->p, on, &e)) return raise_error(&e);
  Py_RETURN_NONE;
}

static PyObject *Params_set(ParamsObject *self, PyObject *args) {
  PyObject *ko, *vo;
  if (params_ok(self) || !PyArg_ParseTuple(args, "OO", &ko, &vo)) return NULL;
  const char *k = text_arg(ko, "key"), *v = k ? text_arg(vo, "value") : NULL;
  if (!v) return NULL;
  armsim_error e = {{0}, {0}};
  if (armsim_params_set(self->p, k, v, &e)) return raise_error(&e);
  Py_RETURN_NONE;
}

/* --world: the pressures it names (a tuple; empty when none) */
static PyObject *Params_load_world(ParamsObject *self, PyObject *arg) {
  if (params_ok(self)) return NULL;
  const char *w = text_arg(arg, "scene");
  if (!w) return NULL;
  double p[ARMSIM_MAX_PRESSURES];
  int n = 0;
  armsim_error e = {{0}, {0}};
  if (armsim_params_load_world(self->p, w, p, &n, &e)) return raise_error(&e);
  if (n < 0 || n > ARMSIM_MAX_PRESSURES) n = 0;
  PyObject *t = PyTuple_New(n);
  for (int i = 0; t && i < n; i++) PyTuple_SET_ITEM(t, i, PyFloat_FromDouble(p[i]));
  return t;
}

static PyObject *take_text(char *s, const armsim_error *e) {
  if (!s) return raise_error(e);
  PyObject *r = PyUnicode_DecodeUTF8(s, (Py_ssize_t)strlen(s), "replace");
  armsim_free(s);
  return r;
}

static PyObject *Params_to_json(ParamsObject *self, PyObject *Py_UNUSED(ignored)) {
  if (params_ok(self)) return NULL;
  armsim_error e = {{0}, {0}};
  return take_text(armsim_params_to_json(self->p, &e), &e);
}

static PyObject *Params_copy(ParamsObject *self, PyObject *Py_UNUSED(ignored)) {
  if (params_ok(self)) return NULL;
  ParamsObject *c = PyObject_New(ParamsObject, &ParamsType);
  if (!c) return NULL;
  if (!(c->p = armsim_params_copy(self->p))) {
    Py_DECREF(c);
    return PyErr_NoMemory();
  }
  return (PyObject *)c;
}

static PyMethodDef Params_methods[] = {
    {"apply_json", (PyCFunction)Params_apply_json, METH_O, "armsim_params_apply_json(text)"},
    {"load_file", (PyCFunction)Params_load_file, METH_O, "armsim_params_load_file(path)"},
    {"load_world", (PyCFunction)Params_load_world, METH_O, "armsim_params_load_world(name or path) -> its pressures"},
    {"set", (PyCFunction)Params_set, METH_VARARGS, "armsim_params_set(key, value)"},
    {"set_arm", (PyCFunction)Params_set_arm, METH_O, "armsim_params_set_arm(kind)"},
    {"set_sections", (PyCFunction)Params_set_sections, METH_O, "armsim_params_set_sections(n)"},
    {"set_modules", (PyCFunction)Params_set_modules, METH_O, "armsim_params_set_modules(n)"},
    {"set_gravity", (PyCFunction)Params_set_gravity, METH_O, "armsim_params_set_gravity(on)"},
    {"to_json", (PyCFunction)Params_to_json, METH_NOARGS, "armsim_params_to_json() -> str"},
    {"copy", (PyCFunction)Params_copy, METH_NOARGS, "armsim_params_copy()"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject ParamsType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "armsim._armsim.Params",
    .tp_basicsize = sizeof(ParamsObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A parameter document (armsim_params): Params(preset=None).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Params_init,
    .tp_dealloc = (destructor)Params_dealloc,
    .tp_methods = Params_methods,
};

/* --- Model ---------------------------------------------------------------------- */

typedef struct {
  PyObject_HEAD armsim_model *m;
  int np, nc, ntip, ncol;
  double p_min, p_max, p_atm;
} ModelObject;

static PyTypeObject ModelType;

static int Model_init(ModelObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"params", NULL};
  ParamsObject *po;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "O!", kwlist, &ParamsType, &po)) return -1;
  if (params_ok(po)) return -1;
  if (self->m) {
    PyErr_SetString(PyExc_RuntimeError, "Model: already initialized");
    return -1;
  }
  /* the bending dampers' default may be searched (0.1-0.5 s for a long arm): on a copy
   * of the parameters, with the GIL released */
  armsim_params *copy = armsim_params_copy(po->p);
  if (!copy) {
    PyErr_NoMemory();
    return -1;
  }
  armsim_error e = {{0}, {0}};
  armsim_model *m;
  Py_BEGIN_ALLOW_THREADS
  m = armsim_model_create(copy, &e);
  Py_END_ALLOW_THREADS
  armsim_params_free(copy);
  if (!m) {
    raise_error(&e);
    return -1;
  }
  self->m = m;
  self->np = armsim_model_npressures(m);
  self->nc = armsim_model_ncoords(m);
  self->ntip = armsim_model_ntip(m);
  self->ncol = armsim_model_ncolumns(m);
  armsim_model_pressure_range(m, &self->p_min, &self->p_max, &self->p_atm);
  if (self->np < 1 || self->np > ARMSIM_MAX_PRESSURES || self->nc < 1 || self->nc > ARMSIM_MAX_COORDS ||
      (self->ntip != 2 && self->ntip != 3) || self->ncol < 1 || self->ncol > ARMSIM_MAX_COLUMNS) {
    PyErr_Format(PyExc_RuntimeError, "Model: the C API reports %d pressures, %d coordinates, %d tip components, %d columns",
                 self->np, self->nc, self->ntip, self->ncol);
    return -1;
  }
  return 0;
}

static void Model_dealloc(ModelObject *self) {
  armsim_model_free(self->m);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

static int model_ok(ModelObject *self) {
  if (self->m) return 0;
  PyErr_SetString(PyExc_RuntimeError, "Model: not initialized");
  return -1;
}

static PyObject *names_tuple(ModelObject *self, int n, const char *(*name)(const armsim_model *, int)) {
  PyObject *t = PyTuple_New(n);
  for (int i = 0; t && i < n; i++) {
    const char *s = name(self->m, i);
    PyObject *u = PyUnicode_FromString(s ? s : "");
    if (!u) {
      Py_DECREF(t);
      return NULL;
    }
    PyTuple_SET_ITEM(t, i, u);
  }
  return t;
}

static PyObject *Model_get_info(ModelObject *self, void *closure) {
  if (model_ok(self)) return NULL;
  const armsim_model *m = self->m;
  switch ((int)(intptr_t)closure) {
    case 0: return PyLong_FromLong(self->np);
    case 1: return PyLong_FromLong(self->nc);
    case 2: return PyLong_FromLong(armsim_model_nmodules(m));
    case 3: return PyLong_FromLong(armsim_model_nsections(m));
    case 4: return PyLong_FromLong(self->ntip);
    case 5: return names_tuple(self, self->np, armsim_model_pressure_name);
    case 6: return names_tuple(self, self->nc, armsim_model_coordinate_name);
    case 7: return names_tuple(self, self->nc, armsim_model_rate_name);
    case 8: return names_tuple(self, self->ncol, armsim_model_column);
    case 9: return Py_BuildValue("(ddd)", self->p_min, self->p_max, self->p_atm);
    case 10: return PyBool_FromLong(armsim_model_has_contact(m));
    case 11: {
      const int n = armsim_track_ncolumns(m);
      PyObject *t = PyTuple_New(n > 0 ? n : 0);
      for (int i = 0; t && i < n; i++) {
        char buf[64] = "";
        armsim_track_column(m, i, buf, (int)sizeof buf);
        PyObject *u = PyUnicode_FromString(buf);
        if (!u) {
          Py_DECREF(t);
          return NULL;
        }
        PyTuple_SET_ITEM(t, i, u);
      }
      return t;
    }
    default: Py_RETURN_NONE;
  }
}

static PyGetSetDef Model_getset[] = {
    {"npressures", (getter)Model_get_info, NULL, "armsim_model_npressures", (void *)0},
    {"ncoords", (getter)Model_get_info, NULL, "armsim_model_ncoords", (void *)1},
    {"nmodules", (getter)Model_get_info, NULL, "armsim_model_nmodules", (void *)2},
    {"nsections", (getter)Model_get_info, NULL, "armsim_model_nsections", (void *)3},
    {"ntip", (getter)Model_get_info, NULL, "armsim_model_ntip", (void *)4},
    {"pressure_names", (getter)Model_get_info, NULL, "the pressures' names", (void *)5},
    {"coordinate_names", (getter)Model_get_info, NULL, "the coordinates' names", (void *)6},
    {"rate_names", (getter)Model_get_info, NULL, "the rates' names", (void *)7},
    {"columns", (getter)Model_get_info, NULL, "the trajectory table's columns", (void *)8},
    {"pressure_range", (getter)Model_get_info, NULL, "(p_min, p_max, p_atm), kPa absolute", (void *)9},
    {"has_contact", (getter)Model_get_info, NULL, "armsim_model_has_contact", (void *)10},
    {"track_columns", (getter)Model_get_info, NULL, "armsim_track's columns", (void *)11},
    {NULL, NULL, NULL, NULL, NULL}};

/* the model's pressures as the CLI describes them in a refusal */
static void pressures_what(const ModelObject *self, char *buf, size_t n) {
  const char *a = armsim_model_pressure_name(self->m, 0), *b = armsim_model_pressure_name(self->m, self->np - 1);
  snprintf(buf, n, self->np == 2 ? "kPa, %s,%s" : "kPa, %s,...,%s: each section's actuators in turn", a ? a : "?",
           b ? b : "?");
}

static PyArrayObject *pressures_arg(ModelObject *self, PyObject *o, const char *field) {
  char what[128];
  pressures_what(self, what, sizeof what);
  return vec_arg(o, self->np, field, what);
}

static PyArrayObject *coords_arg(ModelObject *self, PyObject *o, const char *field) {
  return vec_arg(o, self->nc, field, "one per coordinate of q");
}

static PyObject *Model_params_json(ModelObject *self, PyObject *Py_UNUSED(ignored)) {
  if (model_ok(self)) return NULL;
  char *s = armsim_model_params_json(self->m);
  armsim_error e = {"", "the resolved document: out of memory"};
  return take_text(s, &e);
}

static PyObject *Model_rest_state(ModelObject *self, PyObject *Py_UNUSED(ignored)) {
  if (model_ok(self)) return NULL;
  PyObject *q = vec_new(self->nc);
  if (q) armsim_model_rest_state(self->m, PyArray_DATA((PyArrayObject *)q));
  return q;
}

static PyObject *Model_tip(ModelObject *self, PyObject *arg) {
  if (model_ok(self)) return NULL;
  PyArrayObject *q = coords_arg(self, arg, "q");
  if (!q) return NULL;
  PyObject *tip = vec_new(3);
  armsim_error e = {{0}, {0}};
  if (tip && armsim_model_tip(self->m, PyArray_DATA(q), PyArray_DATA((PyArrayObject *)tip), &e)) {
    Py_CLEAR(tip);
    raise_error(&e);
  }
  Py_DECREF(q);
  return tip;
}

/* equilibrium(p, q_start=None) -> (q, residual, iterations, continuation) */
static PyObject *Model_equilibrium(ModelObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"pressures", "q_start", NULL};
  PyObject *po, *qo = Py_None;
  if (model_ok(self) || !PyArg_ParseTupleAndKeywords(args, kw, "O|O", kwlist, &po, &qo)) return NULL;
  PyArrayObject *p = pressures_arg(self, po, "pressures"), *qs = NULL;
  if (!p) return NULL;
  if (qo != Py_None && !(qs = coords_arg(self, qo, "q_start"))) {
    Py_DECREF(p);
    return NULL;
  }
  PyObject *q = vec_new(self->nc), *r = NULL;
  if (q) {
    armsim_equilibrium_info info = {0, 0, 0};
    armsim_error e = {{0}, {0}};
    const double *pp = PyArray_DATA(p), *qq = qs ? PyArray_DATA(qs) : NULL;
    double *out = PyArray_DATA((PyArrayObject *)q);
    int rc;
    Py_BEGIN_ALLOW_THREADS
    rc = armsim_equilibrium(self->m, pp, self->np, qq, out, &info, &e);
    Py_END_ALLOW_THREADS
    if (rc) raise_error(&e);
    else r = Py_BuildValue("(Odii)", q, info.residual, info.iterations, info.continuation);
  }
  Py_XDECREF(q);
  Py_DECREF(p);
  Py_XDECREF(qs);
  return r;
}

/* a JSON-returning call on the pressures, GIL released */
static PyObject *pressures_json(ModelObject *self, PyObject *arg,
                                char *(*call)(const armsim_model *, const double *, int, armsim_error *)) {
  if (model_ok(self)) return NULL;
  PyArrayObject *p = pressures_arg(self, arg, "pressures");
  if (!p) return NULL;
  armsim_error e = {{0}, {0}};
  char *s;
  const double *pp = PyArray_DATA(p);
  Py_BEGIN_ALLOW_THREADS
  s = call(self->m, pp, self->np, &e);
  Py_END_ALLOW_THREADS
  Py_DECREF(p);
  return take_text(s, &e);
}

static PyObject *Model_equilibrium_json(ModelObject *self, PyObject *arg) {
  return pressures_json(self, arg, armsim_equilibrium_json);
}

static PyObject *Model_modes_json(ModelObject *self, PyObject *arg) {
  return pressures_json(self, arg, armsim_modes_json);
}

static PyObject *Model_inverse_tip_json(ModelObject *self, PyObject *arg) {
  if (model_ok(self)) return NULL;
  PyArrayObject *t = vec_arg(arg, 3, "tip", "x, y, z in m");
  if (!t) return NULL;
  armsim_error e = {{0}, {0}};
  char *s;
  const double *tt = PyArray_DATA(t);
  Py_BEGIN_ALLOW_THREADS
  s = armsim_inverse_tip_json(self->m, tt, &e);
  Py_END_ALLOW_THREADS
  Py_DECREF(t);
  return take_text(s, &e);
}

static PyObject *Model_inverse_section_json(ModelObject *self, PyObject *args) {
  PyObject *jo, *so, *ko, *fo;
  if (model_ok(self) || !PyArg_ParseTuple(args, "OOOO", &jo, &so, &ko, &fo)) return NULL;
  int j;
  double sv, kv, fv;
  if (int_arg(jo, "section", &j) || real_arg(so, "s", &sv) || real_arg(ko, "kappa", &kv) || real_arg(fo, "phi", &fv))
    return NULL;
  armsim_error e = {{0}, {0}};
  char *s;
  Py_BEGIN_ALLOW_THREADS
  s = armsim_inverse_section_json(self->m, j, sv, kv, fv, &e);
  Py_END_ALLOW_THREADS
  return take_text(s, &e);
}

static PyObject *Model_inverse_bend_json(ModelObject *self, PyObject *args) {
  PyObject *so, *to;
  if (model_ok(self) || !PyArg_ParseTuple(args, "OO", &so, &to)) return NULL;
  double sv, tv;
  if (real_arg(so, "s", &sv) || real_arg(to, "theta", &tv)) return NULL;
  armsim_error e = {{0}, {0}};
  char *s;
  Py_BEGIN_ALLOW_THREADS
  s = armsim_inverse_bend_json(self->m, sv, tv, &e);
  Py_END_ALLOW_THREADS
  return take_text(s, &e);
}

/* --- steady states of many pressure sets, on threads (random targets) ------------ */

typedef struct {
  const armsim_model *m;
  const double *p; /* n x np */
  double *tip;     /* n x 3 */
  unsigned char *ok;
  int np, from, to;
} TipsJob;

static void *tips_run(void *arg) {
  TipsJob *j = arg;
  double q[ARMSIM_MAX_COORDS]; /* ncoords <= ARMSIM_MAX_COORDS (checked at Model_init) */
  for (int i = j->from; i < j->to; i++) {
    armsim_error e;
    j->ok[i] = armsim_equilibrium(j->m, j->p + (size_t)i * j->np, j->np, NULL, q, NULL, &e) == 0 &&
               armsim_model_tip(j->m, q, j->tip + (size_t)i * 3, &e) == 0;
  }
  return NULL;
}

static int ncores(void) {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n < 1 ? 1 : n > 64 ? 64 : (int)n;
}

/* equilibrium_tips(pressures (n, np), threads=0) -> (tips (n, 3), ok (n,) bool): the
 * steady state's tip of each row, rows split over threads (0: one per core); a row
 * whose steady state fails has ok False (its tip 0) */
static PyObject *Model_equilibrium_tips(ModelObject *self, PyObject *args) {
  PyObject *po;
  int threads = 0;
  if (model_ok(self) || !PyArg_ParseTuple(args, "O|i", &po, &threads)) return NULL;
  const npy_intp n = PyArray_Check(po) && PyArray_NDIM((PyArrayObject *)po) == 2 ? PyArray_DIM((PyArrayObject *)po, 0)
                     : PySequence_Check(po) && !PyUnicode_Check(po)               ? PySequence_Size(po)
                                                                                  : -1;
  if (n < 0) {
    PyErr_Clear();
    PyErr_SetString(PyExc_TypeError, "pressures: expects an array of shape (n, npressures)");
    return NULL;
  }
  if (n == 0 || n > 1000000) return raise_fmt("pressures", "pressures: expects 1..1000000 rows, %zd given", (Py_ssize_t)n);
  char what[128];
  pressures_what(self, what, sizeof what);
  PyArrayObject *p = mat_arg(po, n, self->np, "pressures", what);
  if (!p) return NULL;
  npy_intp dims[2] = {n, 3};
  PyObject *tips = PyArray_ZEROS(2, dims, NPY_DOUBLE, 0), *ok = PyArray_ZEROS(1, dims, NPY_BOOL, 0);
  if (!tips || !ok) goto fail;
  if (threads <= 0) threads = ncores();
  if (threads > n) threads = (int)n;
  if (threads > 64) threads = 64;
  TipsJob jobs[64];
  pthread_t th[64];
  int started[64] = {0};
  for (int t = 0; t < threads; t++)
    jobs[t] = (TipsJob){self->m, PyArray_DATA(p), PyArray_DATA((PyArrayObject *)tips), PyArray_DATA((PyArrayObject *)ok),
                        self->np, (int)(n * t / threads), (int)(n * (t + 1) / threads)};
  Py_BEGIN_ALLOW_THREADS
  for (int t = 1; t < threads; t++) started[t] = pthread_create(&th[t], NULL, tips_run, &jobs[t]) == 0;
  for (int t = 1; t < threads; t++)
    if (!started[t]) tips_run(&jobs[t]); /* no thread to be had: this one does it */
  tips_run(&jobs[0]);
  for (int t = 1; t < threads; t++)
    if (started[t]) pthread_join(th[t], NULL);
  Py_END_ALLOW_THREADS
  Py_DECREF(p);
  return Py_BuildValue("(NN)", tips, ok);
fail:
  Py_XDECREF(tips);
  Py_XDECREF(ok);
  Py_DECREF(p);
  return NULL;
}

static PyMethodDef Model_methods[] = {
    {"params_json", (PyCFunction)Model_params_json, METH_NOARGS, "the resolved parameter document (str)"},
    {"rest_state", (PyCFunction)Model_rest_state, METH_NOARGS, "the straight rest state q"},
    {"tip", (PyCFunction)Model_tip, METH_O, "tip(q) -> (x, y, z) m"},
    {"equilibrium", (PyCFunction)(void (*)(void))Model_equilibrium, METH_VARARGS | METH_KEYWORDS,
     "equilibrium(pressures, q_start=None) -> (q, residual, iterations, continuation)"},
    {"equilibrium_json", (PyCFunction)Model_equilibrium_json, METH_O, "armsim_equilibrium_json(pressures) -> str"},
    {"modes_json", (PyCFunction)Model_modes_json, METH_O, "armsim_modes_json(pressures) -> str"},
    {"inverse_tip_json", (PyCFunction)Model_inverse_tip_json, METH_O, "armsim_inverse_tip_json(tip) -> str"},
    {"inverse_section_json", (PyCFunction)Model_inverse_section_json, METH_VARARGS,
     "armsim_inverse_section_json(section, s, kappa, phi_deg) -> str"},
    {"inverse_bend_json", (PyCFunction)Model_inverse_bend_json, METH_VARARGS,
     "armsim_inverse_bend_json(s, theta_deg) -> str"},
    {"equilibrium_tips", (PyCFunction)Model_equilibrium_tips, METH_VARARGS,
     "equilibrium_tips(pressures (n, np), threads=0) -> (tips (n, 3), ok (n,))"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject ModelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "armsim._armsim.Model",
    .tp_basicsize = sizeof(ModelObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A constant model (armsim_model): Model(params).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Model_init,
    .tp_dealloc = (destructor)Model_dealloc,
    .tp_methods = Model_methods,
    .tp_getset = Model_getset,
};

/* --- Data ----------------------------------------------------------------------- */

typedef struct {
  PyObject_HEAD armsim_data *d;
  ModelObject *model; /* kept alive as long as the data (the data reads it) */
  int busy;           /* a call runs with the GIL released, or a Batch steps it */
  int mark;           /* Batch_init's check for a data given twice */
} DataObject;

static PyTypeObject DataType;

static int Data_init(DataObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"model", NULL};
  ModelObject *mo;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "O!", kwlist, &ModelType, &mo)) return -1;
  if (model_ok(mo)) return -1;
  if (self->d) {
    PyErr_SetString(PyExc_RuntimeError, "Data: already initialized");
    return -1;
  }
  armsim_error e = {{0}, {0}};
  if (!(self->d = armsim_data_create(mo->m, &e))) {
    raise_error(&e);
    return -1;
  }
  Py_INCREF(mo);
  self->model = mo;
  return 0;
}

static void Data_dealloc(DataObject *self) {
  armsim_data_free(self->d);
  Py_XDECREF(self->model);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

/* the data may be used now (initialized, no other thread in it) */
static int data_ok(DataObject *self) {
  if (!self->d) {
    PyErr_SetString(PyExc_RuntimeError, "Data: not initialized");
    return -1;
  }
  if (self->busy) {
    PyErr_SetString(PyExc_RuntimeError, "Data: in use by another thread (give each thread its own Model or Data)");
    return -1;
  }
  return 0;
}

static PyObject *Data_set_pressures(DataObject *self, PyObject *arg) {
  if (data_ok(self)) return NULL;
  PyArrayObject *p = pressures_arg(self->model, arg, "pressures");
  if (!p) return NULL;
  armsim_error e = {{0}, {0}};
  const int rc = armsim_data_set_pressures(self->d, PyArray_DATA(p), self->model->np, &e);
  Py_DECREF(p);
  if (rc) return raise_error(&e);
  Py_RETURN_NONE;
}

static PyObject *Data_pressures(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  PyObject *p = vec_new(self->model->np);
  if (p) armsim_data_pressures(self->d, PyArray_DATA((PyArrayObject *)p));
  return p;
}

static PyObject *Data_pressures_cmd(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  PyObject *p = vec_new(self->model->np);
  if (p) armsim_data_pressures_cmd(self->d, PyArray_DATA((PyArrayObject *)p));
  return p;
}

static PyObject *Data_set_state(DataObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"q", "qd", NULL};
  PyObject *qo = Py_None, *qdo = Py_None;
  if (data_ok(self) || !PyArg_ParseTupleAndKeywords(args, kw, "|OO", kwlist, &qo, &qdo)) return NULL;
  PyArrayObject *q = NULL, *qd = NULL;
  if (qo != Py_None && !(q = coords_arg(self->model, qo, "q0"))) return NULL;
  if (qdo != Py_None && !(qd = coords_arg(self->model, qdo, "qd0"))) {
    Py_XDECREF(q);
    return NULL;
  }
  armsim_error e = {{0}, {0}};
  const int rc = armsim_data_set_state(self->d, q ? PyArray_DATA(q) : NULL, qd ? PyArray_DATA(qd) : NULL, &e);
  Py_XDECREF(q);
  Py_XDECREF(qd);
  if (rc) return raise_error(&e);
  Py_RETURN_NONE;
}

static PyObject *Data_state(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  PyObject *q = vec_new(self->model->nc), *qd = vec_new(self->model->nc);
  if (!q || !qd) {
    Py_XDECREF(q);
    Py_XDECREF(qd);
    return NULL;
  }
  armsim_data_state(self->d, PyArray_DATA((PyArrayObject *)q), PyArray_DATA((PyArrayObject *)qd));
  return Py_BuildValue("(NN)", q, qd);
}

static PyObject *Data_time(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  return PyFloat_FromDouble(armsim_data_time(self->d));
}

static PyObject *Data_tip(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  PyObject *t = vec_new(3);
  if (t) armsim_data_tip(self->d, PyArray_DATA((PyArrayObject *)t));
  return t;
}

static PyObject *Data_row(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  PyObject *r = vec_new(self->model->ncol);
  if (r) armsim_data_row(self->d, PyArray_DATA((PyArrayObject *)r));
  return r;
}

static PyObject *Data_stats(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  long s = 0, r = 0, j = 0;
  armsim_data_stats(self->d, &s, &r, &j);
  return Py_BuildValue("(lll)", s, r, j);
}

static PyObject *Data_energy(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  double en = 0, dis = 0;
  armsim_data_energy(self->d, &en, &dis);
  return Py_BuildValue("(dd)", en, dis);
}

static PyObject *Data_reset(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  armsim_data_reset(self->d);
  Py_RETURN_NONE;
}

static PyObject *Data_set_tolerances(DataObject *self, PyObject *args) {
  PyObject *ro, *ao;
  double r, a;
  if (data_ok(self) || !PyArg_ParseTuple(args, "OO", &ro, &ao) || real_arg(ro, "rtol", &r) || real_arg(ao, "atol", &a))
    return NULL;
  armsim_error e = {{0}, {0}};
  if (armsim_data_set_tolerances(self->d, r, a, &e)) return raise_error(&e);
  Py_RETURN_NONE;
}

/* step(dt) / integrate(t_end): GIL released, the data marked busy */
static PyObject *data_advance(DataObject *self, PyObject *arg, int (*call)(armsim_data *, double, armsim_error *),
                              const char *field) {
  double t;
  if (data_ok(self) || real_arg(arg, field, &t)) return NULL;
  armsim_error e = {{0}, {0}};
  int rc;
  self->busy = 1;
  Py_BEGIN_ALLOW_THREADS
  rc = call(self->d, t, &e);
  Py_END_ALLOW_THREADS
  self->busy = 0;
  if (rc) return raise_error(&e);
  Py_RETURN_NONE;
}

static PyObject *Data_step(DataObject *self, PyObject *arg) { return data_advance(self, arg, armsim_step, "dt"); }
static PyObject *Data_integrate(DataObject *self, PyObject *arg) {
  return data_advance(self, arg, armsim_integrate, "t_end");
}

/* the reaching task's observation: q, qd, the tip (x, z for an arm in its plane; x, y, z
 * otherwise), the target (as many); and the tip's distance to the target (3-D, m) */
static double observe(const ModelObject *mo, armsim_data *d, const double *target, double *obs) {
  const int nc = mo->nc;
  double tip[3];
  armsim_data_state(d, obs, obs + nc);
  armsim_data_tip(d, tip);
  double *o = obs + 2 * nc, t3[3];
  if (mo->ntip == 2) {
    o[0] = tip[0], o[1] = tip[2], o[2] = target[0], o[3] = target[1];
    t3[0] = target[0], t3[1] = 0, t3[2] = target[1];
  } else {
    for (int k = 0; k < 3; k++) o[k] = tip[k], o[3 + k] = target[k], t3[k] = target[k];
  }
  const double dx = tip[0] - t3[0], dy = tip[1] - t3[1], dz = tip[2] - t3[2];
  return sqrt(dx * dx + dy * dy + dz * dz);
}

/* clip an action into [p_min, p_max] (pressures the C API refuses outside it) */
static void clip(const ModelObject *mo, const double *a, double *p) {
  for (int i = 0; i < mo->np; i++) p[i] = a[i] < mo->p_min ? mo->p_min : a[i] > mo->p_max ? mo->p_max : a[i];
}

/* reach_step(action, dt, target, obs) -> distance: the environment's step in one call
 * (Env.step's Python side does the rest): the action clipped to the working range and
 * set, a step of dt, then obs (2 ncoords + 2 ntip) filled; the tip's distance to the
 * target returned */
static PyObject *Data_reach_step(DataObject *self, PyObject *args) {
  PyObject *ao, *dto, *to, *oo;
  double dt;
  if (data_ok(self) || !PyArg_ParseTuple(args, "OOOO", &ao, &dto, &to, &oo) || real_arg(dto, "dt", &dt)) return NULL;
  ModelObject *mo = self->model;
  if (out_arg(oo, 2 * mo->nc + 2 * mo->ntip, 0, "obs")) return NULL;
  PyArrayObject *a = pressures_arg(mo, ao, "action");
  if (!a) return NULL;
  PyArrayObject *t = vec_arg(to, mo->ntip, "target", "the tip's components, m");
  if (!t) {
    Py_DECREF(a);
    return NULL;
  }
  double p[ARMSIM_MAX_PRESSURES], dist = 0;
  clip(mo, PyArray_DATA(a), p);
  armsim_error e = {{0}, {0}};
  int rc = armsim_data_set_pressures(self->d, p, mo->np, &e);
  if (rc == 0) {
    self->busy = 1;
    Py_BEGIN_ALLOW_THREADS
    rc = armsim_step(self->d, dt, &e);
    if (rc == 0) dist = observe(mo, self->d, PyArray_DATA(t), PyArray_DATA((PyArrayObject *)oo));
    Py_END_ALLOW_THREADS
    self->busy = 0;
  }
  Py_DECREF(a);
  Py_DECREF(t);
  if (rc) return raise_error(&e);
  return PyFloat_FromDouble(dist);
}

/* observe(target, obs) -> distance, without stepping (after a reset) */
static PyObject *Data_observe(DataObject *self, PyObject *args) {
  PyObject *to, *oo;
  if (data_ok(self) || !PyArg_ParseTuple(args, "OO", &to, &oo)) return NULL;
  ModelObject *mo = self->model;
  if (out_arg(oo, 2 * mo->nc + 2 * mo->ntip, 0, "obs")) return NULL;
  PyArrayObject *t = vec_arg(to, mo->ntip, "target", "the tip's components, m");
  if (!t) return NULL;
  const double dist = observe(mo, self->d, PyArray_DATA(t), PyArray_DATA((PyArrayObject *)oo));
  Py_DECREF(t);
  return PyFloat_FromDouble(dist);
}

/* _time_steps(actions (n, np), dt) -> seconds: set each row's pressures and step dt, n
 * times, in C alone (the benchmark's measure of the C call without Python's share) */
static PyObject *Data_time_steps(DataObject *self, PyObject *args) {
  PyObject *ao, *dto;
  double dt;
  if (data_ok(self) || !PyArg_ParseTuple(args, "OO", &ao, &dto) || real_arg(dto, "dt", &dt)) return NULL;
  if (!PyArray_Check(ao) || PyArray_NDIM((PyArrayObject *)ao) != 2) {
    PyErr_SetString(PyExc_TypeError, "actions: expects an array of shape (n, npressures)");
    return NULL;
  }
  const npy_intp n = PyArray_DIM((PyArrayObject *)ao, 0);
  char what[128];
  pressures_what(self->model, what, sizeof what);
  PyArrayObject *a = mat_arg(ao, n, self->model->np, "actions", what);
  if (!a) return NULL;
  const double *av = PyArray_DATA(a);
  const int np = self->model->np;
  armsim_error e = {{0}, {0}};
  int rc = 0;
  struct timespec t0, t1;
  self->busy = 1;
  Py_BEGIN_ALLOW_THREADS
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (npy_intp i = 0; i < n && rc == 0; i++)
    rc = armsim_data_set_pressures(self->d, av + (size_t)i * np, np, &e) || armsim_step(self->d, dt, &e);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  Py_END_ALLOW_THREADS
  self->busy = 0;
  Py_DECREF(a);
  if (rc) return raise_error(&e);
  return PyFloat_FromDouble((double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
}

static void free_capsule(PyObject *cap) { armsim_free(PyCapsule_GetPointer(cap, "armsim.rows")); }

/* simulate(t_end, dt, schedule_csv=None) -> rows (nrows, ncolumns): armsim_simulate's
 * own buffer, no copy (freed with armsim_free when the array goes) */
static PyObject *Data_simulate(DataObject *self, PyObject *args) {
  PyObject *to, *dto, *so = Py_None;
  double t_end, dt;
  if (data_ok(self) || !PyArg_ParseTuple(args, "OO|O", &to, &dto, &so) || real_arg(to, "t_end", &t_end) ||
      real_arg(dto, "dt", &dt))
    return NULL;
  const char *sched = NULL;
  if (so != Py_None && !(sched = text_arg(so, "schedule"))) return NULL;
  /* the text is read while the GIL is released: hold the str */
  Py_INCREF(so);
  double *rows = NULL;
  long nrows = 0;
  armsim_error e = {{0}, {0}};
  int rc;
  self->busy = 1;
  Py_BEGIN_ALLOW_THREADS
  rc = armsim_simulate(self->d, t_end, dt, sched, &rows, &nrows, &e);
  Py_END_ALLOW_THREADS
  self->busy = 0;
  Py_DECREF(so);
  if (rc) {
    armsim_free(rows);
    return raise_error(&e);
  }
  npy_intp dims[2] = {nrows, self->model->ncol};
  if (nrows < 0 || (nrows > 0 && !rows)) {
    armsim_free(rows);
    PyErr_SetString(PyExc_RuntimeError, "simulate: the C API returned no rows");
    return NULL;
  }
  if (nrows == 0) {
    armsim_free(rows);
    return PyArray_ZEROS(2, dims, NPY_DOUBLE, 0);
  }
  PyObject *cap = PyCapsule_New(rows, "armsim.rows", free_capsule);
  if (!cap) {
    armsim_free(rows);
    return NULL;
  }
  PyObject *a = PyArray_SimpleNewFromData(2, dims, NPY_DOUBLE, rows);
  if (!a || PyArray_SetBaseObject((PyArrayObject *)a, cap)) {
    Py_XDECREF(a);
    Py_DECREF(cap);
    return NULL;
  }
  return a;
}

/* --- track: a closed loop (include/armsim/control.h) ----------------------------- */

/* A Python law behind armsim_controller_fn: the trampoline takes the GIL (the loop runs
 * without it), calls law(t, q, qd, tip, p) on new arrays (copies: the law may keep
 * them), and checks the return as np finite numbers. A Python exception (the law's own,
 * or the return refused) is kept here, the run stopped (nonzero), and raised again by
 * Data_track once the loop has ended. */
typedef struct {
  PyObject *law;
  int np, nc;
  PyObject *type, *value, *tb; /* the exception that stopped the run */
  double t_fail;
} PyLaw;

static PyObject *vec_of(const double *v, npy_intp n) {
  PyObject *a = vec_new(n);
  if (a) memcpy(PyArray_DATA((PyArrayObject *)a), v, sizeof(double) * (size_t)n);
  return a;
}

static int py_law(void *ctx, double t, const double *q, const double *qd, const double *tip, const double *p,
                  double *p_cmd) {
  PyLaw *l = ctx;
  PyGILState_STATE g = PyGILState_Ensure();
  int rc = 1;
  PyObject *aq = vec_of(q, l->nc), *aqd = vec_of(qd, l->nc), *at = vec_of(tip, 3), *ap = vec_of(p, l->np);
  PyObject *r = aq && aqd && at && ap ? PyObject_CallFunction(l->law, "dOOOO", t, aq, aqd, at, ap) : NULL;
  if (r) {
    PyArrayObject *a = vec_arg(r, l->np, "controller", "the law's commanded pressures, kPa");
    if (a) {
      memcpy(p_cmd, PyArray_DATA(a), sizeof(double) * (size_t)l->np);
      Py_DECREF(a);
      rc = 0;
    }
  }
  Py_XDECREF(r);
  Py_XDECREF(aq);
  Py_XDECREF(aqd);
  Py_XDECREF(at);
  Py_XDECREF(ap);
  if (rc) {
    if (!PyErr_Occurred()) PyErr_SetString(PyExc_RuntimeError, "controller: failed without an exception");
    PyErr_Fetch(&l->type, &l->value, &l->tb);
    l->t_fail = t;
  }
  PyGILState_Release(g);
  return rc;
}

/* an optional real argument: None keeps *out */
static int opt_real(PyObject *o, const char *field, double *out) { return o == Py_None ? 0 : real_arg(o, field, out); }

/* track(path_csv, controller, control_rate, sensor_noise, sensor_delay, seed, kp, ki,
 * dt, rtol, atol, c_law=None) -> (rows (nrows, track_ncolumns), (rms, max, final,
 * settled, ticks)). controller: "tip" | "shape" (the built-in law) or a callable (the
 * law); c_law: the address of a C armsim_controller_fn (the package takes it from a
 * ctypes function pointer, never from a bare number), which then replaces the law with
 * a NULL ctx. None for a number keeps armsim_track_options_default's. The GIL is
 * released around the loop; a Python law takes it back at each tick. */
static PyObject *Data_track(DataObject *self, PyObject *args) {
  PyObject *po, *co, *rate_o, *noise_o, *delay_o, *seed_o, *kp_o, *ki_o, *dt_o, *rtol_o, *atol_o, *cl_o = Py_None;
  if (data_ok(self) || !PyArg_ParseTuple(args, "OOOOOOOOOOO|O", &po, &co, &rate_o, &noise_o, &delay_o, &seed_o, &kp_o,
                                         &ki_o, &dt_o, &rtol_o, &atol_o, &cl_o))
    return NULL;
  const char *path = text_arg(po, "path");
  if (!path) return NULL;
  armsim_track_options o;
  armsim_track_options_default(&o);
  if (opt_real(rate_o, "control_rate", &o.control_rate_hz) || opt_real(noise_o, "sensor_noise", &o.sensor_noise_m) ||
      opt_real(delay_o, "sensor_delay", &o.sensor_delay_s) || opt_real(kp_o, "kp", &o.kp) ||
      opt_real(ki_o, "ki", &o.ki) || opt_real(dt_o, "dt", &o.dt_s) || opt_real(rtol_o, "rtol", &o.rtol) ||
      opt_real(atol_o, "atol", &o.atol))
    return NULL;
  if (seed_o != Py_None) {
    if (PyBool_Check(seed_o) || !PyIndex_Check(seed_o)) {
      PyErr_Format(PyExc_TypeError, "seed: expects a whole number, not %.100s", Py_TYPE(seed_o)->tp_name);
      return NULL;
    }
    PyObject *i = PyNumber_Index(seed_o);
    if (!i) return NULL;
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(i, &overflow);
    Py_DECREF(i);
    if (v == -1 && PyErr_Occurred()) return NULL;
    if (overflow) return raise_fmt("seed", "seed: a number beyond 0..4294967295");
    if (v < 0 || v > 4294967295LL) return raise_fmt("seed", "seed: %lld is outside 0..4294967295", v);
    o.seed = (unsigned long)v;
  }
  PyLaw law = {NULL, self->model->np, self->model->nc, NULL, NULL, NULL, 0};
  if (cl_o != Py_None) {
    void *addr = PyLong_AsVoidPtr(cl_o);
    if (!addr) {
      if (!PyErr_Occurred()) raise_fmt("controller", "controller: a NULL C function");
      return NULL;
    }
    o.fn = (armsim_controller_fn)(uintptr_t)addr; /* an object pointer to a function one: through an integer */
    o.ctx = NULL;
  } else if (PyUnicode_Check(co)) {
    if (!(o.controller = text_arg(co, "controller"))) return NULL;
  } else if (PyCallable_Check(co)) {
    law.law = co;
    o.fn = py_law;
    o.ctx = &law;
  } else {
    PyErr_Format(PyExc_TypeError, "controller: expects \"tip\", \"shape\" or a callable law(t, q, qd, tip, p), not %.100s",
                 Py_TYPE(co)->tp_name);
    return NULL;
  }
  /* the text and the law are read while the GIL is released: hold them */
  Py_INCREF(po);
  Py_INCREF(co);
  double *rows = NULL;
  long nrows = 0;
  armsim_track_result res;
  memset(&res, 0, sizeof res);
  armsim_error e = {{0}, {0}};
  int rc;
  self->busy = 1;
  Py_BEGIN_ALLOW_THREADS
  rc = armsim_track(self->d, path, &o, &rows, &nrows, &res, &e);
  Py_END_ALLOW_THREADS
  self->busy = 0;
  Py_DECREF(po);
  Py_DECREF(co);
  if (law.type) { /* the law's exception, as it was raised; rc is -1 with it */
    armsim_free(rows);
    PyErr_Restore(law.type, law.value, law.tb);
#if PY_VERSION_HEX >= 0x030B0000
    PyObject *t, *v, *tb;
    PyErr_Fetch(&t, &v, &tb);
    PyErr_NormalizeException(&t, &v, &tb);
    if (tb) PyException_SetTraceback(v, tb);
    char note[128];
    snprintf(note, sizeof note, "raised in the controller at t = %g s: the run stopped there", law.t_fail);
    PyObject *r = v ? PyObject_CallMethod(v, "add_note", "s", note) : NULL;
    if (!r) PyErr_Clear();
    Py_XDECREF(r);
    PyErr_Restore(t, v, tb);
#endif
    return NULL;
  }
  if (rc) {
    armsim_free(rows);
    return raise_error(&e);
  }
  const int nc = armsim_track_ncolumns(self->model->m);
  npy_intp dims[2] = {nrows, nc};
  PyObject *a;
  if (nrows <= 0 || !rows) {
    armsim_free(rows);
    dims[0] = 0;
    a = PyArray_ZEROS(2, dims, NPY_DOUBLE, 0);
  } else {
    PyObject *cap = PyCapsule_New(rows, "armsim.rows", free_capsule);
    if (!cap) {
      armsim_free(rows);
      return NULL;
    }
    a = PyArray_SimpleNewFromData(2, dims, NPY_DOUBLE, rows);
    if (!a || PyArray_SetBaseObject((PyArrayObject *)a, cap)) {
      Py_XDECREF(a);
      Py_DECREF(cap);
      return NULL;
    }
  }
  if (!a) return NULL;
  return Py_BuildValue("(N(ddddl))", a, res.rms_error_m, res.max_error_m, res.final_error_m, res.rms_error_settled_m,
                       res.ticks);
}

static PyObject *Data_json_call(DataObject *self, PyObject *arg, int (*call)(armsim_data *, const char *, armsim_error *),
                                const char *field) {
  if (data_ok(self)) return NULL;
  const char *s = text_arg(arg, field);
  if (!s) return NULL;
  armsim_error e = {{0}, {0}};
  if (call(self->d, s, &e)) return raise_error(&e);
  Py_RETURN_NONE;
}

static PyObject *Data_set_loads_json(DataObject *self, PyObject *arg) {
  return Data_json_call(self, arg, armsim_data_set_loads_json, "loads");
}
static PyObject *Data_set_obstacles_json(DataObject *self, PyObject *arg) {
  return Data_json_call(self, arg, armsim_data_set_obstacles_json, "obstacles");
}

static PyObject *Data_world_json(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  armsim_error e = {"", "the data's world: out of memory"};
  return take_text(armsim_data_world_json(self->d), &e);
}

static PyObject *Data_object_poses(DataObject *self, PyObject *Py_UNUSED(ignored)) {
  if (data_ok(self)) return NULL;
  const int n = armsim_data_object_poses(self->d, NULL);
  npy_intp dims[2] = {n > 0 ? n : 0, 7};
  PyObject *a = PyArray_ZEROS(2, dims, NPY_DOUBLE, 0);
  if (a && n > 0) armsim_data_object_poses(self->d, PyArray_DATA((PyArrayObject *)a));
  return a;
}

static PyObject *Data_get_model(DataObject *self, void *Py_UNUSED(closure)) {
  if (!self->model) Py_RETURN_NONE;
  Py_INCREF(self->model);
  return (PyObject *)self->model;
}

static PyGetSetDef Data_getset[] = {{"model", (getter)Data_get_model, NULL, "the Model the data runs", NULL},
                                    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef Data_methods[] = {
    {"set_pressures", (PyCFunction)Data_set_pressures, METH_O, "armsim_data_set_pressures(p)"},
    {"pressures", (PyCFunction)Data_pressures, METH_NOARGS, "the chambers' pressures now (kPa)"},
    {"pressures_cmd", (PyCFunction)Data_pressures_cmd, METH_NOARGS, "the commanded pressures (kPa)"},
    {"set_state", (PyCFunction)(void (*)(void))Data_set_state, METH_VARARGS | METH_KEYWORDS,
     "armsim_data_set_state(q=None, qd=None)"},
    {"state", (PyCFunction)Data_state, METH_NOARGS, "(q, qd), new arrays"},
    {"time", (PyCFunction)Data_time, METH_NOARGS, "the data's time, s"},
    {"tip", (PyCFunction)Data_tip, METH_NOARGS, "the tip, (x, y, z) m"},
    {"row", (PyCFunction)Data_row, METH_NOARGS, "the state as one row of the trajectory table"},
    {"stats", (PyCFunction)Data_stats, METH_NOARGS, "(steps, rhs_evals, jac_evals) since the last restart"},
    {"energy", (PyCFunction)Data_energy, METH_NOARGS, "(energy, dissipated), J"},
    {"reset", (PyCFunction)Data_reset, METH_NOARGS, "armsim_data_reset"},
    {"set_tolerances", (PyCFunction)Data_set_tolerances, METH_VARARGS, "armsim_data_set_tolerances(rtol, atol)"},
    {"step", (PyCFunction)Data_step, METH_O, "armsim_step(dt)"},
    {"integrate", (PyCFunction)Data_integrate, METH_O, "armsim_integrate(t_end)"},
    {"reach_step", (PyCFunction)Data_reach_step, METH_VARARGS, "reach_step(action, dt, target, obs) -> distance"},
    {"observe", (PyCFunction)Data_observe, METH_VARARGS, "observe(target, obs) -> distance"},
    {"_time_steps", (PyCFunction)Data_time_steps, METH_VARARGS,
     "_time_steps(actions (n, np), dt) -> s: n set_pressures + step in C alone (benchmarks)"},
    {"simulate", (PyCFunction)Data_simulate, METH_VARARGS, "armsim_simulate(t_end, dt, schedule_csv=None) -> rows"},
    {"track", (PyCFunction)Data_track, METH_VARARGS,
     "armsim_track(path_csv, controller, control_rate, sensor_noise, sensor_delay, seed, kp, ki, dt, rtol, atol, "
     "c_law=None) -> (rows, (rms, max, final, settled, ticks))"},
    {"set_loads_json", (PyCFunction)Data_set_loads_json, METH_O, "armsim_data_set_loads_json(text)"},
    {"set_obstacles_json", (PyCFunction)Data_set_obstacles_json, METH_O, "armsim_data_set_obstacles_json(text)"},
    {"world_json", (PyCFunction)Data_world_json, METH_NOARGS, "armsim_data_world_json() -> str"},
    {"object_poses", (PyCFunction)Data_object_poses, METH_NOARGS, "the free objects' poses, (n, 7)"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject DataType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "armsim._armsim.Data",
    .tp_basicsize = sizeof(DataObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "One run's mutable data (armsim_data): Data(model).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Data_init,
    .tp_dealloc = (destructor)Data_dealloc,
    .tp_methods = Data_methods,
    .tp_getset = Data_getset,
};

/* --- Batch: n data of one model stepped together (VecEnv) ------------------------ */

typedef struct {
  PyObject_HEAD PyObject *list; /* the DataObjects, kept alive */
  ModelObject *model;
  armsim_data **d;              /* n pointers, made once */
  double *p;                    /* n x np: the clipped actions (scratch, made once) */
  armsim_error *errs;           /* n */
  int n, busy;
} BatchObject;

static int Batch_init(BatchObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"data", NULL};
  PyObject *seq;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "O", kwlist, &seq)) return -1;
  if (self->d) {
    PyErr_SetString(PyExc_RuntimeError, "Batch: already initialized");
    return -1;
  }
  PyObject *list = PySequence_List(seq);
  if (!list) return -1;
  const Py_ssize_t n = PyList_GET_SIZE(list);
  if (n < 1 || n > 100000) {
    Py_DECREF(list);
    raise_fmt("n", "n: %zd environments; 1..100000", n);
    return -1;
  }
  ModelObject *mo = NULL;
  for (Py_ssize_t i = 0; i < n; i++) {
    PyObject *it = PyList_GET_ITEM(list, i);
    if (!PyObject_TypeCheck(it, &DataType) || !((DataObject *)it)->d) {
      Py_DECREF(list);
      PyErr_SetString(PyExc_TypeError, "Batch: expects a sequence of initialized Data");
      return -1;
    }
    if (!mo) mo = ((DataObject *)it)->model;
    if (((DataObject *)it)->model != mo) {
      Py_DECREF(list);
      PyErr_SetString(PyExc_ValueError, "Batch: every Data must run the same Model");
      return -1;
    }
  }
  /* a data given twice would be stepped by two threads at once: marked in one pass */
  Py_ssize_t twice = -1;
  for (Py_ssize_t i = 0; i < n && twice < 0; i++) {
    DataObject *it = (DataObject *)PyList_GET_ITEM(list, i);
    if (it->mark) twice = i;
    it->mark = 1;
  }
  for (Py_ssize_t i = 0; i < n; i++) ((DataObject *)PyList_GET_ITEM(list, i))->mark = 0;
  if (twice >= 0) {
    Py_DECREF(list);
    PyErr_Format(PyExc_ValueError, "Batch: Data %zd appears twice (it would be stepped by two threads)", twice);
    return -1;
  }
  self->d = calloc((size_t)n, sizeof *self->d);
  self->p = calloc((size_t)n * (size_t)mo->np, sizeof *self->p);
  self->errs = calloc((size_t)n, sizeof *self->errs);
  if (!self->d || !self->p || !self->errs) {
    Py_DECREF(list);
    PyErr_NoMemory();
    return -1;
  }
  for (Py_ssize_t i = 0; i < n; i++) self->d[i] = ((DataObject *)PyList_GET_ITEM(list, i))->d;
  self->list = list;
  self->n = (int)n;
  Py_INCREF(mo);
  self->model = mo;
  return 0;
}

static void Batch_dealloc(BatchObject *self) {
  free(self->d);
  free(self->p);
  free(self->errs);
  Py_XDECREF(self->list);
  Py_XDECREF(self->model);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

/* mark every data busy (all or none) */
static int batch_enter(BatchObject *self) {
  if (!self->d) {
    PyErr_SetString(PyExc_RuntimeError, "Batch: not initialized");
    return -1;
  }
  if (self->busy) {
    PyErr_SetString(PyExc_RuntimeError, "Batch: in use by another thread");
    return -1;
  }
  for (int i = 0; i < self->n; i++)
    if (((DataObject *)PyList_GET_ITEM(self->list, i))->busy) {
      PyErr_Format(PyExc_RuntimeError, "Batch: Data %d is in use by another thread", i);
      return -1;
    }
  self->busy = 1;
  for (int i = 0; i < self->n; i++) ((DataObject *)PyList_GET_ITEM(self->list, i))->busy = 1;
  return 0;
}

static void batch_leave(BatchObject *self) {
  for (int i = 0; i < self->n; i++) ((DataObject *)PyList_GET_ITEM(self->list, i))->busy = 0;
  self->busy = 0;
}

/* the failures as a tuple of (index, field, message); empty when every one stepped */
static PyObject *batch_failures(BatchObject *self, int failed) {
  PyObject *t = PyTuple_New(failed > 0 ? failed : 0);
  int k = 0;
  for (int i = 0; t && i < self->n && k < failed; i++) {
    if (!self->errs[i].message[0] && !self->errs[i].field[0]) continue;
    PyObject *msg = PyUnicode_DecodeUTF8(self->errs[i].message, (Py_ssize_t)strlen(self->errs[i].message), "replace");
    PyObject *fld = PyUnicode_DecodeUTF8(self->errs[i].field, (Py_ssize_t)strlen(self->errs[i].field), "replace");
    PyObject *item = msg && fld ? Py_BuildValue("(iOO)", i, fld, msg) : NULL;
    Py_XDECREF(msg);
    Py_XDECREF(fld);
    if (!item) {
      Py_DECREF(t);
      return NULL;
    }
    PyTuple_SET_ITEM(t, k++, item);
  }
  /* a failure without a message still counts */
  for (; t && k < failed; k++) PyTuple_SET_ITEM(t, k, Py_BuildValue("(iss)", -1, "", "step failed (no message)"));
  return t;
}

/* reach_step(actions (n, np), dt, threads, targets (n, ntip), obs (n, k), dist (n,))
 * -> failures: every action clipped into the working range, the n data stepped by dt on
 * `threads` threads (armsim_step_many), each one's observation and distance written */
static PyObject *Batch_reach_step(BatchObject *self, PyObject *args) {
  PyObject *ao, *dto, *to, *oo, *dio;
  int threads;
  double dt;
  if (!PyArg_ParseTuple(args, "OOiOOO", &ao, &dto, &threads, &to, &oo, &dio) || real_arg(dto, "dt", &dt)) return NULL;
  if (!self->d) {
    PyErr_SetString(PyExc_RuntimeError, "Batch: not initialized");
    return NULL;
  }
  ModelObject *mo = self->model;
  const int n = self->n, k = 2 * mo->nc + 2 * mo->ntip;
  if (out_arg(oo, n, k, "obs") || out_arg(dio, n, 0, "distances")) return NULL;
  char what[128];
  pressures_what(mo, what, sizeof what);
  PyArrayObject *a = mat_arg(ao, n, mo->np, "actions", what);
  if (!a) return NULL;
  PyArrayObject *t = mat_arg(to, n, mo->ntip, "targets", "the tip's components, m");
  if (!t || batch_enter(self)) {
    Py_DECREF(a);
    Py_XDECREF(t);
    return NULL;
  }
  const double *av = PyArray_DATA(a), *tv = PyArray_DATA(t);
  double *ov = PyArray_DATA((PyArrayObject *)oo), *dv = PyArray_DATA((PyArrayObject *)dio);
  int failed;
  Py_BEGIN_ALLOW_THREADS
  for (int i = 0; i < n; i++) clip(mo, av + (size_t)i * mo->np, self->p + (size_t)i * mo->np);
  for (int i = 0; i < n; i++) self->errs[i].field[0] = self->errs[i].message[0] = '\0';
  failed = armsim_step_many(self->d, n, self->p, dt, threads, self->errs);
  for (int i = 0; i < n; i++) dv[i] = observe(mo, self->d[i], tv + (size_t)i * mo->ntip, ov + (size_t)i * k);
  Py_END_ALLOW_THREADS
  batch_leave(self);
  Py_DECREF(a);
  Py_DECREF(t);
  if (failed < 0) return raise_fmt("dt", "step_many: refused (%s)", self->errs[0].message);
  return batch_failures(self, failed);
}

/* step(pressures (n, np) or None, dt, threads=0) -> failures: armsim_step_many as it is */
static PyObject *Batch_step(BatchObject *self, PyObject *args) {
  PyObject *po, *dto;
  int threads = 0;
  double dt;
  if (!PyArg_ParseTuple(args, "OO|i", &po, &dto, &threads) || real_arg(dto, "dt", &dt)) return NULL;
  if (!self->d) {
    PyErr_SetString(PyExc_RuntimeError, "Batch: not initialized");
    return NULL;
  }
  ModelObject *mo = self->model;
  PyArrayObject *a = NULL;
  if (po != Py_None) {
    char what[128];
    pressures_what(mo, what, sizeof what);
    if (!(a = mat_arg(po, self->n, mo->np, "pressures", what))) return NULL;
  }
  if (batch_enter(self)) {
    Py_XDECREF(a);
    return NULL;
  }
  const double *pv = a ? PyArray_DATA(a) : NULL;
  const int n = self->n;
  int failed;
  Py_BEGIN_ALLOW_THREADS
  for (int i = 0; i < n; i++) self->errs[i].field[0] = self->errs[i].message[0] = '\0';
  failed = armsim_step_many(self->d, n, pv, dt, threads, self->errs);
  Py_END_ALLOW_THREADS
  batch_leave(self);
  Py_XDECREF(a);
  if (failed < 0) return raise_fmt("dt", "step_many: refused (%s)", self->errs[0].message);
  return batch_failures(self, failed);
}

static PyObject *Batch_len(BatchObject *self, PyObject *Py_UNUSED(ignored)) { return PyLong_FromLong(self->n); }

static PyMethodDef Batch_methods[] = {
    {"reach_step", (PyCFunction)Batch_reach_step, METH_VARARGS,
     "reach_step(actions, dt, threads, targets, obs, distances) -> failures"},
    {"step", (PyCFunction)Batch_step, METH_VARARGS, "step(pressures or None, dt, threads=0) -> failures"},
    {"size", (PyCFunction)Batch_len, METH_NOARGS, "the number of data"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject BatchType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "armsim._armsim.Batch",
    .tp_basicsize = sizeof(BatchObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "n Data of one Model stepped together on C threads (armsim_step_many): Batch(datas).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Batch_init,
    .tp_dealloc = (destructor)Batch_dealloc,
    .tp_methods = Batch_methods,
};

/* --- Renderer ------------------------------------------------------------------- */

typedef struct {
  PyObject_HEAD armsim_renderer *r;
  int busy;
} RendererObject;

static int Renderer_init(RendererObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {NULL};
  if (!PyArg_ParseTupleAndKeywords(args, kw, "", kwlist)) return -1;
  if (self->r) return 0;
  armsim_error e = {{0}, {0}};
  armsim_renderer *r;
  Py_BEGIN_ALLOW_THREADS
  r = armsim_renderer_create(&e); /* loads OSMesa: tens of ms */
  Py_END_ALLOW_THREADS
  if (!r) {
    raise_error(&e);
    return -1;
  }
  self->r = r;
  return 0;
}

static void Renderer_dealloc(RendererObject *self) {
  armsim_renderer_free(self->r);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

/* the renderer free for this thread, and the frame's size and labels read and checked
 * (before its buffer is made: the C API's range); -1 with the exception set */
static int frame_args(RendererObject *self, PyObject *wo, PyObject *ho, PyObject *lo, int *w, int *h, int *labels) {
  if (!self->r) {
    PyErr_SetString(PyExc_RuntimeError, "Renderer: not initialized");
    return -1;
  }
  if (self->busy) {
    PyErr_SetString(PyExc_RuntimeError, "Renderer: in use by another thread (make one per thread)");
    return -1;
  }
  if (int_arg(wo, "width", w) || int_arg(ho, "height", h) || (*labels = PyObject_IsTrue(lo)) < 0) return -1;
  if (*w < 16 || *w > 4096 || *h < 16 || *h > 4096) {
    raise_fmt(*w < 16 || *w > 4096 ? "width" : "height", "width, height: whole numbers of pixels in [16, 4096] (%d x %d given)",
              *w, *h);
    return -1;
  }
  return 0;
}

/* render(model, q or None, p or None, width, height, camera or None, labels) -> (H, W, 3) uint8 */
static PyObject *Renderer_render(RendererObject *self, PyObject *args) {
  ModelObject *mo;
  PyObject *qo, *po, *wo, *ho, *co, *lo;
  if (!PyArg_ParseTuple(args, "O!OOOOOO", &ModelType, &mo, &qo, &po, &wo, &ho, &co, &lo) || model_ok(mo)) return NULL;
  int w, h, labels;
  if (frame_args(self, wo, ho, lo, &w, &h, &labels)) return NULL;
  PyArrayObject *q = NULL, *p = NULL, *c = NULL;
  PyObject *img = NULL;
  if (qo != Py_None && !(q = coords_arg(mo, qo, "q"))) goto done;
  if (po != Py_None && !(p = pressures_arg(mo, po, "pressures"))) goto done;
  if (co != Py_None && !(c = vec_arg(co, 3, "camera", "azimuth deg, elevation deg, distance m"))) goto done;
  npy_intp dims[3] = {h, w, 3};
  if (!(img = PyArray_SimpleNew(3, dims, NPY_UINT8))) goto done;
  {
    armsim_error e = {{0}, {0}};
    const double *qv = q ? PyArray_DATA(q) : NULL, *pv = p ? PyArray_DATA(p) : NULL, *cv = c ? PyArray_DATA(c) : NULL;
    unsigned char *rgb = PyArray_DATA((PyArrayObject *)img);
    int rc;
    self->busy = 1;
    Py_BEGIN_ALLOW_THREADS
    rc = armsim_render(self->r, mo->m, qv, pv, w, h, cv, labels, rgb, &e);
    Py_END_ALLOW_THREADS
    self->busy = 0;
    if (rc) {
      Py_CLEAR(img);
      raise_error(&e);
    }
  }
done:
  Py_XDECREF(q);
  Py_XDECREF(p);
  Py_XDECREF(c);
  return img;
}

/* render_data(data, width, height, camera or None, labels) -> (H, W, 3) uint8: the run
 * as it is now (armsim_render_data) */
static PyObject *Renderer_render_data(RendererObject *self, PyObject *args) {
  DataObject *dobj;
  PyObject *wo, *ho, *co, *lo;
  if (!PyArg_ParseTuple(args, "O!OOOO", &DataType, &dobj, &wo, &ho, &co, &lo) || data_ok(dobj)) return NULL;
  int w, h, labels;
  if (frame_args(self, wo, ho, lo, &w, &h, &labels)) return NULL;
  PyArrayObject *c = NULL;
  if (co != Py_None && !(c = vec_arg(co, 3, "camera", "azimuth deg, elevation deg, distance m"))) return NULL;
  npy_intp dims[3] = {h, w, 3};
  PyObject *img = PyArray_SimpleNew(3, dims, NPY_UINT8);
  if (img) {
    armsim_error e = {{0}, {0}};
    const double *cv = c ? PyArray_DATA(c) : NULL;
    unsigned char *rgb = PyArray_DATA((PyArrayObject *)img);
    int rc;
    self->busy = dobj->busy = 1;
    Py_BEGIN_ALLOW_THREADS
    rc = armsim_render_data(self->r, dobj->d, w, h, cv, labels, rgb, &e);
    Py_END_ALLOW_THREADS
    self->busy = dobj->busy = 0;
    if (rc) {
      Py_CLEAR(img);
      raise_error(&e);
    }
  }
  Py_XDECREF(c);
  return img;
}

static PyMethodDef Renderer_methods[] = {
    {"render", (PyCFunction)Renderer_render, METH_VARARGS,
     "render(model, q, pressures, width, height, camera, labels) -> uint8 (H, W, 3)"},
    {"render_data", (PyCFunction)Renderer_render_data, METH_VARARGS,
     "render_data(data, width, height, camera, labels) -> uint8 (H, W, 3): the run as it is now"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject RendererType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "armsim._armsim.Renderer",
    .tp_basicsize = sizeof(RendererObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "An OSMesa renderer (armsim_renderer), one per thread: Renderer().",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Renderer_init,
    .tp_dealloc = (destructor)Renderer_dealloc,
    .tp_methods = Renderer_methods,
};

/* --- the module ----------------------------------------------------------------- */

static PyObject *mod_version(PyObject *Py_UNUSED(m), PyObject *Py_UNUSED(ignored)) {
  return PyUnicode_FromString(armsim_version());
}

static PyObject *mod_build_info(PyObject *Py_UNUSED(m), PyObject *Py_UNUSED(ignored)) {
  return PyUnicode_FromString(armsim_build_info());
}

/* the cores online: what threads=0 means */
static PyObject *mod_cores(PyObject *Py_UNUSED(m), PyObject *Py_UNUSED(ignored)) { return PyLong_FromLong(ncores()); }

static PyMethodDef module_methods[] = {
    {"version", mod_version, METH_NOARGS, "armsim_version()"},
    {"build_info", mod_build_info, METH_NOARGS, "armsim_build_info()"},
    {"cores", mod_cores, METH_NOARGS, "the cores online (what threads=0 uses)"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_armsim", "armsim's C API (include/armsim/armsim.h)", -1,
                                    module_methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__armsim(void) {
  import_array();
  PyTypeObject *types[] = {&ParamsType, &ModelType, &DataType, &BatchType, &RendererType};
  for (size_t i = 0; i < sizeof types / sizeof *types; i++)
    if (PyType_Ready(types[i]) < 0) return NULL;
  PyObject *m = PyModule_Create(&module);
  if (!m) return NULL;
  ArmsimError = PyErr_NewExceptionWithDoc("armsim.Error",
                                          "A refusal of armsim's C API: the message names the field and its range "
                                          "as the CLI words it; .field is the field at fault.",
                                          PyExc_ValueError, NULL);
  if (!ArmsimError || PyModule_AddObject(m, "Error", Py_NewRef(ArmsimError)) < 0) goto fail;
  static const char *const names[] = {"Params", "Model", "Data", "Batch", "Renderer"};
  for (size_t i = 0; i < sizeof types / sizeof *types; i++)
    if (PyModule_AddObject(m, names[i], Py_NewRef((PyObject *)types[i])) < 0) goto fail;
  PyModule_AddIntConstant(m, "MAX_PRESSURES", ARMSIM_MAX_PRESSURES);
  PyModule_AddIntConstant(m, "MAX_COORDS", ARMSIM_MAX_COORDS);
  PyModule_AddStringConstant(m, "VERSION_STRING", ARMSIM_VERSION_STRING);
  return m;
fail:
  Py_DECREF(m);
  return NULL;
}
