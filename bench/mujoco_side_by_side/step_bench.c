/* Bare mj_step throughput and trajectory agreement of one exported ftquad scene
 * (export_scenes.cpp), with MuJoCo's C API only, so that the same file builds against any
 * MuJoCo version (run.sh builds it against Debian's 2.2.2 and the PyPI wheel's library).
 *
 * Loads DIR/scene.xml, sets the timestep and the heightfield's elevations from DIR/scene.bin
 * after loading (as ftquad's Scene does), then, for each segment in turn (one thread, robot
 * after robot): sets the start state, and for each of the segment's control steps writes
 * the recorded torques into the 12 motors' ctrl and calls mj_step `decimation` times.
 *
 * Throughput: passes over all segments until MIN_SECONDS of wall time have gone; physics
 * steps per second of wall time and per second of this thread's CPU time.
 * Agreement (first pass): qpos after each control step against the reference in scene.bin
 * (Debian's 2.2.2 stepping ftquad's own model), at 0.02 (one control step), 0.1, 0.5 and 1 s.
 *
 * PERTURB (default 0) is added to every qvel of each start state: with the reference's own
 * MuJoCo it measures how far trajectories part from a tiny change alone (the chaos floor
 * against which another version's disagreement is read).
 *
 * STEP_BENCH_DISABLE, if set, is ORed into opt.disableflags (a diagnostic: which of a newer
 * version's default-on features moves its trajectories away).
 *
 * Usage: step_bench DIR [MIN_SECONDS [PERTURB]]; prints one JSON object.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#define NJ 12

static void die(const char* what) {
  fprintf(stderr, "step_bench: %s\n", what);
  exit(1);
}

static void get(FILE* f, void* p, size_t bytes) {
  if (fread(p, 1, bytes, f) != bytes) die("scene.bin is short");
}

static int32_t get_i(FILE* f) {
  int32_t v;
  get(f, &v, sizeof(v));
  return v;
}

static double now(clockid_t clock) {
  struct timespec t;
  clock_gettime(clock, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp_double(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

typedef struct {
  double time;
  double *qpos, *qvel, *act, *qacc_warmstart;
  float* torque; /* [steps, NJ] */
  double* ref;   /* [steps, nq] */
} Segment;

