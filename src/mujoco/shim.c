// See shim.h. The jump buffer and messages are thread-local: environments
// step on several threads and each must get its own error back.
#include "shim.h"

#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

int ccmj_folded_euler_eligible(const mjModel* m) {
  // Nothing may create a constraint row (nefc stays 0), activate, sense or
  // ask for a callback: then the step below is mj_step's Euler exactly.
  if (m->opt.integrator != mjINT_EULER) return 0;
  if (!(m->opt.disableflags & mjDSBL_CONTACT)) return 0;
  if (m->opt.enableflags & (mjENBL_ENERGY | mjENBL_FWDINV)) return 0;
  if (m->neq > 0 || m->na > 0 || m->nsensor > 0) return 0;
  if (mjcb_control || mjcb_passive || mjcb_act_bias || mjcb_act_gain || mjcb_act_dyn) return 0;
  for (int i = 0; i < m->njnt; i++)
    if (m->jnt_limited[i]) return 0;
  for (int i = 0; i < m->ntendon; i++)
    if (m->tendon_limited[i] || m->tendon_frictionloss[i] > 0) return 0;
  for (int i = 0; i < m->nv; i++)
    if (m->dof_frictionloss[i] > 0) return 0;
  return 1;
}

// mj_step with Euler on an unconstrained scene, one factorization instead
// of two: mj_forward factorizes M (for qacc = M^-1 f) and mj_Euler then
// factorizes M + h diag(damping) for its implicit damping, throwing the
// first away. Here M + h diag(damping) is written into qM before the one
// mj_factorM, so mj_fwdAcceleration's solve yields Euler's implicit qacc
// directly. Same calls, same order, otherwise (2.2.2's mj_step /
// mj_forward / mj_fwdPosition / mj_Euler); qM and qacc afterwards hold the
// modified matrix and the implicit acceleration.
static void ccmj_folded_euler_step(const mjModel* m, mjData* d) {
  const mjtNum h = m->opt.timestep;
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_camlight(m, d);
  mj_tendon(m, d);
  mj_crb(m, d);
  for (int i = 0; i < m->nv; i++) d->qM[m->dof_Madr[i]] += h * m->dof_damping[i];
  mj_factorM(m, d);
  mj_collision(m, d);
  mj_makeConstraint(m, d);
  mj_transmission(m, d);
  mj_fwdVelocity(m, d);
  mj_fwdActuation(m, d);
  mj_fwdAcceleration(m, d);
  mj_fwdConstraint(m, d);
  mj_checkAcc(m, d);
  mju_addToScl(d->qvel, d->qacc, h, m->nv);
  mj_integratePos(m, d->qpos, d->qvel, h);
  d->time += h;
}

int ccmj_folded_euler_step_n(const mjModel* m, mjData* d, int n) {
  CCMJ_GUARDED(for (int i = 0; i < n; i++) ccmj_folded_euler_step(m, d));
}

int ccmj_reset_data(const mjModel* m, mjData* d) { CCMJ_GUARDED(mj_resetData(m, d)); }

int ccmj_copy_data(const mjModel* m, const mjData* src, mjData* dst) {
  CCMJ_GUARDED(mj_copyData(dst, m, src));
}
