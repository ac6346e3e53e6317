// See shim.h. The jump buffer and messages are thread-local: environments
// step on several threads and each must get its own error back.
#include "shim.h"
#include "articulated.h"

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
static void ccmj_kinematics(const mjModel* m, mjData* d) {
  CCMJ_TM_START(t);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_camlight(m, d);
  mj_tendon(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_KINEMATICS);
}
static void ccmj_inertia(const mjModel* m, mjData* d, int fold) {
  const mjtNum h = m->opt.timestep;
  CCMJ_TM_START(t);
  mj_crb(m, d);
  if (fold)
    for (int i = 0; i < m->nv; i++) d->qM[m->dof_Madr[i]] += h * m->dof_damping[i];
  mj_factorM(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_INERTIA);
}
static void ccmj_collision(const mjModel* m, mjData* d) {
  CCMJ_TM_START(t);
  mj_collision(m, d);
  CCMJ_TM_END(t, mjTIMER_POS_COLLISION);
}

// mj_fwdAcceleration; with `articulated`, its solve by the articulated-body
// recursion (articulated.c; the fold's damping on the diagonal), for a step
// that factorized no M.
static void ccmj_fwd_acceleration(const mjModel* m, mjData* d, int articulated) {
  if (!articulated) {
    mj_fwdAcceleration(m, d);
    return;
  }
  CCMJ_TM_START(t);
  const int nv = m->nv;
  mju_sub(d->qfrc_smooth, d->qfrc_passive, d->qfrc_bias, nv);
  mju_addTo(d->qfrc_smooth, d->qfrc_applied, nv);
  mju_addTo(d->qfrc_smooth, d->qfrc_actuator, nv);
  // mj_xfrcAccumulate (2.2.2 does not export it).
  for (int i = 1; i < m->nbody; i++)
    if (!mju_isZero(d->xfrc_applied + 6 * i, 6))
      mj_applyFT(m, d, d->xfrc_applied + 6 * i, d->xfrc_applied + 6 * i + 3, d->xipos + 3 * i, i,
                 d->qfrc_smooth);
  ccmj_articulated_solve(m, d, m->opt.timestep, d->qacc_smooth, d->qfrc_smooth);
  CCMJ_TM_END(t, mjTIMER_ACCELERATION);
}

// mj_forward's stages after collision, with `solver_m` (m or its solver
// twin) for the constraint projection and solve; the position stage's
// timer, started at t_position, ends after the projection.
static void ccmj_forward_back(const mjModel* m, const mjModel* solver_m, mjData* d,
                              mjtNum t_position, int articulated) {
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
  ccmj_fwd_acceleration(m, d, articulated);
  mj_fwdConstraint(solver_m, d);
}

// The island solving this step's contacts (every contact between its
// trees), or -1.
static int ccmj_island_for(const ccmj_island_set* set, const mjData* d) {
  int trees = 0;
  for (int i = 0; i < d->ncon; i++)
    trees |= set->geom_tree[d->contact[i].geom1] | set->geom_tree[d->contact[i].geom2];
  return set->choice[trees];
}

// The island's contacts are the scene's of this step, every one between
// island geoms (the island was chosen so): its pairs are the scene's
// between those geoms, on the same poses (ccmj_island_set_make checks the
// geoms and pairs), so colliding again would find the same contacts. They
// are copied with the island's geom ids. 0 (nothing copied) when one is
// not the island's or they do not fit: the caller then collides.
static int ccmj_island_copy_contacts(const mjModel* im, const ccmj_island* is,
                                     const mjData* d, mjData* id) {
  if (d->ncon > im->nconmax) return 0;
  for (int i = 0; i < d->ncon; i++)
    if (is->geom_of[d->contact[i].geom1] < 0 || is->geom_of[d->contact[i].geom2] < 0) return 0;
  for (int i = 0; i < d->ncon; i++) {
    id->contact[i] = d->contact[i];
    id->contact[i].geom1 = is->geom_of[d->contact[i].geom1];
    id->contact[i].geom2 = is->geom_of[d->contact[i].geom2];
    id->contact[i].efc_address = -1;
  }
  id->ncon = d->ncon;
  return 1;
}

