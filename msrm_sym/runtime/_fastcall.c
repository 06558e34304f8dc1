/* The single-state numpy methods of CompiledModel as one C call.
 *
 * Compiled at first use into the artifact cache by runtime/fastext.py (never shipped
 * built). A FastCall object stands for one generated CasADi function f(args..., params):
 * calling it with float64 ndarrays of the ports' exact shapes, or with lists (tuples, Python
 * numbers) of those shapes, converted once (and, optionally, check=) checks them, copies
 * them into a work area on this call's own C stack (so concurrent calls from several
 * threads share nothing mutable), calls f with the model's parameter vector (copied into
 * the object when it was made, only read afterwards) and with the GIL released, as a
 * ctypes call does (threads evaluate concurrently; ~0.05 us), checks the outputs (only
 * with check) and returns fresh arrays. Every other call (other types or dtypes, other
 * shapes, stacks, params= other than None, other keywords, a non-finite input or output
 * when checking) is passed unchanged to the Python fallback (the class's general method),
 * so results and error messages are exactly its own.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef long long casadi_int;
typedef int (*casadi_fn)(const double **arg, double **res, casadi_int *iw, double *w,
                         int mem);

#define MAX_PORTS 16
/* Work areas up to this many bytes live on the C stack; larger ones are allocated. */
#define STACK_BYTES 16384

typedef struct {
    int ndim;          /* 0, 1 or 2 */
    npy_intp dims[2];  /* user shape */
    Py_ssize_t size;   /* number of entries */
} port_t;

typedef struct {
    PyObject_HEAD
    vectorcallfunc vectorcall;
    casadi_fn fn;
    int n_args, n_out;
    port_t args[MAX_PORTS], outs[MAX_PORTS];
    Py_ssize_t sz_arg, sz_res, sz_iw, sz_w, in_total, out_total;
    size_t stack_limit;  /* work areas up to this many bytes on the stack (<= STACK_BYTES) */
    double *params;      /* the model's parameter vector (owned, never written after init) */
    PyObject *fallback;  /* the general method, bound to the model */
    PyObject *keep;      /* keeps the loaded library alive */
    PyObject *error;     /* the message of a nonzero return of f */
    PyObject *name, *qualname, *doc;
    PyObject *check_str, *params_str; /* "check", "params" */
} FastCall;

static PyObject *pass_on(FastCall *self, PyObject *const *args, size_t nargsf,
                         PyObject *kwnames) {
    return PyObject_Vectorcall(self->fallback, args, nargsf, kwnames);
}

/* Copy the array into C's column-major layout; with check, 1 when an entry is not finite
 * (without check, 0: no entry is tested). */
static int copy_in(const port_t *port, PyArrayObject *a, double *dst, int check) {
    const char *base = PyArray_BYTES(a);
    int bad = 0;
    if (port->ndim == 0) {
        dst[0] = *(const double *)base;
        return check && !isfinite(dst[0]);
    }
    if (port->ndim == 1) {
        npy_intp s = PyArray_STRIDE(a, 0), n = port->dims[0];
        if (s == (npy_intp)sizeof(double)) {
            memcpy(dst, base, (size_t)n * sizeof(double));
        } else {
            for (npy_intp i = 0; i < n; ++i) dst[i] = *(const double *)(base + i * s);
        }
        if (check)
            for (npy_intp i = 0; i < n; ++i) bad |= !isfinite(dst[i]);
        return bad;
    }
    npy_intp r = port->dims[0], c = port->dims[1];
    npy_intp s0 = PyArray_STRIDE(a, 0), s1 = PyArray_STRIDE(a, 1);
    for (npy_intp j = 0; j < c; ++j)
        for (npy_intp i = 0; i < r; ++i) dst[j * r + i] = *(const double *)(base + i * s0 + j * s1);
    if (check)
        for (npy_intp i = 0; i < r * c; ++i) bad |= !isfinite(dst[i]);
    return bad;
}

