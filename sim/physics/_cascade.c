/* The SITL's per-physics-step kernels: the controller's cascade (with its
 * mixer) and the rigid-body step, compiled. Bit for bit the pure-Python
 * references they replace (sim.physics.controller_reference.ReferenceController,
 * sim.physics.dynamics.step_reference, sim.physics.mixer.allocate);
 * tests/sim/test_cascade.py checks that on random states, targets and dt.
 *
 * How it stays bit-identical:
 *   - every expression keeps Python's operations in Python's order (a * b * c
 *     is (a * b) * c); no fused multiply-add (setup.py: -ffp-contract=off)
 *     and no -ffast-math;
 *   - math.sin / cos / asin / sqrt / atan2 are the libm calls CPython's math
 *     module makes, with its special cases where they can arise: cos and sin
 *     of an infinity raise ValueError, atan2 goes through the same zero and
 *     infinity cases (m_atan2 below);
 *   - math.hypot is not libm's hypot (CPython has its own, more accurate
 *     algorithm): the kernel calls the math.hypot function object itself;
 *   - Python's float % (in _wrap_pi) is fmod with the result moved to the
 *     divisor's sign, and a zero result +0.0 for a positive divisor;
 *   - min() / max() keep the first of equal values, like a chain of
 *     strict comparisons;
 *   - checks raise what the Python raises, in the same order, before any
 *     state changes: companion.core.errors.InvalidInput with the same
 *     arguments.
 * Numbers are read as doubles, as Python's float arithmetic sees them
 * (ints convert exactly below 2**53). Results are new floats, but for one
 * case the Python makes visible: a vehicle resting on the ground keeps the
 * state's own north and east objects and takes ground_down_m itself as down.
 * (With int-valued params the Python controller can hand back an int limit;
 * the kernel gives the equal float.)
 *
 * State: the controller's integrators, derivative history, held yaw,
 * saturation flags and setpoints live in one float64 buffer the Controller
 * owns (Controller._memory, `State` below); its gains in another (`Gains`),
 * in the order of sim.physics.controller.cascade_gains plus mixer_constants.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stddef.h>

typedef struct {
    double pos_p_xy, pos_p_z, vel_p_xy, vel_i_xy, vel_d_xy, vel_p_z, vel_i_z, vel_d_z;
    double vel_max_xy, vel_max_up, vel_max_down, acc_max_xy, acc_max_up, acc_max_down;
    double derivative_ff, att_p_roll, att_p_pitch, att_p_yaw, rate_max_rp, rate_max_yaw;
    double rate_p_rp, rate_i_rp, rate_d_rp, rate_p_yaw, rate_i_yaw, rate_int_max, g;
    double tan_tilt, tan_tilt_land, thrust_lo, thrust_hi, brake_xy, brake_up, brake_down;
    double mass, ix, iy, iz;
    double f_max, k_arm, k_yaw4; /* mixer_constants */
} Gains;

/* A flag slot (0 or 1) says whether the optional values after it are set
 * (Python's None). */
typedef struct {
    double int_n, int_e, int_d;          /* velocity loop (m/s^2) */
    double int_p, int_q, int_r;          /* rate loop (rad/s^2) */
    double has_prev_vel, prev_vn, prev_ve, prev_vd;
    double has_prev_pq, prev_p, prev_q;
    double has_yaw_hold, yaw_hold;
    double rp_saturated, yaw_saturated;
    double vel_sp[3], acc_sp[3], att_sp[3], thrust_sp;
} State;

#define N_GAINS (sizeof(Gains) / sizeof(double))
#define N_STATE (sizeof(State) / sizeof(double))
#define SLOT(field) ((long)(offsetof(State, field) / sizeof(double)))

/* What Controller's unpack_target made of a ControlTarget (None -> has_* 0). */
typedef struct {
    double pn, pe, pd, fn, fe, fd, an, ae, ad, yaw, rate;
    int has_pn, has_pe, has_pd, has_fn, has_fe, has_fd, has_an, has_ae, has_ad, has_yaw;
    int rate_given, loop_n, loop_e, loop_d;
} Target;

static PyObject *math_hypot;    /* math.hypot */
static PyObject *invalid_input; /* companion.core.errors.InvalidInput */

/* ---------------------------------------------------------------- helpers */

static inline double
as_double(PyObject *o)
{
    return PyFloat_CheckExact(o) ? PyFloat_AS_DOUBLE(o) : PyFloat_AsDouble(o);
}

/* math.hypot(x, y); -1.0 with an exception set on failure (a norm is never negative). */
static double
hypot2(double x, double y)
{
    PyObject *args[2] = {PyFloat_FromDouble(x), PyFloat_FromDouble(y)};
    PyObject *r = NULL;
    double h = -1.0;
    if (args[0] != NULL && args[1] != NULL)
        r = PyObject_Vectorcall(math_hypot, args, 2, NULL);
    Py_XDECREF(args[0]);
    Py_XDECREF(args[1]);
    if (r != NULL) {
        h = PyFloat_AS_DOUBLE(r);
        Py_DECREF(r);
    }
    return h;
}

