// See shim.h. The jump buffer and messages are thread-local: environments
// step on several threads and each must get its own error back.
#include "shim.h"

#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CCMJ_MSG_LEN 1024

static __thread jmp_buf* ccmj_jump = NULL;
static __thread char ccmj_error_msg[CCMJ_MSG_LEN];
static __thread char ccmj_warning_msg[CCMJ_MSG_LEN];
static __thread int ccmj_warning_count = 0;

static void ccmj_error_handler(const char* msg) {
  strncpy(ccmj_error_msg, msg ? msg : "unknown MuJoCo error", CCMJ_MSG_LEN - 1);
  ccmj_error_msg[CCMJ_MSG_LEN - 1] = '\0';
  if (ccmj_jump) {
    longjmp(*ccmj_jump, 1);
  }
  // An error outside a guarded call: returning would run on in corrupted
  // state, and MuJoCo's default handler would block on stdin. Stop loudly.
  fprintf(stderr, "fatal MuJoCo error outside a guarded call: %s\n", ccmj_error_msg);
  abort();
}

static void ccmj_warning_handler(const char* msg) {
  strncpy(ccmj_warning_msg, msg ? msg : "", CCMJ_MSG_LEN - 1);
  ccmj_warning_msg[CCMJ_MSG_LEN - 1] = '\0';
  ccmj_warning_count++;
}

void ccmj_init(void) {
  mju_user_error = ccmj_error_handler;
  mju_user_warning = ccmj_warning_handler;
}

const char* ccmj_last_error(void) { return ccmj_error_msg; }

int ccmj_take_warnings(char* buf, int buflen) {
  int n = ccmj_warning_count;
  if (buf && buflen > 0) {
    strncpy(buf, ccmj_warning_msg, (size_t)buflen - 1);
    buf[buflen - 1] = '\0';
  }
  ccmj_warning_count = 0;
  ccmj_warning_msg[0] = '\0';
  return n;
}

// Runs BODY under a thread-local jump buffer; evaluates to 1 when mju_error
// jumped back, 0 otherwise. Nested guards restore the outer buffer.
#define CCMJ_GUARDED(BODY)                 \
  do {                                     \
    jmp_buf here;                          \
    jmp_buf* outer = ccmj_jump;            \
    ccmj_error_msg[0] = '\0';              \
    if (setjmp(here) != 0) {               \
      ccmj_jump = outer;                   \
      return 1;                            \
    }                                      \
    ccmj_jump = &here;                     \
    BODY;                                  \
    ccmj_jump = outer;                     \
    return 0;                              \
  } while (0)

static int ccmj_load_guarded(const char* xml, int xml_len, mjVFS* vfs,
                             mjModel** out, char* err, int errlen) {
  CCMJ_GUARDED({
    const char* name = "model.xml";
    int rc = mj_makeEmptyFileVFS(vfs, name, xml_len);
    if (rc != 0) {
      snprintf(err, (size_t)errlen, "cannot create in-memory file (code %d)", rc);
      *out = NULL;
    } else {
      int idx = mj_findFileVFS(vfs, name);
      memcpy(vfs->filedata[idx], xml, (size_t)xml_len);
      *out = mj_loadXML(name, vfs, err, errlen);
    }
  });
}

mjModel* ccmj_load_xml(const char* xml, int xml_len, char* err, int errlen) {
  if (err && errlen > 0) err[0] = '\0';
  // mjVFS is about 2 MB: never on the stack.
  mjVFS* vfs = (mjVFS*)malloc(sizeof(mjVFS));
  if (!vfs) {
    snprintf(err, (size_t)errlen, "out of memory allocating the VFS");
    return NULL;
  }
  mj_defaultVFS(vfs);
  mjModel* model = NULL;
  int failed = ccmj_load_guarded(xml, xml_len, vfs, &model, err, errlen);
  mj_deleteVFS(vfs);
  free(vfs);
  if (failed) {
    snprintf(err, (size_t)errlen, "%s", ccmj_error_msg);
    return NULL;
  }
  if (!model && err && err[0] == '\0') {
    snprintf(err, (size_t)errlen, "mj_loadXML failed without a message");
  }
  return model;
}

int ccmj_make_data(const mjModel* m, mjData** out) { CCMJ_GUARDED(*out = mj_makeData(m)); }

int ccmj_step(const mjModel* m, mjData* d) { CCMJ_GUARDED(mj_step(m, d)); }

int ccmj_step_n(const mjModel* m, mjData* d, int n) {
  CCMJ_GUARDED(for (int i = 0; i < n; i++) mj_step(m, d));
}

