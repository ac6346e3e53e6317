//! One env step (10 ms of simulated time, random actions) against the bare
//! `mj_step` calls it wraps (the same ramped controls and resets), per
//! task and N, one thread: `cargo bench --bench env_step`.

use complexity_curriculum::config::Config;
use complexity_curriculum::env::EnvModel;
use complexity_curriculum::env::RawPhysics;
use complexity_curriculum::task::TaskKind;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Duration;

mod common;

fn env_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_step");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for task in TaskKind::ALL {
        for n in [2usize, 5, 10, 20] {
            let model = EnvModel::build(&Config::default_for(task), n).expect("scene builds");
            let id = BenchmarkId::new(format!("{}/env", task.name()), n);
            common::bench_env_step(&mut group, id, &model);
            // The same physics without the env: same ramp, same resets.
            let actions = common::random_actions();
            let mut k = 0;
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