/* Python's (angle + math.pi) % (2.0 * math.pi) - math.pi: float % is fmod
 * moved to the divisor's sign, a zero remainder +0.0. */
static inline double
wrap_pi(double angle)
{
    const double w = 2.0 * Py_MATH_PI;
    double mod = fmod(angle + Py_MATH_PI, w);
    if (mod == 0.0)
        mod = 0.0; /* +0.0, whichever zero fmod gave */
    else if (mod < 0.0)
        mod += w;
    return mod - Py_MATH_PI;
}

/* math.atan2: CPython's own NaN, infinity and zero cases (C99 Annex F, with
 * its constants), libm's atan2 otherwise. */
static double
m_atan2(double y, double x)
{
    if (isnan(x) || isnan(y))
        return Py_NAN;
    if (isinf(y)) {
        if (isinf(x))
            return copysign(copysign(1.0, x) == 1.0 ? 0.25 * Py_MATH_PI : 0.75 * Py_MATH_PI, y);
        return copysign(0.5 * Py_MATH_PI, y);
    }
    if (isinf(x) || y == 0.0)
        return copysign(copysign(1.0, x) == 1.0 ? 0.0 : Py_MATH_PI, y);
    return atan2(y, x);
}

/* x if lo < x < hi else (lo if x <= lo else hi) */
static inline double
clamp(double x, double lo, double hi)
{
    return (lo < x && x < hi) ? x : (x <= lo ? lo : hi);
}

static inline double
min4(double a, double b, double c, double d)
{
    double m = a;
    if (b < m)
        m = b;
    if (c < m)
        m = c;
    if (d < m)
        m = d;
    return m;
}

static inline double
max4(double a, double b, double c, double d)
{
    double m = a;
    if (b > m)
        m = b;
    if (c > m)
        m = c;
    if (d > m)
        m = d;
    return m;
}

/* A new tuple of 4 floats, NULL with an exception. */
static PyObject *
four_floats(const double f[4])
{
    PyObject *t = PyTuple_New(4);
    for (int i = 0; t != NULL && i < 4; i++) {
        PyObject *x = PyFloat_FromDouble(f[i]);
        if (x == NULL)
            Py_CLEAR(t);
        else
            PyTuple_SET_ITEM(t, i, x);
    }
    return t;
}

static void
raise_invalid(const char *name, PyObject *value, const char *why)
{
    PyObject *exc = PyObject_CallFunction(invalid_input, "sOs", name, value, why);
    if (exc != NULL) {
        PyErr_SetObject((PyObject *)Py_TYPE(exc), exc);
        Py_DECREF(exc);
    }
}

/* dt as a double, or -1 with InvalidInput set (as Python's checks: finite and > 0). */
static int
positive_dt(PyObject *dt_obj, double *dt)
{
    *dt = as_double(dt_obj);
    if (*dt == -1.0 && PyErr_Occurred())
        return -1;
    if (!(*dt > 0.0) || !isfinite(*dt)) {
        raise_invalid("dt", dt_obj, "must be a finite number > 0");
        return -1;
    }
    return 0;
}

/* seq as a tuple of n items (new reference), or NULL with the ValueError of
 * Python's n-name unpacking. */
static PyObject *
tuple_of(PyObject *seq, Py_ssize_t n)
{
    PyObject *t = PyTuple_Check(seq) ? Py_NewRef(seq) : PySequence_Tuple(seq);
    if (t == NULL || PyTuple_GET_SIZE(t) == n)
        return t;
    if (PyTuple_GET_SIZE(t) > n)
        PyErr_Format(PyExc_ValueError, "too many values to unpack (expected %zd)", n);
    else
        PyErr_Format(PyExc_ValueError, "not enough values to unpack (expected %zd, got %zd)", n,
                     PyTuple_GET_SIZE(t));
    Py_DECREF(t);
    return NULL;
}

/* The first n items of tuple t as doubles: 0, or -1 with an exception. */
static int
doubles(PyObject *t, Py_ssize_t n, double *out)
{
    for (Py_ssize_t i = 0; i < n; i++) {
        out[i] = as_double(PyTuple_GET_ITEM(t, i));
        if (out[i] == -1.0 && PyErr_Occurred())
            return -1;
    }
    return 0;
}

/* a, b, ... = seq for n numbers: the tuple (new reference; the error values
 * use it), NULL with an exception. */
static PyObject *
unpack(PyObject *seq, Py_ssize_t n, double *out)
{
    PyObject *t = tuple_of(seq, n);
    if (t != NULL && doubles(t, n, out) < 0)
        Py_CLEAR(t);
    return t;
}

/* A QuadState's 14-name unpacking: its 12 numbers into s; returns it as a
 * tuple (new reference) for the motor thrusts and on_ground, NULL with an
 * exception. */
static PyObject *
unpack_state(PyObject *state, double s[12])
{
    PyObject *t = tuple_of(state, 14);
    if (t != NULL && doubles(t, 12, s) < 0)
        Py_CLEAR(t);
    return t;
}

