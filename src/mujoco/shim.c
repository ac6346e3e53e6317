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
static void ccmj_position_front(const mjModel* m, mjData* d, int fold) {
  ccmj_kinematics(m, d);
  ccmj_inertia(m, d, fold);
  ccmj_collision(m, d);
}

// A symmetric 6x6 matrix is stored as its upper triangle, row by row (21
// numbers: (0,0) (0,1) .. (0,5) (1,1) .. (5,5)); written out, the two
// operations the recursion spends its time in need no index tables.

// Adds cinert (mju_mulInertVec's 10 numbers) to a packed spatial inertia.
static void ccmj_add_inertia(mjtNum* restrict A, const mjtNum* restrict i) {
  A[0] += i[0], A[1] += i[3], A[2] += i[4], A[4] -= i[8], A[5] += i[7];
  A[6] += i[1], A[7] += i[5], A[8] += i[8], A[10] -= i[6];
  A[11] += i[2], A[12] -= i[7], A[13] += i[6];
  A[15] += i[9], A[18] += i[9], A[20] += i[9];
}

// U = A S.
static void ccmj_sym_mul(mjtNum* restrict U, const mjtNum* restrict A, const mjtNum* restrict S) {
  U[0] = A[0] * S[0] + A[1] * S[1] + A[2] * S[2] + A[3] * S[3] + A[4] * S[4] + A[5] * S[5];
  U[1] = A[1] * S[0] + A[6] * S[1] + A[7] * S[2] + A[8] * S[3] + A[9] * S[4] + A[10] * S[5];
  U[2] = A[2] * S[0] + A[7] * S[1] + A[11] * S[2] + A[12] * S[3] + A[13] * S[4] + A[14] * S[5];
  U[3] = A[3] * S[0] + A[8] * S[1] + A[12] * S[2] + A[15] * S[3] + A[16] * S[4] + A[17] * S[5];
  U[4] = A[4] * S[0] + A[9] * S[1] + A[13] * S[2] + A[16] * S[3] + A[18] * S[4] + A[19] * S[5];
  U[5] = A[5] * S[0] + A[10] * S[1] + A[14] * S[2] + A[17] * S[3] + A[19] * S[4] + A[20] * S[5];
}

// Ap += Aj - w U^T (w = U / D: the rank-one update of the parent's
// articulated inertia; symmetric, so the upper triangle).
static void ccmj_sym_update(mjtNum* restrict Ap, const mjtNum* restrict Aj,
                            const mjtNum* restrict w, const mjtNum* restrict U) {
  Ap[0] += Aj[0] - w[0] * U[0];
  Ap[1] += Aj[1] - w[0] * U[1];
  Ap[2] += Aj[2] - w[0] * U[2];
  Ap[3] += Aj[3] - w[0] * U[3];
  Ap[4] += Aj[4] - w[0] * U[4];
  Ap[5] += Aj[5] - w[0] * U[5];
  Ap[6] += Aj[6] - w[1] * U[1];
  Ap[7] += Aj[7] - w[1] * U[2];
  Ap[8] += Aj[8] - w[1] * U[3];
  Ap[9] += Aj[9] - w[1] * U[4];
  Ap[10] += Aj[10] - w[1] * U[5];
  Ap[11] += Aj[11] - w[2] * U[2];
  Ap[12] += Aj[12] - w[2] * U[3];
  Ap[13] += Aj[13] - w[2] * U[4];
  Ap[14] += Aj[14] - w[2] * U[5];
  Ap[15] += Aj[15] - w[3] * U[3];
  Ap[16] += Aj[16] - w[3] * U[4];
  Ap[17] += Aj[17] - w[3] * U[5];
  Ap[18] += Aj[18] - w[4] * U[4];
  Ap[19] += Aj[19] - w[4] * U[5];
  Ap[20] += Aj[20] - w[5] * U[5];
}

static mjtNum ccmj_dot6(const mjtNum* restrict a, const mjtNum* restrict b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}