/* A fresh result from C's column-major buffer: float for a scalar, else a C-ordered array. */
static PyObject *result(const port_t *port, const double *src) {
    if (port->ndim == 0) return PyFloat_FromDouble(src[0]);
    PyObject *out = PyArray_SimpleNew(port->ndim, (npy_intp *)port->dims, NPY_DOUBLE);
    if (out == NULL) return NULL;
    double *dst = (double *)PyArray_DATA((PyArrayObject *)out);
    if (port->ndim == 1) {
        memcpy(dst, src, (size_t)port->size * sizeof(double));
    } else {
        npy_intp r = port->dims[0], c = port->dims[1];
        for (npy_intp i = 0; i < r; ++i)
            for (npy_intp j = 0; j < c; ++j) dst[i * c + j] = src[j * r + i];
    }
    return out;
}

static int plain_argument(const port_t *port, PyObject *obj) {
    if (!PyArray_CheckExact(obj)) return 0;
    PyArrayObject *a = (PyArrayObject *)obj;
    if (PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_ISNOTSWAPPED(a) || !PyArray_ISALIGNED(a))
        return 0;
    if (PyArray_NDIM(a) != port->ndim) return 0;
    for (int d = 0; d < port->ndim; ++d)
        if (PyArray_DIM(a, d) != port->dims[d]) return 0;
    return 1;
}

/* A list, a tuple or a Python float or int that numpy reads as a real array (kinds b, i, u,
 * f), as a new C-contiguous float64 array: the values np.asarray(value, dtype=float64) gives
 * the general path. NULL, with no error set, for anything else (the general path decides). */
static PyArrayObject *as_real_array(PyObject *obj) {
    if (!(PyList_CheckExact(obj) || PyTuple_CheckExact(obj) || PyFloat_CheckExact(obj) ||
          PyLong_CheckExact(obj)))
        return NULL;
    PyObject *natural = PyArray_FromAny(obj, NULL, 0, 0, 0, NULL);
    if (natural == NULL) {
        PyErr_Clear();
        return NULL;
    }
    char kind = PyArray_DESCR((PyArrayObject *)natural)->kind;
    if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b') {
        Py_DECREF(natural);
        return NULL;
    }
    /* PyArray_FromAny steals the descriptor's reference */
    PyObject *f64 = PyArray_FromAny(natural, PyArray_DescrFromType(NPY_DOUBLE), 0, 0,
                                    NPY_ARRAY_CARRAY, NULL);
    Py_DECREF(natural);
    if (f64 == NULL) PyErr_Clear();
    return (PyArrayObject *)f64;
}