int ccmj_forward(const mjModel* m, mjData* d) { CCMJ_GUARDED(mj_forward(m, d)); }

int ccmj_euler_step_eligible(const mjModel* m) {
  // The written-out step below is mj_step's Euler exactly when nothing it
  // leaves out applies: activations, sensors, energy, forward-inverse
  // comparison, user callbacks.
  if (m->opt.integrator != mjINT_EULER) return 0;
  if (m->opt.enableflags & (mjENBL_ENERGY | mjENBL_FWDINV)) return 0;
  if (m->na > 0 || m->nsensor > 0) return 0;
  if (mjcb_control || mjcb_passive || mjcb_act_bias || mjcb_act_gain || mjcb_act_dyn) return 0;
  return 1;
}

int ccmj_island_eligible(const mjModel* m) {
  // Every constraint row must come from a contact: a joint limit, an
  // equality or a friction loss on the arm would have to be solved with it.
  if (!ccmj_euler_step_eligible(m)) return 0;
  if (m->neq > 0) return 0;
  for (int i = 0; i < m->njnt; i++)
    if (m->jnt_limited[i]) return 0;
  for (int i = 0; i < m->ntendon; i++)
    if (m->tendon_limited[i] || m->tendon_frictionloss[i] > 0) return 0;
  for (int i = 0; i < m->nv; i++)
    if (m->dof_frictionloss[i] > 0) return 0;
  return 1;
}

int ccmj_folded_euler_eligible(const mjModel* m) {
  // Nothing may create a constraint row (nefc stays 0): then folding the
  // damping into M changes nothing but the number of factorizations.
  return ccmj_island_eligible(m) && (m->opt.disableflags & mjDSBL_CONTACT);
}

// MuJoCo's own timers (TM_START / TM_END of 2.2's engine_macro.h) for the
// sections this step runs itself: they record only while mjcb_time is set.
#define CCMJ_TM_START(t) mjtNum t = mjcb_time ? mjcb_time() : 0
#define CCMJ_TM_END(t, which)                        \
  do {                                               \
    if (mjcb_time) {                                 \
      d->timer[which].duration += mjcb_time() - (t); \
      d->timer[which].number++;                      \
    }                                                \
  } while (0)

// Every contact is a resting one: it touches one of the `count` geoms from
// `resting` on (the floor, which only the block touches; the palm's ring,
// which only the cube touches).
static int ccmj_is_resting(int geom, int resting, int count) {
  return geom >= resting && geom < resting + count;
}
static int ccmj_only_resting_contacts(const mjData* d, int resting, int count) {
  for (int i = 0; i < d->ncon; i++)
    if (!ccmj_is_resting(d->contact[i].geom1, resting, count) &&
        !ccmj_is_resting(d->contact[i].geom2, resting, count))
      return 0;
  return 1;
}

// mj_fwdPosition's stages up to collision: kinematics, the mass matrix
// (the damping folded in when asked) and its factorization, collision.
static void ccmj_position_front(const mjModel* m, mjData* d, int fold) {
  const mjtNum h = m->opt.timestep;
  CCMJ_TM_START(t);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_camlight(m, d);
  mj_tendon(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_KINEMATICS);
  t = mjcb_time ? mjcb_time() : 0;
  mj_crb(m, d);
  if (fold)
    for (int i = 0; i < m->nv; i++) d->qM[m->dof_Madr[i]] += h * m->dof_damping[i];
  mj_factorM(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_INERTIA);
  t = mjcb_time ? mjcb_time() : 0;
  mj_collision(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_COLLISION);
}

// mj_forward's stages after collision, with `solver_m` (m or its solver
// twin) for the constraint projection and solve; the position stage's
// timer, started at t_position, ends after the projection.
static void ccmj_forward_back(const mjModel* m, const mjModel* solver_m, mjData* d,
                              mjtNum t_position) {
  CCMJ_TM_START(t);
  mj_makeConstraint(m, d);
  mj_transmission(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_MAKE);
  t = mjcb_time ? mjcb_time() : 0;
  mj_projectConstraint(solver_m, d);
  CCMJ_TM_END(t, mjTIMER_POS_PROJECT);
  CCMJ_TM_END(t_position, mjTIMER_POSITION);
  mj_fwdVelocity(m, d);
  mj_fwdActuation(m, d);
  mj_fwdAcceleration(m, d);
  mj_fwdConstraint(solver_m, d);
}

#define CCMJ_ISLAND_FAIL(...)                     \
  do {                                            \
    snprintf(err, (size_t)errlen, __VA_ARGS__);   \
    return 1;                                     \
  } while (0)

