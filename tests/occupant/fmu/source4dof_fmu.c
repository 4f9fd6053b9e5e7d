/* A test FMU (FMI 2.0 co-simulation) of the source study's 4-DOF seat-occupant model, written
 * independently of busride's lumped-model code: the same masses, springs and dampers as
 * configs/occupants/source-4dof.textproto (the source study's table 2.2), integrated in relative
 * coordinates q_r = q - z_floor with classic Runge-Kutta (RK4) on 20 substeps per communication
 * step and the floor acceleration interpolated linearly from its value and derivative (the FMU
 * can interpolate inputs). Built with -DBUSRIDE_FAIL_AT_S=T it fails fmi2DoStep from t = T on,
 * logging why: the error path of the master. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "busride/occupant/fmi2.h"

#define N 4 /* seat, pelvis, chest, head */
enum { SEAT, PELVIS, CHEST, HEAD };
/* Value references (modelDescription.xml). */
enum {
  VR_FLOOR_ACC = 0,
  VR_FLOOR_VEL = 1,
  VR_FLOOR_Z = 2,
  VR_ACC0 = 10, /* seat, pelvis, chest, head .acc_z: 10..13 */
  VR_FORCE = 14,
  VR_MASS = 20
};

static const double mass[N] = {15.0, 40.0, 15.0, 5.0};
/* Links: (mass, parent or -1 for the floor, k, c). */
static const struct {
  int mass, parent;
  double k, c;
} links[] = {{SEAT, -1, 7000.0, 900.0},
             {PELVIS, SEAT, 40000.0, 2500.0},
             {CHEST, PELVIS, 35000.0, 750.0},
             {HEAD, PELVIS, 130000.0, 250.0}};
#define LINKS (sizeof links / sizeof links[0])

typedef struct {
  double q[N], v[N]; /* relative displacement and velocity */
  double a_floor, a_floor_slope, vel_floor, z_floor;
  double t;
  const fmi2CallbackFunctions* cb;
  char name[128];
} instance;

/* Relative accelerations: M q'' + C q' + K q = -M 1 a_floor. */
static void accelerations(const double* q, const double* v, double a_floor, double* out) {
  double f[N];
  for (int i = 0; i < N; ++i) f[i] = -mass[i] * a_floor;
  for (unsigned l = 0; l < LINKS; ++l) {
    const int i = links[l].mass, p = links[l].parent;
    const double dq = q[i] - (p >= 0 ? q[p] : 0.0), dv = v[i] - (p >= 0 ? v[p] : 0.0);
    const double force = links[l].k * dq + links[l].c * dv;
    f[i] -= force;
    if (p >= 0) f[p] += force;
  }
  for (int i = 0; i < N; ++i) out[i] = f[i] / mass[i];
}

static double seat_force(const instance* s) {
  /* The seat link pulls the floor up when stretched: k q_seat + c q'_seat, positive up. */
  return links[0].k * s->q[SEAT] + links[0].c * s->v[SEAT];
}

const char* fmi2GetVersion(void) {
  return "2.0";
}
const char* fmi2GetTypesPlatform(void) {
  return "default";
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions* cb, fmi2Boolean visible,
                              fmi2Boolean logging) {
  (void)res, (void)visible, (void)logging;
  if (type != fmi2CoSimulation || !guid || strcmp(guid, "{busride-test-source4dof}") != 0)
    return NULL;
  instance* s = (instance*)calloc(1, sizeof(instance));
  if (!s) return NULL;
  s->cb = cb;
  snprintf(s->name, sizeof s->name, "%s", name ? name : "");
  return s;
}

void fmi2FreeInstance(fmi2Component c) {
  free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start,
                               fmi2Boolean sd, fmi2Real stop) {
  (void)td, (void)tol, (void)sd, (void)stop;
  ((instance*)c)->t = start;
  return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  (void)c;
  return fmi2OK;
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  (void)c;
  return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) {
  (void)c;
  return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
  instance* s = (instance*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] == VR_FLOOR_ACC)
      s->a_floor = value[i], s->a_floor_slope = 0.0;
    else if (vr[i] == VR_FLOOR_VEL)
      s->vel_floor = value[i];
    else if (vr[i] == VR_FLOOR_Z)
      s->z_floor = value[i];
    else
      return fmi2Error;
  }
  return fmi2OK;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
  instance* s = (instance*)c;
  for (size_t i = 0; i < n; ++i) {
    if (order[i] != 1) return fmi2Error;
    if (vr[i] == VR_FLOOR_ACC) s->a_floor_slope = value[i];
  }
  return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
  instance* s = (instance*)c;
  double acc[N];
  accelerations(s->q, s->v, s->a_floor, acc);
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] >= VR_ACC0 && vr[i] < VR_ACC0 + N)
      value[i] = acc[vr[i] - VR_ACC0] + s->a_floor;
    else if (vr[i] == VR_FORCE)
      value[i] = seat_force(s);
    else if (vr[i] == VR_MASS)
      value[i] = 75.0;
    else if (vr[i] == VR_FLOOR_ACC)
      value[i] = s->a_floor;
    else
      return fmi2Error;
  }
  return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
  (void)no_prior;
  instance* s = (instance*)c;
#ifdef BUSRIDE_FAIL_AT_S
  if (t >= BUSRIDE_FAIL_AT_S) {
    if (s->cb && s->cb->logger)
      s->cb->logger(s->cb->componentEnvironment, s->name, fmi2Error, "test",
                    "the test FMU fails on purpose at t = %.3f s", t);
    return fmi2Error;
  }
#endif
  const int sub = 20;
  const double dt = h / sub;
  for (int j = 0; j < sub; ++j) {
    const double t0 = j * dt;
    const double a0 = s->a_floor + s->a_floor_slope * t0;
    const double am = s->a_floor + s->a_floor_slope * (t0 + 0.5 * dt);
    const double a1 = s->a_floor + s->a_floor_slope * (t0 + dt);
    double k1q[N], k1v[N], k2q[N], k2v[N], k3q[N], k3v[N], k4q[N], k4v[N], q[N], v[N];
    for (int i = 0; i < N; ++i) k1q[i] = s->v[i];
    accelerations(s->q, s->v, a0, k1v);
    for (int i = 0; i < N; ++i)
      q[i] = s->q[i] + 0.5 * dt * k1q[i], v[i] = s->v[i] + 0.5 * dt * k1v[i];
    for (int i = 0; i < N; ++i) k2q[i] = v[i];
    accelerations(q, v, am, k2v);
    for (int i = 0; i < N; ++i)
      q[i] = s->q[i] + 0.5 * dt * k2q[i], v[i] = s->v[i] + 0.5 * dt * k2v[i];
    for (int i = 0; i < N; ++i) k3q[i] = v[i];
    accelerations(q, v, am, k3v);
    for (int i = 0; i < N; ++i) q[i] = s->q[i] + dt * k3q[i], v[i] = s->v[i] + dt * k3v[i];
    for (int i = 0; i < N; ++i) k4q[i] = v[i];
    accelerations(q, v, a1, k4v);
    for (int i = 0; i < N; ++i) {
      s->q[i] += dt / 6.0 * (k1q[i] + 2 * k2q[i] + 2 * k3q[i] + k4q[i]);
      s->v[i] += dt / 6.0 * (k1v[i] + 2 * k2v[i] + 2 * k3v[i] + k4v[i]);
    }
  }
  /* The input at the end of the step, as the master will set it next. */
  s->a_floor += s->a_floor_slope * h;
  s->t = t + h;
  return fmi2OK;
}
