// See articulated.h.
#include "articulated.h"

#include <string.h>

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
void ccmj_articulated_solve(const mjModel* m, mjData* d, mjtNum h_damp, mjtNum* x,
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