// A step's contacts solved on an island alone: the full model's step up to
// the smooth acceleration without any constraint row (every row would be
// on the island's dofs), then the island's kinematics and mass matrix
// from the island trees' state and warm start, the step's contacts (the
// scene's, copied), its rows' reference acceleration, the full model's smooth
// acceleration and force for its dofs, its constraint solve, and the
// constrained acceleration written back. With M block diagonal over
// kinematic trees and every row on the island's dofs, the full problem
// separates: the other trees' qacc is their smooth one, the island's the
// small problem's, both to the tolerance.
static void ccmj_forward_island(const mjModel* m, const ccmj_island* is, mjData** scratch,
                                int fold, int articulated, mjData* d) {
  const mjModel* im = is->m;
  if (!*scratch) {
    *scratch = mj_makeData(im);
    if (!*scratch) mju_error("could not allocate an island's state");
  }
  mjData* id = *scratch;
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
  ccmj_fwd_acceleration(m, d, articulated);
  // The island's warm start is what the last step left for its dofs.
  for (int i = 0; i < im->nv; i++) id->qacc_warmstart[i] = d->qacc_warmstart[is->dof_map[i]];
  // mj_fwdConstraint without rows: qacc = qacc_smooth everywhere.
  mj_fwdConstraint(m, d);
  t = mjcb_time ? mjcb_time() : 0;
  for (int i = 0; i < im->nq; i++) id->qpos[i] = d->qpos[is->qpos_map[i]];
  for (int i = 0; i < im->nv; i++) id->qvel[i] = d->qvel[is->dof_map[i]];
  id->time = d->time;
  ccmj_kinematics(im, id);
  ccmj_inertia(im, id, fold);
  if (!ccmj_island_copy_contacts(im, is, d, id)) ccmj_collision(im, id);
  mj_makeConstraint(im, id);
  mj_projectConstraint(im, id);
  // Of mj_fwdVelocity the solve reads only the rows' reference
  // acceleration: its smooth force and acceleration are the full model's
  // (below), so the island's passive and bias forces are never used.
  mj_referenceConstraint(im, id);
  for (int i = 0; i < im->nv; i++) {
    id->qfrc_smooth[i] = d->qfrc_smooth[is->dof_map[i]];
    id->qacc_smooth[i] = d->qacc_smooth[is->dof_map[i]];
  }
  mj_fwdConstraint(im, id);
  for (int i = 0; i < im->nv; i++) {
    const int k = is->dof_map[i];
    d->qacc[k] = id->qacc[i];
    d->qacc_warmstart[k] = id->qacc[i];
    d->qfrc_constraint[k] = id->qfrc_constraint[i];
  }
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
// - islands (may be NULL; take precedence over free_m): a step whose
//   contacts are all between the trees of one island (the cube resting on
//   the palm; the cube and the fingers touching it) is solved over that
//   island's dofs alone (ccmj_forward_island).
// - articulated (with fold): a step whose constraint rows need no M of the
//   whole scene (no contact at all; or an island's, which factorizes its
//   own) neither builds nor factorizes M: its smooth acceleration comes
//   from the articulated-body recursion (ccmj_articulated_solve), the same
//   to rounding in O(nv) where a serial chain's M costs O(nv^2) to build
//   and O(nv^3) to factorize. Only on a model whose rows all come from
//   contacts (ccmj_island_eligible), so no contact means no row.
// qacc afterwards holds what this step used; qM too unless the step was
// articulated (then it is stale: mj_forward rebuilds it).
static void ccmj_euler_step(const mjModel* m, const mjModel* free_m, int resting,
                            int resting_count, const ccmj_island_set* islands,
                            mjData** scratch, int fold, int articulated, mjData* d) {
  const mjtNum h = m->opt.timestep;
  CCMJ_TM_START(t_step);
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  CCMJ_TM_START(t_forward);
  CCMJ_TM_START(t_position);
  ccmj_kinematics(m, d);
  ccmj_collision(m, d);
  articulated = articulated && fold;
  int island = islands ? ccmj_island_for(islands, d) : -1;
  if (articulated && d->ncon == 0) island = -1;
  articulated = articulated && (island >= 0 || d->ncon == 0);
  if (!articulated) ccmj_inertia(m, d, fold);
  if (island >= 0) {
    CCMJ_TM_END(t_position, mjTIMER_POSITION);
    ccmj_forward_island(m, &islands->islands[island], &scratch[island], fold, articulated, d);
  } else {
    const int only_resting =
        resting >= 0 && ccmj_only_resting_contacts(d, resting, resting_count);
    ccmj_forward_back(m, (free_m && only_resting) ? free_m : m, d, t_position, articulated);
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
                      const ccmj_island_set* islands, mjData** scratch, int fold,
                      int articulated, mjData* d, int n) {
  CCMJ_GUARDED(for (int i = 0; i < n; i++) ccmj_euler_step(m, free_m, resting, resting_count,
                                                           islands, scratch, fold, articulated,
                                                           d));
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