static int ccmj_same(const mjtNum* a, const mjtNum* b, int n) {
  for (int i = 0; i < n; i++)
    if (mju_abs(a[i] - b[i]) > 1e-12 * (1 + mju_abs(a[i]))) return 0;
  return 1;
}

// The geom of `full` named as island geom `g`, or -1.
static int ccmj_full_geom(const mjModel* full, const mjModel* island, int g) {
  const char* name = mj_id2name(island, mjOBJ_GEOM, g);
  return name ? mj_name2id(full, mjOBJ_GEOM, name) : -1;
}

int ccmj_island_prepare(const mjModel* full, mjModel* island, int full_joint, char* err,
                        int errlen) {
  if (full_joint < 0 || full_joint >= full->njnt) CCMJ_ISLAND_FAIL("no joint %d", full_joint);
  const int body = full->jnt_bodyid[full_joint];
  const char* body_name = mj_id2name(full, mjOBJ_BODY, body);
  if (!body_name) CCMJ_ISLAND_FAIL("the island's body has no name");
  // One body with one joint, its own kinematic tree in the full model.
  if (full->body_parentid[body] != 0 || full->body_jntnum[body] != 1)
    CCMJ_ISLAND_FAIL("body %s is not a root body with one joint", body_name);
  for (int b = 1; b < full->nbody; b++)
    if (b != body && full->body_rootid[b] == body)
      CCMJ_ISLAND_FAIL("body %s carries other bodies", body_name);
  if (island->njnt != 1 || island->nv > 6 || island->nu > 0 || island->neq > 0)
    CCMJ_ISLAND_FAIL("the island model must be one body with one joint and no actuators");
  const int ib = island->jnt_bodyid[0];
  const char* ib_name = mj_id2name(island, mjOBJ_BODY, ib);
  if (!ib_name || strcmp(ib_name, body_name) != 0)
    CCMJ_ISLAND_FAIL("the island's moving body is not %s", body_name);
  if (island->jnt_type[0] != full->jnt_type[full_joint] ||
      island->nv != full->body_dofnum[body])
    CCMJ_ISLAND_FAIL("the island's joint differs from %s's", body_name);
  if (!ccmj_same(&island->body_mass[ib], &full->body_mass[body], 1) ||
      !ccmj_same(island->body_inertia + 3 * ib, full->body_inertia + 3 * body, 3) ||
      !ccmj_same(island->body_ipos + 3 * ib, full->body_ipos + 3 * body, 3) ||
      !ccmj_same(island->body_iquat + 4 * ib, full->body_iquat + 4 * body, 4) ||
      !ccmj_same(island->body_invweight0 + 2 * ib, full->body_invweight0 + 2 * body, 2))
    CCMJ_ISLAND_FAIL("body %s's inertia differs in the island", body_name);
  // The same physics options.
  const mjOption* a = &full->opt;
  const mjOption* o = &island->opt;
  if (a->timestep != o->timestep || !ccmj_same(a->gravity, o->gravity, 3) ||
      !ccmj_same(a->wind, o->wind, 3) || !ccmj_same(a->magnetic, o->magnetic, 3) ||
      a->density != o->density || a->viscosity != o->viscosity || a->impratio != o->impratio ||
      a->tolerance != o->tolerance || a->o_margin != o->o_margin ||
      !ccmj_same(a->o_solref, o->o_solref, mjNREF) || !ccmj_same(a->o_solimp, o->o_solimp, mjNIMP) ||
      a->integrator != o->integrator || a->collision != o->collision || a->cone != o->cone ||
      a->solver != o->solver || a->iterations != o->iterations ||
      a->noslip_iterations != o->noslip_iterations || a->disableflags != o->disableflags ||
      a->enableflags != o->enableflags)
    CCMJ_ISLAND_FAIL("the island's <option> differs from the scene's");
  // Every island geom is the scene's, where the scene has it.
  for (int g = 0; g < island->ngeom; g++) {
    const int fg = ccmj_full_geom(full, island, g);
    if (fg < 0) CCMJ_ISLAND_FAIL("island geom %d is not in the scene", g);
    const int gb = island->geom_bodyid[g], fb = full->geom_bodyid[fg];
    if ((gb == ib) != (fb == body) || (gb == 0) != (fb == 0) ||
        island->geom_type[g] != full->geom_type[fg] ||
        island->geom_condim[g] != full->geom_condim[fg] ||
        !ccmj_same(island->geom_size + 3 * g, full->geom_size + 3 * fg, 3) ||
        !ccmj_same(island->geom_pos + 3 * g, full->geom_pos + 3 * fg, 3) ||
        !ccmj_same(island->geom_quat + 4 * g, full->geom_quat + 4 * fg, 4) ||
        !ccmj_same(island->geom_friction + 3 * g, full->geom_friction + 3 * fg, 3) ||
        !ccmj_same(island->geom_solref + mjNREF * g, full->geom_solref + mjNREF * fg, mjNREF) ||
        !ccmj_same(island->geom_solimp + mjNIMP * g, full->geom_solimp + mjNIMP * fg, mjNIMP) ||
        island->geom_margin[g] != full->geom_margin[fg] ||
        island->geom_gap[g] != full->geom_gap[fg])
      CCMJ_ISLAND_FAIL("geom %s differs in the island", mj_id2name(island, mjOBJ_GEOM, g));
    if (island->geom_contype[g] != full->geom_contype[fg] ||
        island->geom_conaffinity[g] != full->geom_conaffinity[fg])
      CCMJ_ISLAND_FAIL("geom %s collides otherwise in the island",
                       mj_id2name(island, mjOBJ_GEOM, g));
  }
  // Every island pair is the scene's, and the scene has no other pair
  // between island geoms.
  int matched = 0;
  for (int p = 0; p < full->npair; p++) {
    int found = -1;
    for (int q = 0; q < island->npair && found < 0; q++)
      if (ccmj_full_geom(full, island, island->pair_geom1[q]) == full->pair_geom1[p] &&
          ccmj_full_geom(full, island, island->pair_geom2[q]) == full->pair_geom2[p])
        found = q;
    if (found < 0) {
      // A scene pair between two island geoms must be the island's too.
      const char* g1 = mj_id2name(full, mjOBJ_GEOM, full->pair_geom1[p]);
      const char* g2 = mj_id2name(full, mjOBJ_GEOM, full->pair_geom2[p]);
      if (g1 && g2 && mj_name2id(island, mjOBJ_GEOM, g1) >= 0 &&
          mj_name2id(island, mjOBJ_GEOM, g2) >= 0)
        CCMJ_ISLAND_FAIL("the scene's contact pair %s-%s is not in the island", g1, g2);
      continue;
    }
    const int q = found;
    if (island->pair_dim[q] != full->pair_dim[p] ||
        !ccmj_same(island->pair_solref + mjNREF * q, full->pair_solref + mjNREF * p, mjNREF) ||
        !ccmj_same(island->pair_solimp + mjNIMP * q, full->pair_solimp + mjNIMP * p, mjNIMP) ||
        !ccmj_same(island->pair_friction + 5 * q, full->pair_friction + 5 * p, 5) ||
        island->pair_margin[q] != full->pair_margin[p] || island->pair_gap[q] != full->pair_gap[p])
      CCMJ_ISLAND_FAIL("contact pair %d differs in the island", q);
    matched++;
  }
  if (matched != island->npair)
    CCMJ_ISLAND_FAIL("%d of the island's %d contact pairs are in the scene", matched,
                     island->npair);
  // The solver's termination scales its cost by meaninertia * nv: the
  // island's is set so it stops where the whole scene's solve would.
  island->stat.meaninertia = full->stat.meaninertia * full->nv / island->nv;
  return 0;
}

