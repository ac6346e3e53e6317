// The articulated-body solve of the shim's step (shim.c): the smooth
// acceleration without building or factorizing the mass matrix. Internal
// to the shim (not in shim.h, which bindgen reads).
#ifndef CCMJ_ARTICULATED_H
#define CCMJ_ARTICULATED_H

#include <mujoco/mujoco.h>

// x = (M + h_damp diag(damping)) \ f in O(nv) from d's cinert and cdof
// (mj_comPos must have run); see articulated.c. Uses d's stack.
void ccmj_articulated_solve(const mjModel* m, mjData* d, mjtNum h_damp, mjtNum* x,
                            const mjtNum* f);

#endif