static int
get_doubles(PyObject *obj, Py_buffer *view, Py_ssize_t n, int writable, const char *what)
{
    if (PyObject_GetBuffer(obj, view, writable ? PyBUF_WRITABLE : PyBUF_SIMPLE) < 0)
        return -1;
    if (view->len != n * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "%s: %zd float64 values expected", what, n);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ mixer */

/* sim.physics.mixer.allocate: rotor thrusts into f[4], the shares of
 * roll/pitch and of yaw delivered into *rp_share, *yaw_share. */
static void
allocate(double f_max, double k_arm, double k_yaw4, double thrust_n, double tau_p, double tau_q,
         double tau_r, double f[4], double *rp_share, double *yaw_share)
{
    const double x = tau_p * k_arm;
    const double y = tau_q * k_arm;
    const double z = tau_r / k_yaw4;
    double r1 = -x + y, r2 = -x - y, r3 = x - y, r4 = x + y;
    const double lo = min4(r1, r2, r3, r4), hi = max4(r1, r2, r3, r4);
    if (hi - lo > f_max) {
        const double k = f_max / (hi - lo);
        f[0] = (r1 - lo) * k;
        f[1] = (r2 - lo) * k;
        f[2] = (r3 - lo) * k;
        f[3] = (r4 - lo) * k;
        *rp_share = k;
        *yaw_share = 0.0;
        return;
    }
    double base = thrust_n > 0.0 ? thrust_n / 4.0 : 0.0;
    if (base + hi > f_max)
        base = f_max - hi;
    double rp_k = 1.0;
    if (base + lo < 0.0) {
        rp_k = base > 0.0 ? base / -lo : 0.0;
        r1 = r1 * rp_k;
        r2 = r2 * rp_k;
        r3 = r3 * rp_k;
        r4 = r4 * rp_k;
    }
    double yaw_k = 1.0;
    if (z != 0.0) {
        double room;
        if (z > 0.0)
            room = min4(f_max - base - r1, f_max - base - r3, base + r2, base + r4);
        else
            room = min4(base + r1, base + r3, f_max - base - r2, f_max - base - r4);
        if (room < fabs(z)) {
            const double share = room / fabs(z);
            yaw_k = share > 0.0 ? share : 0.0; /* max(0.0, share) */
        }
    }
    const double zz = yaw_k * z;
    f[0] = clamp(base + r1 + zz, 0.0, f_max);
    f[1] = clamp(base + r2 - zz, 0.0, f_max);
    f[2] = clamp(base + r3 + zz, 0.0, f_max);
    f[3] = clamp(base + r4 - zz, 0.0, f_max);
    *rp_share = rp_k;
    *yaw_share = yaw_k;
}

PyDoc_STRVAR(allocate_doc,
"allocate(mixer, thrust_n, tau_p, tau_q, tau_r) -> ((f1, f2, f3, f4), rp_share, yaw_share)\n\n"
"sim.physics.mixer.allocate, compiled; mixer is mixer_constants(vehicle).");

static PyObject *
py_allocate(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double mixer[3], in[4], f[4], rp, yaw;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "allocate() takes 5 arguments");
        return NULL;
    }
    PyObject *t = unpack(args[0], 3, mixer);
    if (t == NULL)
        return NULL;
    Py_DECREF(t);
    for (int i = 0; i < 4; i++) {
        in[i] = as_double(args[i + 1]);
        if (in[i] == -1.0 && PyErr_Occurred())
            return NULL;
    }
    allocate(mixer[0], mixer[1], mixer[2], in[0], in[1], in[2], in[3], f, &rp, &yaw);
    return Py_BuildValue("(dddd)dd", f[0], f[1], f[2], f[3], rp, yaw);
}

/* ------------------------------------------------------------- controller */

/* Controller.update after its checks: one cycle of `dt` on the state `s`
 * (north, east, down, vn, ve, vd, roll, pitch, yaw, p, q, r), updating `m`,
 * rotor thrust commands into f[4]. 0, or -1 with an exception (math.hypot
 * failing: out of memory). Sections and names as in ReferenceController.update. */
