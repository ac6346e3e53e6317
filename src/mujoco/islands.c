// Contact islands (shim.h, ccmj_island_set_make): each island model
// checked against the scene in everything its solve reads, and the table
// of which island solves which set of touching trees. The step that uses
// them is in shim.c (ccmj_forward_island).
#include "shim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    free(set->islands[i].geom_of);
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
    out->geom_of = (int*)malloc(sizeof(int) * (size_t)mjMAX(1, full->ngeom));
    if (!out->qpos_map || !out->dof_map || !out->geom_of) CCMJ_ISLAND_FAIL("out of memory");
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
    for (int g = 0; g < full->ngeom; g++) out->geom_of[g] = -1;
    for (int g = 0; g < is->ngeom; g++) out->geom_of[ccmj_full_id(full, is, mjOBJ_GEOM, g)] = g;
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