static PyObject *fastcall_vectorcall(PyObject *callable, PyObject *const *args, size_t nargsf,
                                     PyObject *kwnames) {
    FastCall *self = (FastCall *)callable;
    Py_ssize_t nargs = PyVectorcall_NARGS(nargsf);
    int check = 1;
    if (self->fallback == NULL || self->keep == NULL) { /* cleared by the cycle collector */
        PyErr_SetString(PyExc_RuntimeError, "fast method used after its model was collected");
        return NULL;
    }
    if (nargs != self->n_args) return pass_on(self, args, nargsf, kwnames);
    if (kwnames != NULL) {
        /* check= (any truth value) and params=None take this path; anything else not */
        for (Py_ssize_t i = 0; i < PyTuple_GET_SIZE(kwnames); ++i) {
            PyObject *key = PyTuple_GET_ITEM(kwnames, i), *value = args[nargs + i];
            if (key == self->check_str || PyUnicode_Compare(key, self->check_str) == 0) {
                check = value == Py_False ? 0 : value == Py_True ? 1 : PyObject_IsTrue(value);
                if (check < 0) return NULL;
            } else if (value == Py_None && (key == self->params_str ||
                                            PyUnicode_Compare(key, self->params_str) == 0)) {
                continue;
            } else {
                if (PyErr_Occurred()) return NULL;
                return pass_on(self, args, nargsf, kwnames);
            }
        }
    }
    /* The arguments as arrays: float64 ndarrays of the port's shape as they are, a list
     * (tuple, Python number) of that shape converted once; anything else: the general path */
    PyArrayObject *src[MAX_PORTS], *owned[MAX_PORTS];
    int n_owned = 0;
    for (int k = 0; k < self->n_args; ++k) {
        if (plain_argument(&self->args[k], args[k])) {
            src[k] = (PyArrayObject *)args[k];
            continue;
        }
        PyArrayObject *conv = as_real_array(args[k]);
        if (conv == NULL || !plain_argument(&self->args[k], (PyObject *)conv)) {
            Py_XDECREF(conv);
            for (int i = 0; i < n_owned; ++i) Py_DECREF(owned[i]);
            return pass_on(self, args, nargsf, kwnames);
        }
        src[k] = owned[n_owned++] = conv;
    }

    /* One work area: pointer arrays, iw, w, the inputs, the outputs (8-byte aligned). */
    size_t bytes = (size_t)(self->sz_arg + self->sz_res + self->sz_iw + self->sz_w +
                            self->in_total + self->out_total) * 8;
    double stack[STACK_BYTES / sizeof(double)];
    char *area = bytes <= self->stack_limit ? (char *)stack : PyMem_Malloc(bytes);
    if (area == NULL) {
        for (int i = 0; i < n_owned; ++i) Py_DECREF(owned[i]);
        return PyErr_NoMemory();
    }
    const double **arg = (const double **)area;
    double **res = (double **)(arg + self->sz_arg);
    casadi_int *iw = (casadi_int *)(res + self->sz_res);
    double *w = (double *)(iw + self->sz_iw);
    double *in = w + self->sz_w, *out = in + self->in_total;
    PyObject *ret = NULL, *items[MAX_PORTS];
    int n_made = 0, bad = 0;

    double *p = in;
    for (int k = 0; k < self->n_args; ++k) {
        bad |= copy_in(&self->args[k], src[k], p, check);
        arg[k] = p;
        p += self->args[k].size;
    }
    for (int i = 0; i < n_owned; ++i) Py_DECREF(owned[i]); /* copied: no longer needed */
    arg[self->n_args] = self->params;
    p = out;
    for (int k = 0; k < self->n_out; ++k) {
        res[k] = p;
        p += self->outs[k].size;
    }
    if (check && bad) goto general;
    int rc;
    Py_BEGIN_ALLOW_THREADS
    rc = self->fn(arg, res, iw, w, 0);
    Py_END_ALLOW_THREADS
    if (rc) {
        PyErr_SetObject(PyExc_RuntimeError, self->error);
        goto done;
    }
    if (check) {
        for (Py_ssize_t i = 0; i < self->out_total; ++i) bad |= !isfinite(out[i]);
        if (bad) goto general;
    }
    for (; n_made < self->n_out; ++n_made) {
        items[n_made] = result(&self->outs[n_made], res[n_made]);
        if (items[n_made] == NULL) goto done;
    }
    if (self->n_out == 1) {
        ret = items[0];
    } else {
        ret = PyTuple_New(self->n_out);
        if (ret == NULL) goto done;
        for (int k = 0; k < self->n_out; ++k) PyTuple_SET_ITEM(ret, k, items[k]);
    }
    n_made = 0; /* owned by ret now */
    goto done;
general:
    /* A non-finite value: the general path names it (ModelBase.call's errors). */
    ret = pass_on(self, args, nargsf, kwnames);
done:
    for (int k = 0; k < n_made; ++k) Py_DECREF(items[k]);
    if (area != (char *)stack) PyMem_Free(area);
    return ret;
}

static PyObject *fastcall_call(PyObject *callable, PyObject *args, PyObject *kwargs) {
    return PyVectorcall_Call(callable, args, kwargs);
}

