/* Bad calls through the C ABI: each gets its status and a message, never a crash.
 * Built and run by sph-capi/examples/run.sh. Usage: bad_calls CASE.toml */
#include "sph.h"
#include <stdio.h>
#include <string.h>

static int failures = 0;

static void expect(SphStatus got, SphStatus want, const char *what, const char *needle) {
  const char *msg = sph_last_error();
  if (got != want || (needle && !strstr(msg, needle))) {
    printf("FAIL %s: status %d (expected %d), message \"%s\" (expected to contain \"%s\")\n",
           what, (int)got, (int)want, msg, needle ? needle : "");
    failures++;
  } else {
    printf("ok   %s: %d %s\n", what, (int)got, got == SPH_OK ? "" : msg);
  }
}

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  SphSimulation *sim = NULL;
  double t = 0.0;

  /* Null pointers. */
  expect(sph_new_from_file(NULL, NULL, 0, 1, &sim), SPH_ERR_NULL, "null path", "path");
  expect(sph_new_from_file(argv[1], NULL, 0, 1, NULL), SPH_ERR_NULL, "null out_sim", "out_sim");
  expect(sph_new_from_file(argv[1], NULL, 2, 1, &sim), SPH_ERR_NULL, "null overrides", "overrides");
  expect(sph_step(NULL, NULL), SPH_ERR_NULL, "step of null", "sim");
  expect(sph_time(NULL, &t), SPH_ERR_NULL, "time of null", "sim");
  sph_free(NULL);

  /* Wrong cases: a missing file, a bad override, bad TOML. */
  expect(sph_new_from_file("no/such/case.toml", NULL, 0, 1, &sim), SPH_ERR_INPUT, "missing file",
         "no/such/case.toml");
  if (sim != NULL) failures++;
  const char *bad_dx[] = {"dx=-1"};
  expect(sph_new_from_file(argv[1], bad_dx, 1, 1, &sim), SPH_ERR_INPUT, "dx = -1", "dx");
  const char *not_kv[] = {"dx"};
  expect(sph_new_from_file(argv[1], not_kv, 1, 1, &sim), SPH_ERR_INPUT, "override without =",
         "KEY=VALUE");
  expect(sph_new_from_toml("name = [", NULL, NULL, 0, 1, &sim), SPH_ERR_INPUT, "bad TOML",
         "TOML syntax error");

  /* A good simulation, then too-small buffers and bad arguments. */
  expect(sph_new_from_file(argv[1], NULL, 0, 1, &sim), SPH_OK, "good case", NULL);
  if (sim == NULL) return 1;
  size_t n = 0;
  expect(sph_particle_count(sim, &n), SPH_OK, "particle count", NULL);
  double small[4];
  expect(sph_field(sim, SPH_X, small, 4), SPH_ERR_BUFFER, "field into 4 values", "expected at least");
  expect(sph_field(sim, SPH_X, NULL, n), SPH_ERR_NULL, "field into null", "buf");
  char hash[8];
  expect(sph_state_hash(sim, hash, sizeof hash), SPH_ERR_BUFFER, "hash into 8 bytes", "65");
  unsigned char ck[16];
  expect(sph_checkpoint(sim, ck, sizeof ck, NULL), SPH_ERR_BUFFER, "checkpoint into 16 bytes",
         "expected at least");
  expect(sph_restore(sim, ck, sizeof ck), SPH_ERR_CHECKPOINT, "restore of 16 bytes", "checkpoint");
  expect(sph_drive_plate(sim, 1.0, 0.0), SPH_ERR_ARGUMENT, "plate above its range", "range");
  expect(sph_drive_plate(sim, 0.0, 1.0 / 0.0), SPH_ERR_ARGUMENT, "infinite velocity", "finite");
  double p, fill;
  expect(sph_probe(sim, -3.0, 0.1, &p, &fill), SPH_ERR_ARGUMENT, "probe outside", "outside");
  sph_free(sim);

  /* A step after a failure: a speed of sound far too low blows the run up. */
  const char *blow[] = {"c_s=0.3"};
  expect(sph_new_from_file(argv[1], blow, 1, 1, &sim), SPH_OK, "c_s = 0.3", NULL);
  SphStatus s = SPH_OK;
  for (int k = 0; k < 200 && s == SPH_OK; k++) s = sph_step(sim, NULL);
  expect(s, SPH_ERR_NUMERICAL, "the blow-up", "step");
  expect(sph_step(sim, NULL), SPH_ERR_FAILED, "a step after it", "earlier failure");
  char h2[SPH_STATE_HASH_LEN];
  expect(sph_state_hash(sim, h2, sizeof h2), SPH_OK, "the last good state is readable", NULL);
  sph_free(sim);

  printf("%s: %d failure(s)\n", failures ? "FAILED" : "ok", failures);
  return failures ? 1 : 0;
}