static int
cascade(const Gains *k, State *m, const Target *t, const double s[12], int on_ground, double dt,
        double f[4])
{
    const double north = s[0], east = s[1], down = s[2], vn = s[3], ve = s[4], vd = s[5];
    const double roll = s[6], pitch = s[7], yaw = s[8], p = s[9], q = s[10], r = s[11];
    const double g = k->g;

    /* -- yaw setpoint and yaw-rate feed-forward */
    double yaw_sp;
    if (t->has_yaw) {
        m->has_yaw_hold = 0.0;
        yaw_sp = t->yaw;
    }
    else {
        if (m->has_yaw_hold == 0.0) {
            m->has_yaw_hold = 1.0;
            m->yaw_hold = yaw;
        }
        if (t->rate_given)
            m->yaw_hold = wrap_pi(m->yaw_hold + t->rate * dt);
        yaw_sp = m->yaw_hold;
    }

    /* -- position P -> limited velocity setpoint -> velocity PID -> acceleration */
    double sp_n = 0.0, sp_e = 0.0, sp_d = 0.0;
    double dn = 0.0, de = 0.0, dd = 0.0;
    if (t->has_pn || t->has_pe) {
        const double e_n = t->has_pn ? t->pn - north : 0.0;
        const double e_e = t->has_pe ? t->pe - east : 0.0;
        const double e_xy = hypot2(e_n, e_e);
        if (e_xy < 0.0)
            return -1;
        const double cap = sqrt(2.0 * k->brake_xy * e_xy);
        if (k->pos_p_xy * e_xy > cap && cap > 0.0) {
            const double ux = e_n / e_xy, uy = e_e / e_xy;
            sp_n = ux * cap;
            sp_e = uy * cap;
            const double kk = -k->brake_xy * (vn * ux + ve * uy) / cap;
            dn = kk * ux;
            de = kk * uy;
        }
        else {
            sp_n = k->pos_p_xy * e_n;
            sp_e = k->pos_p_xy * e_e;
            dn = -k->pos_p_xy * vn;
            de = -k->pos_p_xy * ve;
        }
        if (!t->has_pn)
            dn = 0.0;
        if (!t->has_pe)
            de = 0.0;
    }
    if (t->has_pd) {
        const double e_d = t->pd - down;
        const double brake = e_d > 0.0 ? k->brake_up : k->brake_down;
        const double cap = sqrt(2.0 * brake * fabs(e_d));
        if (k->pos_p_z * fabs(e_d) > cap && cap > 0.0) {
            sp_d = e_d > 0.0 ? cap : -cap;
            dd = -brake * vd / cap;
        }
        else {
            sp_d = k->pos_p_z * e_d;
            dd = -k->pos_p_z * vd;
        }
    }

    /* Velocity setpoint = P part + feed-forward, within the speed limits. */
    if (t->has_fn)
        sp_n += t->fn;
    if (t->has_fe)
        sp_e += t->fe;
    if (t->has_fd)
        sp_d += t->fd;
    const double norm_v = hypot2(sp_n, sp_e);
    if (norm_v < 0.0)
        return -1;
    if (norm_v > k->vel_max_xy) {
        sp_n *= k->vel_max_xy / norm_v;
        sp_e *= k->vel_max_xy / norm_v;
        dn = de = 0.0;
    }
    if (sp_d < -k->vel_max_up) {
        sp_d = -k->vel_max_up;
        dd = 0.0;
    }
    else if (sp_d > k->vel_max_down) {
        sp_d = k->vel_max_down;
        dd = 0.0;
    }
    if (k->derivative_ff == 0.0)
        dn = de = dd = 0.0;
    m->vel_sp[0] = sp_n;
    m->vel_sp[1] = sp_e;
    m->vel_sp[2] = sp_d;

    /* Velocity derivative from the last cycle. */
    double acc_n = 0.0, acc_e = 0.0, acc_d = 0.0;
    if (m->has_prev_vel != 0.0) {
        acc_n = (vn - m->prev_vn) / dt;
        acc_e = (ve - m->prev_ve) / dt;
        acc_d = (vd - m->prev_vd) / dt;
    }
    m->has_prev_vel = 1.0;
    m->prev_vn = vn;
    m->prev_ve = ve;
    m->prev_vd = vd;

    double err_n = 0.0, err_e = 0.0, err_d = 0.0;
    double req_n = 0.0, req_e = 0.0, req_d = 0.0;
    if (t->loop_n) {
        err_n = sp_n - vn;
        req_n = k->vel_p_xy * err_n + m->int_n - k->vel_d_xy * acc_n + dn;
    }
    else
        m->int_n = 0.0;
    if (t->loop_e) {
        err_e = sp_e - ve;
        req_e = k->vel_p_xy * err_e + m->int_e - k->vel_d_xy * acc_e + de;
    }
    else
        m->int_e = 0.0;
    if (t->loop_d) {
        err_d = sp_d - vd;
        req_d = k->vel_p_z * err_d + m->int_d - k->vel_d_z * acc_d + dd;
    }
    else
        m->int_d = 0.0;
    if (t->has_an)
        req_n += t->an;
    if (t->has_ae)
        req_e += t->ae;
    if (t->has_ad)
        req_d += t->ad;

    /* -- acceleration setpoint -> collective thrust (N) and roll/pitch setpoints */
    double a_n = req_n, a_e = req_e, a_d = req_d;
    const double a_xy = hypot2(a_n, a_e);
    if (a_xy < 0.0)
        return -1;
    const int limited = a_xy > k->acc_max_xy;
    if (limited) {
        a_n *= k->acc_max_xy / a_xy;
        a_e *= k->acc_max_xy / a_xy;
    }
    if (a_d < -k->acc_max_up)
        a_d = -k->acc_max_up;
    else if (a_d > k->acc_max_down)
        a_d = k->acc_max_down;

    double bz_n = -a_n, bz_e = -a_e;
    /* math.hypot takes the absolute values first: unlimited, hypot(-a_n, -a_e) is a_xy */
    double horiz = limited ? hypot2(bz_n, bz_e) : a_xy;
    if (horiz < 0.0)
        return -1;
    const double max_horiz = (on_ground ? k->tan_tilt_land : k->tan_tilt) * g;
    if (horiz > max_horiz) {
        bz_n *= max_horiz / horiz;
        bz_e *= max_horiz / horiz;
        horiz = max_horiz;
    }
    const double norm = sqrt(horiz * horiz + g * g);
    bz_n = bz_n / norm;
    bz_e = bz_e / norm;
    const double bz_d = g / norm;

    double thrust = k->mass * (g - a_d) / bz_d;
    if (thrust < k->thrust_lo)
        thrust = k->thrust_lo;
    else if (thrust > k->thrust_hi)
        thrust = k->thrust_hi;

    /* Integrators: frozen on the ground and while the output they feed saturates
     * in the error's direction. */
    if (!on_ground) {
        if (t->loop_d) {
            const int low = thrust <= k->thrust_lo || req_d > k->acc_max_down;
            const int high = thrust >= k->thrust_hi || req_d < -k->acc_max_up;
            if (!((low && err_d >= 0.0) || (high && err_d <= 0.0)))
                m->int_d = clamp(m->int_d + k->vel_i_z * err_d * dt, -g, g);
        }
        const double scale = (g - a_d) / bz_d;
        const double made = (bz_n * bz_n + bz_e * bz_e) * scale * scale;
        if (req_n * req_n + req_e * req_e <= made * 1.0001 + 1e-9) {
            const double lim = k->acc_max_xy;
            if (t->loop_n)
                m->int_n = clamp(m->int_n + k->vel_i_xy * err_n * dt, -lim, lim);
            if (t->loop_e)
                m->int_e = clamp(m->int_e + k->vel_i_xy * err_e * dt, -lim, lim);
        }
    }
    m->acc_sp[0] = a_n;
    m->acc_sp[1] = a_e;
    m->acc_sp[2] = a_d;

    /* Roll/pitch that put the body z axis there, given the yaw setpoint's heading. */
    const double cy = cos(yaw_sp), sy = sin(yaw_sp);
    const double zx = cy * bz_n + sy * bz_e;
    const double zy = -sy * bz_n + cy * bz_e;
    const double roll_sp = -asin(clamp(zy, -1.0, 1.0));
    const double pitch_sp = m_atan2(zx, bz_d);
    m->att_sp[0] = roll_sp;
    m->att_sp[1] = pitch_sp;
    m->att_sp[2] = yaw_sp;
    m->thrust_sp = thrust;

    /* -- attitude: Euler-angle P loop -> body-rate setpoints (inverse of eqs. 1-3) */
    const double roll_dot = k->att_p_roll * (roll_sp - roll);
    const double pitch_dot = k->att_p_pitch * (pitch_sp - pitch);
    const double yaw_dot = k->att_p_yaw * wrap_pi(yaw_sp - yaw) + t->rate;
    const double cr = cos(roll), sr = sin(roll);
    const double cp = cos(pitch), sp = sin(pitch);
    const double lim_rp = k->rate_max_rp, lim_r = k->rate_max_yaw;
    const double p_sp = clamp(roll_dot - yaw_dot * sp, -lim_rp, lim_rp);
    const double q_sp = clamp(pitch_dot * cr + yaw_dot * sr * cp, -lim_rp, lim_rp);
    const double r_sp = clamp(-pitch_dot * sr + yaw_dot * cr * cp, -lim_r, lim_r);

    /* -- rates: body-rate PID -> torques (N m), cancelling eqs. 10-12's coupling */
    double dp = 0.0, dq = 0.0;
    if (m->has_prev_pq != 0.0) {
        dp = (p - m->prev_p) / dt;
        dq = (q - m->prev_q) / dt;
    }
    m->has_prev_pq = 1.0;
    m->prev_p = p;
    m->prev_q = q;
    const double e_p = p_sp - p, e_q = q_sp - q, e_r = r_sp - r;
    if (!on_ground) {
        const double lim = k->rate_int_max;
        if (m->rp_saturated == 0.0) {
            const double i_p = m->int_p + k->rate_i_rp * e_p * dt;
            const double i_q = m->int_q + k->rate_i_rp * e_q * dt;
            m->int_p = clamp(i_p, -lim, lim);
            m->int_q = clamp(i_q, -lim, lim);
        }
        if (m->yaw_saturated == 0.0)
            m->int_r = clamp(m->int_r + k->rate_i_yaw * e_r * dt, -lim, lim);
    }
    const double alpha_p = k->rate_p_rp * e_p + m->int_p - k->rate_d_rp * dp;
    const double alpha_q = k->rate_p_rp * e_q + m->int_q - k->rate_d_rp * dq;
    const double alpha_r = k->rate_p_yaw * e_r + m->int_r;
    const double ix = k->ix, iy = k->iy, iz = k->iz;
    const double tau_p = ix * alpha_p - (iy - iz) * q * r;
    const double tau_q = iy * alpha_q - (iz - ix) * p * r;
    const double tau_r = iz * alpha_r - (ix - iy) * p * q;

    /* -- mixer, its saturation fed back to the rate integrators */
    double rp_share, yaw_share;
    allocate(k->f_max, k->k_arm, k->k_yaw4, thrust, tau_p, tau_q, tau_r, f, &rp_share, &yaw_share);
    m->rp_saturated = rp_share < 0.999 ? 1.0 : 0.0;
    m->yaw_saturated = yaw_share < 0.999 ? 1.0 : 0.0;
    return 0;
}