static int parse_ports(PyObject *shapes, port_t *ports, int *count, Py_ssize_t *total,
                       const char *what) {
    if (!PyTuple_Check(shapes) || PyTuple_GET_SIZE(shapes) > MAX_PORTS) {
        PyErr_Format(PyExc_ValueError, "%s: a tuple of at most %d shapes", what, MAX_PORTS);
        return -1;
    }
    *count = (int)PyTuple_GET_SIZE(shapes);
    *total = 0;
    for (int k = 0; k < *count; ++k) {
        PyObject *shape = PyTuple_GET_ITEM(shapes, k);
        if (!PyTuple_Check(shape) || PyTuple_GET_SIZE(shape) > 2) {
            PyErr_Format(PyExc_ValueError, "%s: shapes of up to 2 dimensions", what);
            return -1;
        }
        ports[k].ndim = (int)PyTuple_GET_SIZE(shape);
        ports[k].size = 1;
        for (int d = 0; d < ports[k].ndim; ++d) {
            Py_ssize_t n = PyLong_AsSsize_t(PyTuple_GET_ITEM(shape, d));
            if (n < 0) {
                if (!PyErr_Occurred())
                    PyErr_Format(PyExc_ValueError, "%s: negative dimension", what);
                return -1;
            }
            ports[k].dims[d] = n;
            ports[k].size *= n;
        }
        *total += ports[k].size;
    }
    return 0;
}

static void fastcall_clear_refs(FastCall *self) {
    Py_CLEAR(self->fallback);
    Py_CLEAR(self->keep);
}

static int fastcall_traverse(FastCall *self, visitproc visit, void *arg) {
    Py_VISIT(self->fallback);
    Py_VISIT(self->keep);
    return 0;
}

static int fastcall_clear(FastCall *self) {
    fastcall_clear_refs(self);
    return 0;
}