// x = (M + h_damp diag(damping)) \ f in O(nv), without M: Featherstone's
// articulated-body recursion at zero velocity (the bias forces are in f
// already), in MuJoCo's com-based frame, where every body's inertia
// (cinert) and every dof's motion axis (cdof) are expressed at one point
// with world axes, so nothing is transformed between bodies. Each dof is a
// link of its own, a body's inertia hangs on its last dof (a body welded to
// its parent on its nearest moving ancestor's), the armature is on the
// diagonal as mj_crb puts it there. The same as mj_solveM after mj_crb and
// mj_factorM (with the fold's diagonal) to rounding; those two are O(n^2)
// and O(n^3) on a serial chain of n dofs (its M is dense), this is O(n).
static void ccmj_articulated_solve(const mjModel* m, mjData* d, mjtNum h_damp, mjtNum* x,
                                   const mjtNum* f) {
  const int nv = m->nv;
  const int pstack = d->pstack;
  mjtNum* A = mj_stackAlloc(d, 21 * nv);  // articulated inertia per dof (packed)
  mjtNum* p = mj_stackAlloc(d, 6 * nv);   // articulated bias force per dof
  mjtNum* U = mj_stackAlloc(d, 6 * nv);   // A cdof
  mjtNum* a = mj_stackAlloc(d, 6 * nv);   // spatial acceleration after the dof
  mjtNum* Dinv = mj_stackAlloc(d, nv);
  mjtNum* u = mj_stackAlloc(d, nv);
  memset(A, 0, sizeof(mjtNum) * 21 * (size_t)nv);
  memset(p, 0, sizeof(mjtNum) * 6 * (size_t)nv);
  for (int b = 1; b < m->nbody; b++) {
    int q = b;
    while (q > 0 && m->body_dofnum[q] == 0) q = m->body_parentid[q];
    if (q > 0)
      ccmj_add_inertia(A + 21 * (m->body_dofadr[q] + m->body_dofnum[q] - 1), d->cinert + 10 * b);
  }
  // Leaves to roots (a dof's parent has a lower index).
  for (int j = nv - 1; j >= 0; j--) {
    const mjtNum* S = d->cdof + 6 * j;
    mjtNum* Uj = U + 6 * j;
    ccmj_sym_mul(Uj, A + 21 * j, S);
    Dinv[j] = 1 / (ccmj_dot6(S, Uj) + m->dof_armature[j] + h_damp * m->dof_damping[j]);
    u[j] = f[j] - ccmj_dot6(S, p + 6 * j);
    const int parent = m->dof_parentid[j];
    if (parent < 0) continue;
    mjtNum w[6];
    for (int r = 0; r < 6; r++) w[r] = Uj[r] * Dinv[j];
    ccmj_sym_update(A + 21 * parent, A + 21 * j, w, Uj);
    mjtNum* pp = p + 6 * parent;
    const mjtNum* pj = p + 6 * j;
    for (int r = 0; r < 6; r++) pp[r] += pj[r] + w[r] * u[j];
  }
  // Roots to leaves.
  for (int j = 0; j < nv; j++) {
    const int parent = m->dof_parentid[j];
    const mjtNum* S = d->cdof + 6 * j;
    mjtNum* aj = a + 6 * j;
    if (parent < 0) {
      x[j] = u[j] * Dinv[j];
      for (int r = 0; r < 6; r++) aj[r] = S[r] * x[j];
    } else {
      const mjtNum* ap = a + 6 * parent;
      x[j] = (u[j] - ccmj_dot6(U + 6 * j, ap)) * Dinv[j];
      for (int r = 0; r < 6; r++) aj[r] = ap[r] + S[r] * x[j];
    }
  }
  d->pstack = pstack;
}

// mj_fwdAcceleration; with `articulated`, its solve by the recursion above
// (the fold's damping on the diagonal), for a step that factorized no M.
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

#define CCMJ_ISLAND_FAIL(...)                   \
  do {                                          \
    snprintf(err, (size_t)errlen, __VA_ARGS__); \
    return 1;                                   \
  } while (0)

static int ccmj_same(const mjtNum* a, const mjtNum* b, int n) {
  for (int i = 0; i < n; i++)
    if (mju_abs(a[i] - b[i]) > 1e-12 * (1 + mju_abs(a[i]))) return 0;
  return 1;
}

// The object of `full` named as `island`'s object `id`, or -1.
static int ccmj_full_id(const mjModel* full, const mjModel* island, int type, int id) {
  const char* name = mj_id2name(island, type, id);
  return name ? mj_name2id(full, type, name) : -1;
}

// The same physics options.
static int ccmj_same_options(const mjOption* a, const mjOption* o) {
  return a->timestep == o->timestep && ccmj_same(a->gravity, o->gravity, 3) &&
         ccmj_same(a->wind, o->wind, 3) && ccmj_same(a->magnetic, o->magnetic, 3) &&
         a->density == o->density && a->viscosity == o->viscosity &&
         a->impratio == o->impratio && a->tolerance == o->tolerance &&
         a->o_margin == o->o_margin && ccmj_same(a->o_solref, o->o_solref, mjNREF) &&
         ccmj_same(a->o_solimp, o->o_solimp, mjNIMP) && a->integrator == o->integrator &&
         a->collision == o->collision && a->cone == o->cone && a->solver == o->solver &&
         a->iterations == o->iterations && a->noslip_iterations == o->noslip_iterations &&
         a->disableflags == o->disableflags && a->enableflags == o->enableflags;
}

