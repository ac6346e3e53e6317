//! What the env benches share: a fixed random action stream and the
//! benchmark of one env step on a model.

use complexity_curriculum::env::{Env, EnvModel};
use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, BenchmarkId};
use rand::{Rng, SeedableRng};
use std::sync::Arc;

/// 256 uniform random actions, seed 0.
pub fn random_actions() -> Vec<[f32; 4]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    (0..256)
        .map(|_| std::array::from_fn(|_| rng.gen_range(-1.0..=1.0)))
        .collect()
}

/// Benchmarks one env step (with auto-reset) of `model` under `id`.
pub fn bench_env_step(
    group: &mut BenchmarkGroup<WallTime>,
    id: BenchmarkId,
    model: &Arc<EnvModel>,
) {
    let actions = random_actions();
    let mut env = Env::new(model.clone(), 0, 0).expect("env");
    let mut obs = vec![0.0f32; model.obs_dim()];
    let mut fin = obs.clone();
    env.reset(&mut obs).expect("reset");
    let mut k = 0;
    group.bench_function(id, |b| {
        b.iter(|| {
            k = (k + 1) % actions.len();
            env.step(&actions[k], &mut obs, &mut fin).expect("step")
        })
    });
}
