// C shim around MuJoCo 2.2: every call that can raise mju_error runs under
// setjmp, and the installed error handler longjmps back, so the Rust side gets
// an error code and message instead of a blocked process or corrupted state.
#ifndef CCMJ_SHIM_H
#define CCMJ_SHIM_H

#include <stddef.h>
#include <mujoco/mujoco.h>

// Installs the error and warning handlers. Idempotent; call before any other
// MuJoCo function.
void ccmj_init(void);

// The last error message of this thread (empty when none).
const char* ccmj_last_error(void);

// Number of warnings this thread has seen since the last call, and the last
// warning's text; reading resets the count.
int ccmj_take_warnings(char* buf, int buflen);

// Compiles MJCF text through a heap-allocated VFS. Returns NULL on failure and
// writes the reason into err.
mjModel* ccmj_load_xml(const char* xml, int xml_len, char* err, int errlen);

// Each returns 0 on success, 1 when mju_error was raised (see ccmj_last_error).
int ccmj_make_data(const mjModel* m, mjData** out);
int ccmj_step(const mjModel* m, mjData* d);
int ccmj_step_n(const mjModel* m, mjData* d, int n);
int ccmj_forward(const mjModel* m, mjData* d);
// 1 when ccmj_folded_euler_step_n is exactly mj_step on this model.
int ccmj_folded_euler_eligible(const mjModel* m);
int ccmj_folded_euler_step_n(const mjModel* m, mjData* d, int n);
int ccmj_reset_data(const mjModel* m, mjData* d);
int ccmj_copy_data(const mjModel* m, const mjData* src, mjData* dst);

#endif