// Bodies and joints: every island body is the scene's (same parent, frame,
// inertia), every joint the scene's (same type, frame, armature, damping);
// fills the island's qpos and dof maps and its tree bits.
static int ccmj_island_bodies(const mjModel* full, const mjModel* is, const int* tree_bit,
                              ccmj_island* out, char* err, int errlen) {
  for (int b = 1; b < is->nbody; b++) {
    const int fb = ccmj_full_id(full, is, mjOBJ_BODY, b);
    const char* name = mj_id2name(is, mjOBJ_BODY, b);
    if (fb < 0) CCMJ_ISLAND_FAIL("island body %s is not in the scene", name ? name : "?");
    const int ip = is->body_parentid[b], fp = full->body_parentid[fb];
    if ((ip == 0) != (fp == 0) || (ip != 0 && ccmj_full_id(full, is, mjOBJ_BODY, ip) != fp) ||
        is->body_jntnum[b] != full->body_jntnum[fb] ||
        is->body_dofnum[b] != full->body_dofnum[fb] ||
        !ccmj_same(is->body_pos + 3 * b, full->body_pos + 3 * fb, 3) ||
        !ccmj_same(is->body_quat + 4 * b, full->body_quat + 4 * fb, 4))
      CCMJ_ISLAND_FAIL("body %s sits otherwise in the island", name);
    if (!ccmj_same(&is->body_mass[b], &full->body_mass[fb], 1) ||
        !ccmj_same(is->body_inertia + 3 * b, full->body_inertia + 3 * fb, 3) ||
        !ccmj_same(is->body_ipos + 3 * b, full->body_ipos + 3 * fb, 3) ||
        !ccmj_same(is->body_iquat + 4 * b, full->body_iquat + 4 * fb, 4) ||
        !ccmj_same(is->body_invweight0 + 2 * b, full->body_invweight0 + 2 * fb, 2))
      CCMJ_ISLAND_FAIL("body %s's inertia differs in the island", name);
    out->trees |= tree_bit[full->body_rootid[fb]];
  }
  for (int j = 0; j < is->njnt; j++) {
    const int fj = ccmj_full_id(full, is, mjOBJ_JOINT, j);
    const char* name = mj_id2name(is, mjOBJ_JOINT, j);
    if (fj < 0) CCMJ_ISLAND_FAIL("island joint %s is not in the scene", name ? name : "?");
    const int t = is->jnt_type[j];
    const int nq = t == mjJNT_FREE ? 7 : t == mjJNT_BALL ? 4 : 1;
    const int nv = t == mjJNT_FREE ? 6 : t == mjJNT_BALL ? 3 : 1;
    const int iq = is->jnt_qposadr[j], fq = full->jnt_qposadr[fj];
    const int id = is->jnt_dofadr[j], fd = full->jnt_dofadr[fj];
    if (t != full->jnt_type[fj] || ccmj_full_id(full, is, mjOBJ_BODY, is->jnt_bodyid[j]) !=
                                       full->jnt_bodyid[fj] ||
        !ccmj_same(is->jnt_pos + 3 * j, full->jnt_pos + 3 * fj, 3) ||
        !ccmj_same(is->jnt_axis + 3 * j, full->jnt_axis + 3 * fj, 3) ||
        !ccmj_same(is->dof_armature + id, full->dof_armature + fd, nv) ||
        !ccmj_same(is->dof_damping + id, full->dof_damping + fd, nv))
      CCMJ_ISLAND_FAIL("joint %s differs in the island", name);
    for (int k = 0; k < nq; k++) out->qpos_map[iq + k] = fq + k;
    for (int k = 0; k < nv; k++) out->dof_map[id + k] = fd + k;
  }
  // Whole trees: every body of the trees it holds (their mass is in M).
  for (int b = 1; b < full->nbody; b++) {
    const char* name = mj_id2name(full, mjOBJ_BODY, b);
    if ((tree_bit[full->body_rootid[b]] & out->trees) &&
        (!name || mj_name2id(is, mjOBJ_BODY, name) < 0))
      CCMJ_ISLAND_FAIL("body %s of the island's trees is not in the island", name ? name : "?");
  }
  return 0;
}