// The resting contacts solved on the island alone: the full model's step
// up to the smooth acceleration without any constraint row (nothing touches
// the arm, so the rows there would all be the island's), then the island's
// own forward from the island body's state, its constrained acceleration
// written back. With M block diagonal over kinematic trees and every row on
// the island's dofs, the full problem separates: the arm's qacc is its
// smooth one, the island's the small problem's, both to the tolerance.
static void ccmj_forward_island(const mjModel* m, const ccmj_island* is, int fold, mjData* d) {
  const mjModel* im = is->m;
  mjData* id = is->d;
  CCMJ_TM_START(t);
  int ncon = d->ncon;
  d->ncon = 0;
  mj_makeConstraint(m, d);
  d->ncon = ncon;
  for (int i = 0; i < ncon; i++) d->contact[i].efc_address = -1;
  mj_transmission(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_MAKE);
  mj_fwdVelocity(m, d);
  mj_fwdActuation(m, d);
  mj_fwdAcceleration(m, d);
  // mj_fwdConstraint without rows: qacc = qacc_smooth, warm start too; the
  // island's warm start is what the last step left for its dofs.
  mjtNum warm[6];
  mju_copy(warm, d->qacc_warmstart + is->dofadr, is->nv);
  mj_fwdConstraint(m, d);
  t = mjcb_time ? mjcb_time() : 0;
  mju_copy(id->qpos, d->qpos + is->qposadr, is->nq);
  mju_copy(id->qvel, d->qvel + is->dofadr, is->nv);
  mju_copy(id->qacc_warmstart, warm, is->nv);
  id->time = d->time;
  CCMJ_TM_START(t_island);
  ccmj_position_front(im, id, fold);
  ccmj_forward_back(im, im, id, t_island);
  mju_copy(d->qacc + is->dofadr, id->qacc, is->nv);
  mju_copy(d->qacc_warmstart + is->dofadr, id->qacc, is->nv);
  mju_copy(d->qfrc_constraint + is->dofadr, id->qfrc_constraint, is->nv);
  d->solver_iter = id->solver_iter;
  CCMJ_TM_END(t, mjTIMER_CONSTRAINT);
}

