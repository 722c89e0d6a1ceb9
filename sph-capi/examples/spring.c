/* Two-way coupling through the C ABI: the plate of tests/data/small_plate.toml on a spring. The
 * program integrates a mass-spring-damper per unit width (M z'' = -k (z - z0) - c z' - (F - F0),
 * F the fluid's force on the plate's top, F0 its value in still water) with the kernel's own
 * time step: before each step it drives the plate to its top and velocity, after it reads the
 * force. The same spring without water (F = F0) beside it: the water damps the plate (waves
 * carry its energy away) and slows it (the water moves with it).
 * Build and run: sph-capi/examples/run.sh. Usage: spring CASE.toml */
#include "sph.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static void check(SphStatus s, const char *what) {
  if (s != SPH_OK) {
    fprintf(stderr, "%s: status %d: %s\n", what, (int)s, sph_last_error());
    exit(1);
  }
}

/* One semi-implicit Euler step of the spring (velocity first). */
typedef struct {
  double z, v;
} Spring;
static const double M = 60.0;      /* plate mass per unit width [kg/m] */
static const double K = 40000.0;   /* stiffness [N/m per m of width] */
static const double C = 50.0;      /* damping [N s/m per m] */
static const double Z0 = 0.03;     /* rest height of the top [m] */
static void spring_step(Spring *s, double load, double dt) {
  s->v += dt * (-K * (s->z - Z0) - C * s->v - load) / M;
  s->z += dt * s->v;
}

/* Peaks of z - z0 (local maxima), the first `max` of them. */
typedef struct {
  double prev2, prev1, t1;
  int n;
  double t[16], a[16];
} Peaks;
static void peaks_add(Peaks *p, double t, double a) {
  if (p->n < 16 && p->prev1 > p->prev2 && p->prev1 >= a && p->prev1 > 0.0) {
    p->t[p->n] = p->t1;
    p->a[p->n] = p->prev1;
    p->n++;
  }
  p->prev2 = p->prev1;
  p->prev1 = a;
  p->t1 = t;
}

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  const char *sets[] = {"plate.motion=spring_motion.csv", "run.t_end=1.0"};
  SphSimulation *sim = NULL;
  check(sph_new_from_file(argv[1], sets, 2, 1, &sim), "sph_new_from_file");
  double f0 = 0.0, top = 0.0, v = 0.0, t_end = 0.0, t = 0.0;
  check(sph_t_end(sim, &t_end), "sph_t_end");
  check(sph_plate_state(sim, &top, &v), "sph_plate_state");
  check(sph_plate_force(sim, &f0), "sph_plate_force");
  Spring wet = {top, 0.0}, dry = {top, 0.0};
  Peaks pw = {0}, pd = {0};
  while (t < t_end) {
    check(sph_drive_plate(sim, wet.z, wet.v), "sph_drive_plate");
    double dt = 0.0, f = 0.0;
    check(sph_step(sim, &dt), "sph_step");
    check(sph_plate_force(sim, &f), "sph_plate_force");
    check(sph_time(sim, &t), "sph_time");
    spring_step(&wet, f - f0, dt);
    spring_step(&dry, 0.0, dt);
    peaks_add(&pw, t, wet.z - Z0);
    peaks_add(&pd, t, dry.z - Z0);
  }
  printf("spring: M %.0f kg/m, k %.0f N/m^2, c %.0f N s/m^2; start %.3f m above rest\n", M, K, C,
         top - Z0);
  printf("%-6s %-22s %-22s\n", "peak", "in water: t [s], A [m]", "dry: t [s], A [m]");
  int n = pw.n > pd.n ? pw.n : pd.n;
  for (int k = 0; k < n; k++) {
    printf("%-6d ", k + 1);
    if (k < pw.n) printf("%8.4f %12.5f  ", pw.t[k], pw.a[k]); else printf("%-22s ", "");
    if (k < pd.n) printf("%8.4f %12.5f", pd.t[k], pd.a[k]);
    printf("\n");
  }
  int ok = pw.n >= 2 && pd.n >= 2 && pw.a[1] / pw.a[0] < pd.a[1] / pd.a[0];
  if (ok) {
    printf("amplitude kept from peak 1 to 2: %.3f in water, %.3f dry\n", pw.a[1] / pw.a[0],
           pd.a[1] / pd.a[0]);
  }
  char hash[SPH_STATE_HASH_LEN];
  check(sph_state_hash(sim, hash, sizeof hash), "sph_state_hash");
  printf("state-hash: %s\n", hash);
  sph_free(sim);
  if (!ok) {
    fprintf(stderr, "expected the water to damp the plate more than the dry spring's damper\n");
    return 1;
  }
  return 0;
}