// Geoms and pairs: every island geom is the scene's, every island pair the
// scene's, and the scene has no other pair between island geoms.
static int ccmj_island_contacts(const mjModel* full, const mjModel* is, char* err,
                                int errlen) {
  for (int g = 0; g < is->ngeom; g++) {
    const int fg = ccmj_full_id(full, is, mjOBJ_GEOM, g);
    if (fg < 0) CCMJ_ISLAND_FAIL("island geom %d is not in the scene", g);
    const char* name = mj_id2name(is, mjOBJ_GEOM, g);
    const int gb = is->geom_bodyid[g], fb = full->geom_bodyid[fg];
    if ((gb == 0) != (fb == 0) || (gb != 0 && ccmj_full_id(full, is, mjOBJ_BODY, gb) != fb) ||
        is->geom_type[g] != full->geom_type[fg] ||
        is->geom_condim[g] != full->geom_condim[fg] ||
        !ccmj_same(is->geom_size + 3 * g, full->geom_size + 3 * fg, 3) ||
        !ccmj_same(is->geom_pos + 3 * g, full->geom_pos + 3 * fg, 3) ||
        !ccmj_same(is->geom_quat + 4 * g, full->geom_quat + 4 * fg, 4) ||
        !ccmj_same(is->geom_friction + 3 * g, full->geom_friction + 3 * fg, 3) ||
        !ccmj_same(is->geom_solref + mjNREF * g, full->geom_solref + mjNREF * fg, mjNREF) ||
        !ccmj_same(is->geom_solimp + mjNIMP * g, full->geom_solimp + mjNIMP * fg, mjNIMP) ||
        is->geom_margin[g] != full->geom_margin[fg] || is->geom_gap[g] != full->geom_gap[fg])
      CCMJ_ISLAND_FAIL("geom %s differs in the island", name);
    if (is->geom_contype[g] != full->geom_contype[fg] ||
        is->geom_conaffinity[g] != full->geom_conaffinity[fg])
      CCMJ_ISLAND_FAIL("geom %s collides otherwise in the island", name);
  }
  int matched = 0;
  for (int p = 0; p < full->npair; p++) {
    int q = -1;
    for (int k = 0; k < is->npair && q < 0; k++)
      if (ccmj_full_id(full, is, mjOBJ_GEOM, is->pair_geom1[k]) == full->pair_geom1[p] &&
          ccmj_full_id(full, is, mjOBJ_GEOM, is->pair_geom2[k]) == full->pair_geom2[p])
        q = k;
    if (q < 0) {
      const char* g1 = mj_id2name(full, mjOBJ_GEOM, full->pair_geom1[p]);
      const char* g2 = mj_id2name(full, mjOBJ_GEOM, full->pair_geom2[p]);
      if (g1 && g2 && mj_name2id(is, mjOBJ_GEOM, g1) >= 0 && mj_name2id(is, mjOBJ_GEOM, g2) >= 0)
        CCMJ_ISLAND_FAIL("the scene's contact pair %s-%s is not in the island", g1, g2);
      continue;
    }
    if (is->pair_dim[q] != full->pair_dim[p] ||
        !ccmj_same(is->pair_solref + mjNREF * q, full->pair_solref + mjNREF * p, mjNREF) ||
        !ccmj_same(is->pair_solimp + mjNIMP * q, full->pair_solimp + mjNIMP * p, mjNIMP) ||
        !ccmj_same(is->pair_friction + 5 * q, full->pair_friction + 5 * p, 5) ||
        is->pair_margin[q] != full->pair_margin[p] || is->pair_gap[q] != full->pair_gap[p])
      CCMJ_ISLAND_FAIL("contact pair %d differs in the island", q);
    matched++;
  }
  if (matched != is->npair)
    CCMJ_ISLAND_FAIL("%d of the island's %d contact pairs are in the scene", matched, is->npair);
  return 0;
}

void ccmj_island_set_free(ccmj_island_set* set) {
  if (!set) return;
  for (int i = 0; i < set->count; i++) {
    free(set->islands[i].qpos_map);
    free(set->islands[i].dof_map);
  }
  free(set->islands);
  free(set->geom_tree);
  free(set->choice);
  free(set);
}

// The most trees a scene may have for islands (the choice table has
// 1 << bits entries).
#define CCMJ_ISLAND_TREE_BITS 12

