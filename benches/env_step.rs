//! One env step (10 ms of simulated time, random actions) against the bare
//! `mj_step` calls it wraps (the same ramped controls and resets), per
//! task and N, one thread: `cargo bench --bench env_step`.

use complexity_curriculum::commands::bench_env::RawPhysics;
use complexity_curriculum::config::Config;
use complexity_curriculum::env::{Env, EnvModel};
use complexity_curriculum::task::TaskKind;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use std::time::Duration;

fn env_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_step");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for task in TaskKind::ALL {
        for n in [2usize, 5, 10, 20] {
            let model = EnvModel::build(&Config::default_for(task), n).expect("scene builds");
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
            let actions: Vec<[f32; 4]> = (0..256)
                .map(|_| std::array::from_fn(|_| rng.gen_range(-1.0..=1.0)))
                .collect();
            let mut env = Env::new(model.clone(), 0, 0).expect("env");
            let mut obs = vec![0.0f32; model.obs_dim()];
            let mut fin = obs.clone();
            env.reset(&mut obs).expect("reset");
            let mut k = 0;
            group.bench_function(BenchmarkId::new(format!("{}/env", task.name()), n), |b| {
                b.iter(|| {
                    k = (k + 1) % actions.len();
                    env.step(&actions[k], &mut obs, &mut fin).expect("step")
                })
            });
            // The same physics without the env: same ramp, same resets.
            let mut raw = RawPhysics::new(&model).expect("data");
            group.bench_function(
                BenchmarkId::new(format!("{}/raw_mj_step_x_substeps", task.name()), n),
                |b| {
                    b.iter(|| {
                        k = (k + 1) % actions.len();
                        raw.step_action(&actions[k]).expect("step")
                    })
                },
            );
        }
    }
    group.finish();
}

criterion_group!(benches, env_step);
criterion_main!(benches);
