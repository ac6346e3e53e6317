//! The learner's speed at production size (what `ppo::smoke::timing`, an
//! ignored test, printed before): one PPO update on a full pushing-sized
//! rollout (96 observations, 4 actions, the default 256x256 nets, batch
//! 2048 in 4 minibatches x 10 epochs) and one `act` over 8 envs:
//! `cargo bench --bench ppo_timing`.

use complexity_curriculum::ppo::{synthetic_rollout, Learner, PpoConfig};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Duration;

fn learner_timing(c: &mut Criterion) {
    complexity_curriculum::ppo::init_threads();
    let config = PpoConfig::default();
    let (od, ad) = (96, 4);
    let mut learner = Learner::new(od, ad, &config, 0).expect("learner");
    let buf = synthetic_rollout(&mut learner, 0).expect("rollout");
    let n = config.num_envs;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut group = c.benchmark_group("ppo");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(1));
    group.bench_function(
        format!(
            "update_batch{}_minibatch{}_epochs{}",
            config.batch_size(),
            config.minibatch_size(),
            config.update_epochs
        ),
        |b| b.iter(|| learner.update(&buf, 0.0).expect("update")),
    );
    let obs: Vec<f32> = (0..n * od).map(|_| rng.gen_range(-1.0..1.0)).collect();
    group.bench_function(format!("act_{n}_envs"), |b| {
        b.iter(|| learner.act(&obs, false).expect("act"))
    });
    group.finish();
}

criterion_group!(benches, learner_timing);
criterion_main!(benches);