static void fastcall_dealloc(FastCall *self) {
    PyObject_GC_UnTrack(self);
    fastcall_clear_refs(self);
    Py_CLEAR(self->error);
    Py_CLEAR(self->name);
    Py_CLEAR(self->qualname);
    Py_CLEAR(self->doc);
    Py_CLEAR(self->check_str);
    Py_CLEAR(self->params_str);
    PyMem_Free(self->params);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyTypeObject FastCallType;

/* make(address, keep, work, arg_shapes, out_shapes, params, fallback, error, name,
 *      qualname, doc[, stack_limit]) */
static PyObject *make(PyObject *module, PyObject *args) {
    unsigned long long address;
    PyObject *keep, *arg_shapes, *out_shapes, *params, *fallback, *error, *name, *qualname,
        *doc;
    Py_ssize_t work[4], stack_limit = STACK_BYTES;
    if (!PyArg_ParseTuple(args, "KO(nnnn)O!O!OOUUUO|n", &address, &keep, &work[0], &work[1],
                          &work[2], &work[3], &PyTuple_Type, &arg_shapes, &PyTuple_Type,
                          &out_shapes, &params, &fallback, &error, &name, &qualname, &doc,
                          &stack_limit))
        return NULL;
    FastCall *self = PyObject_GC_New(FastCall, &FastCallType);
    if (self == NULL) return NULL;
    self->vectorcall = fastcall_vectorcall;
    self->stack_limit = stack_limit < 0 ? 0 : stack_limit > STACK_BYTES ? STACK_BYTES
                                                                        : (size_t)stack_limit;
    self->fn = (casadi_fn)(uintptr_t)address;
    self->params = NULL;
    self->fallback = self->keep = self->error = self->name = self->qualname = self->doc =
        self->check_str = self->params_str = NULL;
    if (parse_ports(arg_shapes, self->args, &self->n_args, &self->in_total, "arg_shapes") ||
        parse_ports(out_shapes, self->outs, &self->n_out, &self->out_total, "out_shapes"))
        goto fail;
    PyArrayObject *pv = (PyArrayObject *)PyArray_FROMANY(params, NPY_DOUBLE, 1, 1,
                                                         NPY_ARRAY_CARRAY_RO);
    if (pv == NULL) goto fail;
    Py_ssize_t n_params = PyArray_SIZE(pv);
    self->params = PyMem_Malloc((size_t)(n_params > 0 ? n_params : 1) * sizeof(double));
    if (self->params == NULL) {
        Py_DECREF(pv);
        PyErr_NoMemory();
        goto fail;
    }
    memcpy(self->params, PyArray_DATA(pv), (size_t)n_params * sizeof(double));
    Py_DECREF(pv);
    self->sz_arg = work[0] > self->n_args + 1 ? work[0] : self->n_args + 1;
    self->sz_res = work[1] > self->n_out ? work[1] : self->n_out;
    self->sz_iw = work[2] > 0 ? work[2] : 0;
    self->sz_w = work[3] > 0 ? work[3] : 0;
    self->check_str = PyUnicode_InternFromString("check");
    self->params_str = PyUnicode_InternFromString("params");
    if (self->check_str == NULL || self->params_str == NULL) goto fail;
    Py_INCREF(keep);
    Py_INCREF(fallback);
    Py_INCREF(error);
    Py_INCREF(name);
    Py_INCREF(qualname);
    Py_INCREF(doc);
    self->keep = keep;
    self->fallback = fallback;
    self->error = error;
    self->name = name;
    self->qualname = qualname;
    self->doc = doc;
    PyObject_GC_Track(self);
    return (PyObject *)self;
fail:
    Py_DECREF(self);
    return NULL;
}

static PyObject *get_name(FastCall *self, void *c) { return Py_NewRef(self->name); }
static PyObject *get_qualname(FastCall *self, void *c) { return Py_NewRef(self->qualname); }
static PyObject *get_doc(FastCall *self, void *c) { return Py_NewRef(self->doc); }
static PyObject *get_wrapped(FastCall *self, void *c) {
    return Py_NewRef(self->fallback ? self->fallback : Py_None);
}

static PyGetSetDef fastcall_getset[] = {
    {"__name__", (getter)get_name, NULL, NULL, NULL},
    {"__qualname__", (getter)get_qualname, NULL, NULL, NULL},
    {"__doc__", (getter)get_doc, NULL, NULL, NULL},
    {"__wrapped__", (getter)get_wrapped, NULL, "the general method (any argument form)", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyObject *fastcall_repr(FastCall *self) {
    return PyUnicode_FromFormat("<fast method %U>", self->qualname);
}

static PyTypeObject FastCallType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "_msrm_fastcall.FastCall",
    .tp_basicsize = sizeof(FastCall),
    .tp_dealloc = (destructor)fastcall_dealloc,
    .tp_vectorcall_offset = offsetof(FastCall, vectorcall),
    .tp_call = fastcall_call,
    .tp_repr = (reprfunc)fastcall_repr,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_traverse = (traverseproc)fastcall_traverse,
    .tp_clear = (inquiry)fastcall_clear,
    .tp_getset = fastcall_getset,
};

/* invoke(fn, arg, res, iw, w): one call of a generated function through its address and a
 * FunctionHandle's own pointer arrays and work areas (runtime/handle.py, FunctionHandle.caller),
 * with the GIL released as a ctypes call does: the Python engine's per-tick calls without a
 * ctypes foreign call (~0.1 us against ~0.7 us). Private: the addresses come from a handle. */
static PyObject *invoke(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    void *p[5];
    int rc;
    if (nargs != 5) {
        PyErr_Format(PyExc_TypeError, "invoke takes 5 addresses, got %zd", nargs);
        return NULL;
    }
    for (int i = 0; i < 5; i++) {
        p[i] = PyLong_AsVoidPtr(args[i]);
        if (p[i] == NULL) {
            if (!PyErr_Occurred())
                PyErr_Format(PyExc_ValueError, "invoke: address %d is NULL", i);
            return NULL;
        }
    }
    Py_BEGIN_ALLOW_THREADS
    rc = ((casadi_fn)p[0])((const double **)p[1], (double **)p[2], (casadi_int *)p[3],
                           (double *)p[4], 0);
    Py_END_ALLOW_THREADS
    if (rc) {
        PyErr_Format(PyExc_RuntimeError, "the generated function returned an error (%d)", rc);
        return NULL;
    }
    Py_RETURN_NONE;
}

static PyMethodDef module_methods[] = {
    {"make", make, METH_VARARGS, "A FastCall for one generated function (runtime/fastext.py)."},
    {"invoke", (PyCFunction)(void (*)(void))invoke, METH_FASTCALL,
     "invoke(fn, arg, res, iw, w): one call of a generated function (FunctionHandle.caller)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_msrm_fastcall", NULL, -1, module_methods,
};

PyMODINIT_FUNC PyInit__msrm_fastcall(void) {
    import_array();
    if (PyType_Ready(&FastCallType) < 0) return NULL;
    return PyModule_Create(&module_def);
}
