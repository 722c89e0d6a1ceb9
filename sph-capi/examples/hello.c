/* The C ABI in a C program: a case from a file with overrides, run to its end time as
 * `sph run` runs it, its state hash printed as `sph run` prints it; a field read into the
 * program's buffer and a checkpoint taken and restored through the program's bytes.
 * Build and run: sph-capi/examples/run.sh (static and dynamic linking, compared with sph run).
 * Usage: hello CASE.toml [KEY=VALUE ...] */
#include "sph.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check(SphStatus s, const char *what) {
  if (s != SPH_OK) {
    fprintf(stderr, "%s: status %d: %s\n", what, (int)s, sph_last_error());
    exit(1);
  }
  return 0;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s CASE.toml [KEY=VALUE ...]\n", argv[0]);
    return 2;
  }
  SphSimulation *sim = NULL;
  check(sph_new_from_file(argv[1], (const char *const *)(argv + 2), (size_t)(argc - 2), 1, &sim),
        "sph_new_from_file");

  /* Half way: a checkpoint into the program's bytes, restored at once (the run goes on bit
   * for bit as it would have). */
  double t_end = 0.0;
  check(sph_t_end(sim, &t_end), "sph_t_end");
  check(sph_advance_to(sim, 0.5 * t_end), "sph_advance_to");
  size_t len = 0, written = 0;
  check(sph_checkpoint_len(sim, &len), "sph_checkpoint_len");
  unsigned char *bytes = malloc(len);
  check(sph_checkpoint(sim, bytes, len, &written), "sph_checkpoint");
  check(sph_restore(sim, bytes, written), "sph_restore");
  free(bytes);

  check(sph_run_to_end(sim), "sph_run_to_end");
  size_t n = 0;
  uint64_t steps = 0;
  double t = 0.0;
  check(sph_particle_count(sim, &n), "sph_particle_count");
  check(sph_steps(sim, &steps), "sph_steps");
  check(sph_time(sim, &t), "sph_time");
  double *y = malloc(n * sizeof *y);
  check(sph_field(sim, SPH_Y, y, n), "sph_field");
  double y_max = 0.0;
  for (size_t k = 0; k < n; k++) {
    if (y[k] > y_max) y_max = y[k];
  }
  free(y);
  char hash[SPH_STATE_HASH_LEN];
  check(sph_state_hash(sim, hash, sizeof hash), "sph_state_hash");
  printf("particles %zu steps %llu t %.6f s highest particle %.4f m\n", n,
         (unsigned long long)steps, t, y_max);
  printf("state-hash: %s\n", hash);
  sph_free(sim);
  return 0;
}
