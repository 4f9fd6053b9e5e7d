/* A small FMI 2.0 co-simulation master (README "FMUs of busride's models"): runs an unpacked
 * FMU from t = 0 to STOP with steps of H and prints the chosen outputs at every communication
 * point as CSV (time, then one column per value reference, full precision).
 *
 *   unzip -q chain.fmu -d chain
 *   fmu_master chain 2 0.001 VR...
 *
 * The FMU has no inputs here (the chain FMU); a master of road, vehicle and occupant FMUs also
 * calls fmi2SetReal and fmi2SetRealInputDerivatives before each fmi2DoStep (README). */
#define _DEFAULT_SOURCE /* realpath */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "busride/fmu/fmi2_cosimulation.h"

/* The value of attribute `name` in the first place it occurs in `xml` (a crude reading that
 * serves modelDescription.xml's guid and modelIdentifier). */
static int attribute(const char* xml, const char* name, char* value, size_t size) {
  char key[64];
  snprintf(key, sizeof key, "%s=\"", name);
  const char* at = strstr(xml, key);
  if (!at) return 0;
  at += strlen(key);
  const char* end = strchr(at, '"');
  if (!end || (size_t)(end - at) >= size) return 0;
  memcpy(value, at, (size_t)(end - at));
  value[end - at] = 0;
  return 1;
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
  (void)env;
  va_list args;
  va_start(args, message);
  fprintf(stderr, "%s [%s, status %d]: ", instance, category, (int)status);
  vfprintf(stderr, message, args);
  fprintf(stderr, "\n");
  va_end(args);
}

int main(int argc, char** argv) {
  if (argc < 5) {
    fprintf(stderr, "usage: %s UNPACKED_FMU_DIR STOP_S STEP_S VR...\n", argv[0]);
    return 2;
  }
  char dir[4096]; /* absolute: the resources' file:// URI needs it */
  if (!realpath(argv[1], dir)) return perror(argv[1]), 1;
  const double stop = atof(argv[2]), h = atof(argv[3]);
  char path[8192], guid[128], id[128], resources[8192];
  snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
  FILE* f = fopen(path, "rb");
  if (!f) return perror(path), 1;
  static char xml[1 << 20];
  xml[fread(xml, 1, sizeof xml - 1, f)] = 0;
  fclose(f);
  if (!attribute(xml, "guid", guid, sizeof guid) ||
      !attribute(xml, "modelIdentifier", id, sizeof id))
    return fprintf(stderr, "%s: no guid or modelIdentifier\n", path), 1;

  snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
  void* lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (!lib) return fprintf(stderr, "%s\n", dlerror()), 1;
#define FMI(name) ((name##TYPE*)dlsym(lib, #name))
  fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
  snprintf(resources, sizeof resources, "file://%s/resources", dir);
  fmi2Component c =
      FMI(fmi2Instantiate)("example", fmi2CoSimulation, guid, resources, &callbacks, 0, 0);
  if (!c) return 1;
  const size_t n = (size_t)(argc - 4);
  fmi2ValueReference* vr = malloc(n * sizeof *vr);
  fmi2Real* y = malloc(n * sizeof *y);
  for (size_t i = 0; i < n; ++i) vr[i] = (fmi2ValueReference)strtoul(argv[4 + i], NULL, 10);

  int rc = 0;
  if (FMI(fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2True, stop) != fmi2OK ||
      FMI(fmi2EnterInitializationMode)(c) != fmi2OK || FMI(fmi2ExitInitializationMode)(c) != fmi2OK)
    rc = 1;
  /* t_k = k·h: no drift of the communication points. */
  const long steps = (long)(stop / h + 0.5);
  for (long k = 0; rc == 0 && k <= steps; ++k) {
    if (k > 0 && FMI(fmi2DoStep)(c, (double)(k - 1) * h, h, fmi2True) != fmi2OK) rc = 1;
    if (rc == 0 && FMI(fmi2GetReal)(c, vr, n, y) != fmi2OK) rc = 1;
    if (rc != 0) break;
    printf("%.9f", (double)k * h);
    for (size_t i = 0; i < n; ++i) printf(",%.17g", y[i]);
    printf("\n");
  }
  if (rc == 0) FMI(fmi2Terminate)(c);
  FMI(fmi2FreeInstance)(c);
  free(vr);
  free(y);
  dlclose(lib);
  return rc;
}