/* One optional number of the unpacked target: None -> *has = 0. */
static int
target_value(PyObject *o, double *value, int *has)
{
    *has = o != Py_None;
    *value = *has ? as_double(o) : 0.0;
    return *value == -1.0 && PyErr_Occurred() ? -1 : 0;
}

static int
parse_target(PyObject *values, Target *t)
{
    if (!PyTuple_Check(values) || PyTuple_GET_SIZE(values) != 15) {
        PyErr_SetString(PyExc_TypeError, "update: target values must be unpack_target()'s 15-tuple");
        return -1;
    }
    PyObject *const *v = &PyTuple_GET_ITEM(values, 0);
    if (target_value(v[0], &t->pn, &t->has_pn) < 0 || target_value(v[1], &t->pe, &t->has_pe) < 0 ||
        target_value(v[2], &t->pd, &t->has_pd) < 0 || target_value(v[3], &t->fn, &t->has_fn) < 0 ||
        target_value(v[4], &t->fe, &t->has_fe) < 0 || target_value(v[5], &t->fd, &t->has_fd) < 0 ||
        target_value(v[6], &t->an, &t->has_an) < 0 || target_value(v[7], &t->ae, &t->has_ae) < 0 ||
        target_value(v[8], &t->ad, &t->has_ad) < 0 || target_value(v[9], &t->yaw, &t->has_yaw) < 0)
        return -1;
    t->rate = as_double(v[10]);
    if (t->rate == -1.0 && PyErr_Occurred())
        return -1;
    if ((t->rate_given = PyObject_IsTrue(v[11])) < 0 || (t->loop_n = PyObject_IsTrue(v[12])) < 0 ||
        (t->loop_e = PyObject_IsTrue(v[13])) < 0 || (t->loop_d = PyObject_IsTrue(v[14])) < 0)
        return -1;
    return 0;
}

