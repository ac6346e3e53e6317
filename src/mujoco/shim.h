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
// 1 when ccmj_euler_step_n (fold 0, free_m NULL) is exactly mj_step on
// this model: Euler, no activations, sensors or callbacks.
int ccmj_euler_step_eligible(const mjModel* m);
// 1 when, besides, nothing can create a constraint: then fold 1 is
// mj_step exactly too.
int ccmj_folded_euler_eligible(const mjModel* m);
// Contact islands: models of some of the scene's kinematic trees (the
// cube and the fingers that touch it), each solved alone while every
// contact is between its trees. A tree is a root body with dofs; each has a
// bit. See ccmj_forward_island.
typedef struct {
  const mjModel* m;  // the island model (owned by the caller)
  int* qpos_map;     // m->nq entries: each island qpos's index in the scene
  int* dof_map;      // m->nv entries: each island dof's index in the scene
  int* geom_of;      // per scene geom: its index in the island, or -1
  int trees;         // the scene's trees it holds (their bits)
} ccmj_island;
typedef struct {
  int count;          // islands
  ccmj_island* islands;
  int* geom_tree;     // per scene geom: its tree's bit (0: a static geom)
  int* choice;        // per set of touching trees (1 << tree_bits): the
                      // island solving it (the fewest dofs), or -1
  int tree_bits;
} ccmj_island_set;
// 1 when every constraint row of m can only come from a contact.
int ccmj_island_eligible(const mjModel* m);
// Checks each of `islands` (count models) against `full`: whole kinematic
// trees of it, alike in everything the solve reads (options, bodies,
// joints, geoms, pairs); scales each one's meaninertia so its solver stops
// where the full one would; and makes the set (free with
// ccmj_island_set_free). 0 when all are; 1 with the reason in err.
int ccmj_island_set_make(const mjModel* full, mjModel** islands, int count,
                         ccmj_island_set** out, char* err, int errlen);
void ccmj_island_set_free(ccmj_island_set* set);
// n Euler steps as mj_step takes them, optionally with the damping folded
// into M (fold; mj_step exactly only where nothing can touch) and another solver (free_m's) while every contact touches
// geoms `resting`..`resting + resting_count`; see shim.c.
// With islands (may be NULL), a step whose contacts are all within one
// island's trees solves that island alone; scratch holds a state per island
// (NULL until first needed, then made here; the caller frees them).
// With articulated (and fold; m must be ccmj_island_eligible), a step whose
// rows need no whole-scene M solves for its smooth acceleration in O(nv)
// without building M (the same to rounding).
int ccmj_euler_step_n(const mjModel* m, const mjModel* free_m, int resting, int resting_count,
                      const ccmj_island_set* islands, mjData** scratch, int fold,
                      int articulated, mjData* d, int n);
// A copy of m with opt.solver set to `solver` (mjtSolver).
int ccmj_copy_model_with_solver(const mjModel* m, int solver, mjModel** out);
int ccmj_reset_data(const mjModel* m, mjData* d);
int ccmj_copy_data(const mjModel* m, const mjData* src, mjData* dst);
// Turns MuJoCo's own timers (mjData.timer, microseconds) on or off for every
// thread: they cost a clock read per timed section, so only a profile runs
// with them.
void ccmj_set_timers(int on);

#endif