// mj_step with Euler, written out with 2.2.2's public calls in mj_step's
// order (mj_step / mj_forward / mj_fwdPosition / mj_Euler), with options:
// - fold: M + h diag(damping) is written into qM before its factorization,
//   so mj_fwdAcceleration's solve yields Euler's implicit qacc directly and
//   the step needs one factorization where mj_step makes two (mj_forward's
//   of M, mj_Euler's of M + h diag(damping)). On a scene without
//   constraints this is mj_step exactly. With contacts the constraint
//   solver then works with the damped arm's M + h diag(damping) while the
//   contacts' regularization stays MuJoCo's (from body_invweight0, the
//   undamped mass at qpos0): the implicit damping applied to the soft
//   contact law too, where mj_step solves the contacts for M and damps the
//   result afterwards (the Rust side's StepOptions::fold_contacts).
// - free_m (may be NULL): while every contact is a resting one on the
//   geoms `resting`..`resting + resting_count`, the constraints are solved with free_m, the same model with
//   another solver (PGS: the block's resting contacts alone converge in a
//   few sweeps, where Newton factorizes the whole nv x nv Hessian). Both
//   solve the same problem to the model's tolerance.
// - island (may be NULL; takes precedence over free_m): at such steps the
//   resting body's contacts are solved over its own dofs alone
//   (ccmj_forward_island).
// qM and qacc afterwards hold what this step used.
static void ccmj_euler_step(const mjModel* m, const mjModel* free_m, int resting,
                            int resting_count, const ccmj_island* island, int fold,
                            mjData* d) {
  const mjtNum h = m->opt.timestep;
  CCMJ_TM_START(t_step);
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  CCMJ_TM_START(t_forward);
  CCMJ_TM_START(t_position);
  ccmj_position_front(m, d, fold);
  const int only_resting =
      resting >= 0 && ccmj_only_resting_contacts(d, resting, resting_count);
  if (island && only_resting) {
    CCMJ_TM_END(t_position, mjTIMER_POSITION);
    ccmj_forward_island(m, island, fold, d);
  } else {
    ccmj_forward_back(m, (free_m && only_resting) ? free_m : m, d, t_position);
  }
  CCMJ_TM_END(t_forward, mjTIMER_FORWARD);
  mj_checkAcc(m, d);
  if (fold) {
    mju_addToScl(d->qvel, d->qacc, h, m->nv);
    mj_integratePos(m, d->qpos, d->qvel, h);
    d->time += h;
  } else {
    mj_Euler(m, d);
  }
  CCMJ_TM_END(t_step, mjTIMER_STEP);
}

int ccmj_euler_step_n(const mjModel* m, const mjModel* free_m, int resting, int resting_count,
                      const ccmj_island* island, int fold, mjData* d, int n) {
  CCMJ_GUARDED(for (int i = 0; i < n; i++)
                   ccmj_euler_step(m, free_m, resting, resting_count, island, fold, d));
}

int ccmj_copy_model_with_solver(const mjModel* m, int solver, mjModel** out) {
  CCMJ_GUARDED({
    *out = mj_copyModel(NULL, m);
    if (*out) (*out)->opt.solver = solver;
  });
}

int ccmj_reset_data(const mjModel* m, mjData* d) { CCMJ_GUARDED(mj_resetData(m, d)); }

int ccmj_copy_data(const mjModel* m, const mjData* src, mjData* dst) {
  CCMJ_GUARDED(mj_copyData(dst, m, src));
}

// MuJoCo's timers (mjData.timer) run only while mjcb_time is set; the clock
// is monotonic, in microseconds.
static mjtNum ccmj_clock_us(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (mjtNum)t.tv_sec * 1e6 + (mjtNum)t.tv_nsec * 1e-3;
}

void ccmj_set_timers(int on) { mjcb_time = on ? ccmj_clock_us : NULL; }