int main(int argc, char** argv) {
  if (argc < 2) die("usage: step_bench DIR [MIN_SECONDS [PERTURB]]");
  const double min_seconds = argc > 2 ? atof(argv[2]) : 3.0;
  const double perturb = argc > 3 ? atof(argv[3]) : 0.0;
  char path[4096], error[1024] = "";

  snprintf(path, sizeof(path), "%s/scene.xml", argv[1]);
  mjModel* m = mj_loadXML(path, NULL, error, sizeof(error));
  if (!m) die(error);

  snprintf(path, sizeof(path), "%s/scene.bin", argv[1]);
  FILE* f = fopen(path, "rb");
  if (!f) die("cannot open scene.bin");
  char magic[4];
  get(f, magic, 4);
  if (memcmp(magic, "FTQS", 4) != 0 || get_i(f) != 1) die("scene.bin: not format 1");
  const int nq = get_i(f), nv = get_i(f), na = get_i(f), nu = get_i(f);
  const int segments = get_i(f), steps = get_i(f), decimation = get_i(f), nhf = get_i(f), root = get_i(f);
  if (nq != m->nq || nv != m->nv || na != m->na || nu != m->nu) die("scene.bin does not match the model's sizes");
  get(f, &m->opt.timestep, sizeof(double));
  const char* disable = getenv("STEP_BENCH_DISABLE");
  if (disable) m->opt.disableflags |= (int)strtol(disable, NULL, 0);
  int motor[NJ];
  for (int j = 0; j < NJ; ++j) motor[j] = get_i(f);
  if (nhf) {
    if (m->nhfield != 1 || m->hfield_nrow[0] * m->hfield_ncol[0] != nhf) die("heightfield size mismatch");
    get(f, m->hfield_data + m->hfield_adr[0], sizeof(float) * nhf);
  }
  Segment* seg = calloc(segments, sizeof(Segment));
  for (int s = 0; s < segments; ++s) {
    Segment* g = &seg[s];
    get(f, &g->time, sizeof(double));
    g->qpos = malloc(sizeof(double) * nq);
    g->qvel = malloc(sizeof(double) * nv);
    g->act = malloc(sizeof(double) * (na ? na : 1));
    g->qacc_warmstart = malloc(sizeof(double) * nv);
    g->torque = malloc(sizeof(float) * steps * NJ);
    g->ref = malloc(sizeof(double) * steps * nq);
    get(f, g->qpos, sizeof(double) * nq);
    get(f, g->qvel, sizeof(double) * nv);
    if (na) get(f, g->act, sizeof(double) * na);
    get(f, g->qacc_warmstart, sizeof(double) * nv);
    get(f, g->torque, sizeof(float) * steps * NJ);
    get(f, g->ref, sizeof(double) * steps * nq);
  }
  fclose(f);

  mjData* d = mj_makeData(m);

  /* The heightfield as this version's collision sees it: rays straight down onto a grid of
   * its vertices, hit heights against the elevation written there (robot lifted away). */
  long hf_rays = 0;
  double hf_err = 0;
  if (nhf) {
    mj_resetData(m, d);
    d->qpos[root + 2] = 1e3;
    mj_forward(m, d);
    int gid = -1;
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_type[g] == mjGEOM_HFIELD) gid = g;
    const int nrow = m->hfield_nrow[0], ncol = m->hfield_ncol[0];
    const mjtNum* size = m->hfield_size;
    const mjtNum* pos = d->geom_xpos + 3 * gid; /* the geom is not rotated */
    for (int r = 1; r < nrow - 1; r += 7)
      for (int c = 1; c < ncol - 1; c += 7) {
        const double z = pos[2] + size[2] * m->hfield_data[m->hfield_adr[0] + r * ncol + c];
        mjtNum pnt[3] = {pos[0] - size[0] + 2 * size[0] * c / (ncol - 1), pos[1] - size[1] + 2 * size[1] * r / (nrow - 1),
                         pos[2] + size[2] + 1};
        mjtNum vec[3] = {0, 0, -1};
        int hit = -1;
#if mjVERSION_HEADER >= 300
        const mjtNum dist = mj_ray(m, d, pnt, vec, NULL, 1, -1, &hit, NULL);
#else
        const mjtNum dist = mj_ray(m, d, pnt, vec, NULL, 1, -1, &hit);
#endif
        const double e = hit == gid ? fabs(pnt[2] - dist - z) : INFINITY;
        if (e > hf_err) hf_err = e;
        ++hf_rays;
      }
  }
  /* Agreement at these control steps (0-based: after step c, time (c + 1) * decimation * dt). */
  const int n_checks = 4;
  const double check_s[4] = {0.02, 0.1, 0.5, 1.0};
  int check_c[4];
  for (int i = 0; i < n_checks; ++i) {
    check_c[i] = (int)lround(check_s[i] / (decimation * m->opt.timestep)) - 1;
    if (check_c[i] >= steps) check_c[i] = steps - 1;
  }
  double* trunk_err = malloc(sizeof(double) * n_checks * segments);
  double max_qpos_err[4] = {0}, max_joint_err[4] = {0};
  long identical_segments = 0;

  long physics_steps = 0, contacts = 0, solver_iters = 0, warnings = 0;
  int passes = 0;
  const double wall0 = now(CLOCK_MONOTONIC), cpu0 = now(CLOCK_THREAD_CPUTIME_ID);
  double wall = 0, cpu = 0;
  do {
    for (int s = 0; s < segments; ++s) {
      const Segment* g = &seg[s];
      mj_resetData(m, d);
      d->time = g->time;
      memcpy(d->qpos, g->qpos, sizeof(double) * nq);
      memcpy(d->qvel, g->qvel, sizeof(double) * nv);
      for (int v = 0; v < nv; ++v) d->qvel[v] += perturb;
      if (na) memcpy(d->act, g->act, sizeof(double) * na);
      memcpy(d->qacc_warmstart, g->qacc_warmstart, sizeof(double) * nv);
      int same = 1;
      for (int c = 0; c < steps; ++c) {
        for (int j = 0; j < NJ; ++j) d->ctrl[motor[j]] = g->torque[c * NJ + j];
        for (int k = 0; k < decimation; ++k) {
          mj_step(m, d);
          if (passes == 0) {
            contacts += d->ncon;
#if mjVERSION_HEADER >= 300
            solver_iters += d->solver_niter[0];
#else
            solver_iters += d->solver_iter;
#endif
          }
        }
        if (passes > 0) continue;
        const double* ref = g->ref + (size_t)c * nq;
        if (memcmp(ref, d->qpos, sizeof(double) * nq) != 0) same = 0;
        for (int i = 0; i < n_checks; ++i) {
          if (check_c[i] != c) continue;
          double dq = 0, dj = 0, dp = 0;
          for (int q = 0; q < nq; ++q) {
            const double e = fabs(d->qpos[q] - ref[q]);
            if (e > dq) dq = e;
            if (q >= root + 7 && e > dj) dj = e;
          }
          for (int q = root; q < root + 3; ++q) dp += (d->qpos[q] - ref[q]) * (d->qpos[q] - ref[q]);
          trunk_err[i * segments + s] = sqrt(dp);
          if (dq > max_qpos_err[i]) max_qpos_err[i] = dq;
          if (dj > max_joint_err[i]) max_joint_err[i] = dj;
        }
      }
      if (passes == 0) {
        identical_segments += same;
        for (int w = 0; w < mjNWARNING; ++w) warnings += d->warning[w].number;
      }
      physics_steps += (long)steps * decimation;
    }
    ++passes;
    wall = now(CLOCK_MONOTONIC) - wall0;
    cpu = now(CLOCK_THREAD_CPUTIME_ID) - cpu0;
  } while (wall < min_seconds);

  const double per_pass = (double)segments * steps * decimation;
  printf("{\"mujoco\": \"%s\", \"header\": %d, \"scene\": \"%s\", \"segments\": %d, \"seconds_per_segment\": %g, "
         "\"perturb_qvel\": %g, \"disableflags\": %d, \"passes\": %d, \"physics_steps\": %ld, \"wall_s\": %.4f, \"cpu_s\": %.4f, "
         "\"steps_per_s_wall\": %.1f, \"steps_per_s_cpu\": %.1f, \"mean_contacts\": %.4f, "
         "\"mean_solver_iterations\": %.4f, \"warnings\": %ld, \"segments_bit_identical_to_reference\": %ld, "
         "\"hfield_vertex_rays\": %ld, \"hfield_vertex_max_err_m\": %.3e",
         mj_versionString(), mjVERSION_HEADER, argv[1], segments, steps * decimation * m->opt.timestep, perturb, m->opt.disableflags, passes,
         physics_steps, wall, cpu, physics_steps / wall, physics_steps / cpu, contacts / per_pass, solver_iters / per_pass,
         warnings, identical_segments, hf_rays, hf_err);
  printf(", \"agreement\": [");
  for (int i = 0; i < n_checks; ++i) {
    double* e = trunk_err + i * segments;
    qsort(e, segments, sizeof(double), cmp_double);
    long under_1mm = 0;
    for (int s = 0; s < segments; ++s) under_1mm += e[s] < 1e-3;
    printf("%s{\"t_s\": %g, \"max_abs_qpos_diff\": %.3e, \"max_abs_joint_diff_rad\": %.3e, "
           "\"trunk_pos_diff_m\": {\"median\": %.3e, \"p90\": %.3e, \"max\": %.3e}, \"segments_trunk_within_1mm\": %ld}",
           i ? ", " : "", (check_c[i] + 1) * decimation * m->opt.timestep, max_qpos_err[i], max_joint_err[i],
           e[segments / 2], e[(int)(0.9 * (segments - 1))], e[segments - 1], under_1mm);
  }
  printf("]}\n");
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