PyDoc_STRVAR(update_doc,
"update(gains, memory, target_values, state, dt) -> (f1, f2, f3, f4)\n\n"
"Controller.update's cascade. gains: the float64 buffer of cascade_gains +\n"
"mixer_constants; memory: the writable float64 state buffer (slots: the\n"
"module's constants); target_values: unpack_target(target); state: a QuadState.\n"
"InvalidInput for dt <= 0 or a non-finite state, before anything changes.");

static PyObject *
py_update(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "update() takes 5 arguments");
        return NULL;
    }
    PyObject *state = args[3], *dt_obj = args[4];
    double dt;
    if (positive_dt(dt_obj, &dt) < 0)
        return NULL;
    double s[12];
    PyObject *items = unpack_state(state, s);
    if (items == NULL)
        return NULL;
    const int on_ground = PyObject_IsTrue(PyTuple_GET_ITEM(items, 13));
    Py_DECREF(items);
    if (on_ground < 0)
        return NULL;
    double sum = s[0];
    for (int i = 1; i < 12; i++)
        sum += s[i];
    if (!isfinite(sum)) {
        raise_invalid("state", state, "non-finite value");
        return NULL;
    }
    Target t;
    if (parse_target(args[2], &t) < 0)
        return NULL;
    Py_buffer gv, mv;
    if (get_doubles(args[0], &gv, N_GAINS, 0, "gains") < 0)
        return NULL;
    if (get_doubles(args[1], &mv, N_STATE, 1, "memory") < 0) {
        PyBuffer_Release(&gv);
        return NULL;
    }
    double f[4];
    const int rc = cascade((const Gains *)gv.buf, (State *)mv.buf, &t, s, on_ground, dt, f);
    PyBuffer_Release(&mv);
    PyBuffer_Release(&gv);
    if (rc < 0)
        return NULL;
    return four_floats(f);
}

/* --------------------------------------------------------------- dynamics */

/* cos / sin as math.cos / math.sin: an infinite angle raises ValueError. */
static int
attitude_in_domain(double roll, double pitch, double yaw)
{
    if (isinf(roll) || isinf(pitch) || isinf(yaw)) {
        PyErr_SetString(PyExc_ValueError, "math domain error");
        return 0;
    }
    return 1;
}

/* A new state_type instance of 14 items (steals the references), as
 * tuple.__new__(state_type, items) makes it. */
static PyObject *
new_state(PyTypeObject *state_type, PyObject *items[14])
{
    PyObject *out = NULL;
    int ok = 1;
    for (int i = 0; i < 14; i++)
        ok &= items[i] != NULL;
    if (ok)
        out = state_type->tp_alloc(state_type, 14);
    for (int i = 0; i < 14; i++) {
        if (out != NULL)
            PyTuple_SET_ITEM(out, i, items[i]);
        else
            Py_XDECREF(items[i]);
    }
    return out;
}