static int ccmj_island_set_fill(const mjModel* full, mjModel** islands, ccmj_island_set* set,
                                int* tree_bit, char* err, int errlen) {
  // A bit per tree with dofs.
  for (int b = 1; b < full->nbody; b++)
    if (full->body_dofnum[b] > 0 && !tree_bit[full->body_rootid[b]]) {
      if (set->tree_bits == CCMJ_ISLAND_TREE_BITS)
        CCMJ_ISLAND_FAIL("more than %d moving trees", CCMJ_ISLAND_TREE_BITS);
      tree_bit[full->body_rootid[b]] = 1 << set->tree_bits++;
    }
  for (int g = 0; g < full->ngeom; g++)
    set->geom_tree[g] = tree_bit[full->body_rootid[full->geom_bodyid[g]]];
  for (int i = 0; i < set->count; i++) {
    mjModel* is = islands[i];
    ccmj_island* out = &set->islands[i];
    out->m = is;
    out->qpos_map = (int*)calloc((size_t)is->nq + 1, sizeof(int));
    out->dof_map = (int*)calloc((size_t)is->nv + 1, sizeof(int));
    if (!out->qpos_map || !out->dof_map) CCMJ_ISLAND_FAIL("out of memory");
    if (!ccmj_island_eligible(is) || is->nu > 0)
      CCMJ_ISLAND_FAIL("island %d has actuators or rows other than contacts", i);
    if (!ccmj_same_options(&full->opt, &is->opt))
      CCMJ_ISLAND_FAIL("island %d's <option> differs from the scene's", i);
    // Room for a contact per pair and its rows: a fuller island would drop
    // contacts the scene keeps.
    int rows = 0;
    for (int q = 0; q < is->npair; q++)
      rows += is->opt.cone == mjCONE_ELLIPTIC ? is->pair_dim[q] : mjMAX(1, 2 * (is->pair_dim[q] - 1));
    if (is->nconmax < is->npair || is->njmax < rows)
      CCMJ_ISLAND_FAIL("island %d has room for %d contacts and %d rows, its pairs need %d and %d", i,
                       is->nconmax, is->njmax, is->npair, rows);
    if (ccmj_island_bodies(full, is, tree_bit, out, err, errlen) ||
        ccmj_island_contacts(full, is, err, errlen))
      return 1;
    // The solver's termination scales its cost by meaninertia * nv: the
    // island's is set so it stops where the whole scene's solve would.
    is->stat.meaninertia = full->stat.meaninertia * full->nv / mjMAX(1, is->nv);
  }
  const int masks = 1 << set->tree_bits;
  set->choice = (int*)malloc(sizeof(int) * (size_t)masks);
  if (!set->choice) CCMJ_ISLAND_FAIL("out of memory");
  for (int k = 0; k < masks; k++) {
    set->choice[k] = -1;
    for (int i = 0; i < set->count; i++)
      if ((set->islands[i].trees & k) == k &&
          (set->choice[k] < 0 || islands[i]->nv < islands[set->choice[k]]->nv))
        set->choice[k] = i;
  }
  return 0;
}

int ccmj_island_set_make(const mjModel* full, mjModel** islands, int count,
                         ccmj_island_set** out, char* err, int errlen) {
  *out = NULL;
  if (!ccmj_island_eligible(full))
    CCMJ_ISLAND_FAIL("islands need Euler and constraint rows from contacts alone");
  ccmj_island_set* set = (ccmj_island_set*)calloc(1, sizeof(ccmj_island_set));
  int* tree_bit = (int*)calloc((size_t)full->nbody, sizeof(int));
  if (set) {
    set->islands = (ccmj_island*)calloc((size_t)mjMAX(1, count), sizeof(ccmj_island));
    set->geom_tree = (int*)calloc((size_t)mjMAX(1, full->ngeom), sizeof(int));
  }
  int rc = 1;
  if (!set || !tree_bit || !set->islands || !set->geom_tree) {
    snprintf(err, (size_t)errlen, "out of memory");
  } else {
    set->count = count;
    rc = ccmj_island_set_fill(full, islands, set, tree_bit, err, errlen);
  }
  free(tree_bit);
  if (rc) {
    ccmj_island_set_free(set);
    return 1;
  }
  *out = set;
  return 0;
}

// The island solving this step's contacts (every contact between its
// trees), or -1.
static int ccmj_island_for(const ccmj_island_set* set, const mjData* d) {
  int trees = 0;
  for (int i = 0; i < d->ncon; i++)
    trees |= set->geom_tree[d->contact[i].geom1] | set->geom_tree[d->contact[i].geom2];
  return set->choice[trees];
}

// A step's contacts solved on an island alone: the full model's step up to
// the smooth acceleration without any constraint row (every row would be
// on the island's dofs), then the island's position stage and velocity
// from the island trees' state and warm start, the full model's smooth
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
  ccmj_position_front(im, id, fold);
  mj_makeConstraint(im, id);
  mj_projectConstraint(im, id);
  mj_fwdVelocity(im, id);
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
