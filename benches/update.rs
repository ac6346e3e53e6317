//! One PPO update on a synthetic rollout, per task's network shape and
//! hyper-parameters and per learner thread count: `cargo bench --bench
//! update`. (`complexity-curriculum bench-update --task T` prints the same
//! update split into its phases, with GFLOP/s.)

use complexity_curriculum::config::Config;
use complexity_curriculum::ppo::{synthetic_rollout, Learner};
use complexity_curriculum::task::TaskKind;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Duration;

/// The CLI's allocator (see `main.rs`), so the figures match `bench-update`.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn update(c: &mut Criterion) {
    let mut group = c.benchmark_group("ppo_update");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_millis(500));
    for task in TaskKind::ALL {
        let config = Config::default_for(task);
        let (od, ad) = (task.layout().dim(), config.act_dim());
        for threads in [1usize, 2] {
            let mut learner = Learner::new(od, ad, &config.ppo, 0).expect("learner");
            if learner.set_update_threads(threads).is_err() {
                continue;
            }
            let buf = synthetic_rollout(&mut learner, 1).expect("rollout");
            let id = BenchmarkId::new(task.name(), format!("{threads}_threads"));
            group.bench_function(id, |b| {
                b.iter(|| learner.update(&buf, 0.0).expect("update"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, update);
criterion_main!(benches);