/* sim.physics.dynamics.step_reference after its checks: the state's numbers
 * s, lagged thrusts f, clamped-to-be commands c, wind w, constants k (as
 * dynamics._constants). On the ground, north and east stay the state's own
 * objects and down is ground_obj, as in the Python. */
static PyObject *
dynamics_step(PyTypeObject *state_type, PyObject *items, const double s[12], double f[4],
              double c[4], const double w[3], const double k[15], double dt, double ground,
              PyObject *ground_obj)
{
    const double f_max = k[0], k_up = k[1], k_down = k[2], arm = k[3], k_yaw = k[4];
    const double ix = k[5], iy = k[6], iz = k[7], iy_iz = k[8], iz_ix = k[9], ix_iy = k[10];
    const double mass = k[11], kh = k[12], kv = k[13], gravity = k[14];
    double vn = s[3], ve = s[4], vd = s[5], roll = s[6], pitch = s[7], yaw = s[8];
    double p = s[9], q = s[10], r = s[11];
    if (!attitude_in_domain(roll, pitch, yaw))
        return NULL;

    /* Motors: clamp, then first-order lag. */
    for (int i = 0; i < 4; i++) {
        c[i] = clamp(c[i], 0.0, f_max);
        f[i] += (c[i] - f[i]) * (c[i] > f[i] ? k_up : k_down);
    }
    const double f1 = f[0], f2 = f[1], f3 = f[2], f4 = f[3];

    /* Body torques, then body rates (eqs. 10-12). */
    const double tau_p = arm * (-f1 - f2 + f3 + f4);
    const double tau_q = arm * (f1 - f2 - f3 + f4);
    const double tau_r = k_yaw * (f1 - f2 + f3 - f4);
    const double p_dot = (iy_iz * q * r + tau_p) / ix;
    const double q_dot = (iz_ix * p * r + tau_q) / iy;
    const double r_dot = (ix_iy * p * q + tau_r) / iz;

    /* Translation: _thrust_acceleration_ned (eqs. 4-6 in the paper's frame:
     * cos(yaw') = sy, sin(yaw') = cy, sin(pitch') = -sp), gravity, drag. */
    const double cr = cos(roll), sr = sin(roll);
    double cp = cos(pitch);
    const double sp = sin(pitch);
    const double cy = cos(yaw), sy = sin(yaw);
    const double thrust_per_mass = (f1 + f2 + f3 + f4) / mass;
    const double a_east = thrust_per_mass * (cr * sy * -sp + sr * cy);
    const double a_north = thrust_per_mass * (cr * -sp * cy - sy * sr);
    const double a_up = thrust_per_mass * cr * cp;
    double a_n = a_north, a_e = a_east, a_d = -a_up;
    a_n -= kh * (vn - w[0]);
    a_e -= kh * (ve - w[1]);
    a_d += gravity - kv * (vd - w[2]);

    /* Semi-implicit Euler: new velocities/rates, then positions/angles with them. */
    vn += a_n * dt;
    ve += a_e * dt;
    vd += a_d * dt;
    p += p_dot * dt;
    q += q_dot * dt;
    r += r_dot * dt;

    /* Euler-angle kinematics, eqs. 1-3. */
    if (fabs(cp) < 1e-6)
        cp = copysign(1e-6, cp);
    const double rs = r * cr + q * sr;
    roll += (p + rs * sp / cp) * dt;
    pitch += (q * cr - r * sr) * dt;
    yaw += (rs / cp) * dt;
    if (yaw > Py_MATH_PI)
        yaw -= 2.0 * Py_MATH_PI;
    else if (yaw <= -Py_MATH_PI)
        yaw += 2.0 * Py_MATH_PI;

    const double down = s[2] + vd * dt;
    PyObject *out[14];
    if (down >= ground) {
        /* Resting on the ground plane: no sinking, no sliding, held level. */
        out[0] = Py_NewRef(PyTuple_GET_ITEM(items, 0));
        out[1] = Py_NewRef(PyTuple_GET_ITEM(items, 1));
        out[2] = Py_NewRef(ground_obj);
        for (int i = 3; i < 12; i++)
            out[i] = i == 8 ? PyFloat_FromDouble(yaw) : PyFloat_FromDouble(0.0);
        out[13] = Py_NewRef(Py_True);
    }
    else {
        const double v[12] = {s[0] + vn * dt, s[1] + ve * dt, down, vn, ve, vd, roll, pitch, yaw,
                              p, q, r};
        for (int i = 0; i < 12; i++)
            out[i] = PyFloat_FromDouble(v[i]);
        out[13] = Py_NewRef(Py_False);
    }
    out[12] = four_floats(f);
    return new_state(state_type, out);
}

PyDoc_STRVAR(step_doc,
"step(state_type, state, motor_commands, constants, dt, wind_ned, ground_down_m) -> state\n\n"
"sim.physics.dynamics.step, compiled: constants is dynamics._constants(params, dt);\n"
"returns a state_type (QuadState). InvalidInput for dt <= 0 or non-finite\n"
"commands/wind; ValueError('math domain error') for an infinite attitude angle.");

static PyObject *
py_step(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "step() takes 7 arguments");
        return NULL;
    }
    PyTypeObject *state_type = (PyTypeObject *)args[0];
    PyObject *state = args[1], *dt_obj = args[4], *ground_obj = args[6];
    if (!PyType_Check(args[0]) || !PyType_IsSubtype(state_type, &PyTuple_Type)) {
        PyErr_SetString(PyExc_TypeError, "step: state_type must be a tuple subclass");
        return NULL;
    }
    double dt;
    if (positive_dt(dt_obj, &dt) < 0)
        return NULL;
    double c[4], w[3];
    PyObject *commands = unpack(args[2], 4, c);
    if (commands == NULL)
        return NULL;
    PyObject *wind = unpack(args[5], 3, w);
    if (wind == NULL) {
        Py_DECREF(commands);
        return NULL;
    }
    if (!isfinite(c[0] + c[1] + c[2] + c[3] + w[0] + w[1] + w[2])) {
        /* (tuple(motor_commands), tuple(wind_ned)) */
        PyObject *a = PySequence_Tuple(commands), *b = PySequence_Tuple(wind);
        PyObject *value = a != NULL && b != NULL ? PyTuple_Pack(2, a, b) : NULL;
        if (value != NULL)
            raise_invalid("motor_commands/wind_ned", value, "must be finite");
        Py_XDECREF(value);
        Py_XDECREF(a);
        Py_XDECREF(b);
        Py_DECREF(commands);
        Py_DECREF(wind);
        return NULL;
    }
    Py_DECREF(commands);
    Py_DECREF(wind);
    double k[15];
    PyObject *consts = unpack(args[3], 15, k);
    if (consts == NULL)
        return NULL;
    Py_DECREF(consts);
    double s[12], f[4];
    PyObject *items = unpack_state(state, s);
    if (items == NULL)
        return NULL;
    PyObject *motors = unpack(PyTuple_GET_ITEM(items, 12), 4, f);
    if (motors == NULL) {
        Py_DECREF(items);
        return NULL;
    }
    Py_DECREF(motors);
    const double ground = as_double(ground_obj);
    if (ground == -1.0 && PyErr_Occurred()) {
        Py_DECREF(items);
        return NULL;
    }
    PyObject *result = dynamics_step(state_type, items, s, f, c, w, k, dt, ground, ground_obj);
    Py_DECREF(items);
    return result;
}

/* ----------------------------------------------------------------- module */

static PyMethodDef methods[] = {
    {"update", (PyCFunction)(void (*)(void))py_update, METH_FASTCALL, update_doc},
    {"allocate", (PyCFunction)(void (*)(void))py_allocate, METH_FASTCALL, allocate_doc},
    {"step", (PyCFunction)(void (*)(void))py_step, METH_FASTCALL, step_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_cascade",
    "The controller cascade, mixer and dynamics step of sim.physics, compiled (see _cascade.c).",
    -1, methods,
};

PyMODINIT_FUNC
PyInit__cascade(void)
{
    PyObject *m = PyModule_Create(&module);
    if (m == NULL)
        return NULL;
    PyObject *math = PyImport_ImportModule("math");
    PyObject *errors = PyImport_ImportModule("companion.core.errors");
    if (math != NULL && errors != NULL) {
        math_hypot = PyObject_GetAttrString(math, "hypot");
        invalid_input = PyObject_GetAttrString(errors, "InvalidInput");
    }
    Py_XDECREF(math);
    Py_XDECREF(errors);
    if (math_hypot == NULL || invalid_input == NULL ||
        PyModule_AddIntConstant(m, "GAINS_SIZE", (long)N_GAINS) < 0 ||
        PyModule_AddIntConstant(m, "STATE_SIZE", (long)N_STATE) < 0 ||
        PyModule_AddIntConstant(m, "INT_VEL", SLOT(int_n)) < 0 ||
        PyModule_AddIntConstant(m, "INT_RATE", SLOT(int_p)) < 0 ||
        PyModule_AddIntConstant(m, "PREV_VEL", SLOT(has_prev_vel)) < 0 ||
        PyModule_AddIntConstant(m, "PREV_PQ", SLOT(has_prev_pq)) < 0 ||
        PyModule_AddIntConstant(m, "YAW_HOLD", SLOT(has_yaw_hold)) < 0 ||
        PyModule_AddIntConstant(m, "SATURATED", SLOT(rp_saturated)) < 0 ||
        PyModule_AddIntConstant(m, "VEL_SP", SLOT(vel_sp)) < 0 ||
        PyModule_AddIntConstant(m, "ACC_SP", SLOT(acc_sp)) < 0 ||
        PyModule_AddIntConstant(m, "ATT_SP", SLOT(att_sp)) < 0 ||
        PyModule_AddIntConstant(m, "THRUST_SP", SLOT(thrust_sp)) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
