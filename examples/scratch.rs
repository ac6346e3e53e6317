use complexity_curriculum::arm::*;
use complexity_curriculum::mujoco::*;
use complexity_curriculum::task::*;
use std::sync::Arc;
fn main() {
    let p = SceneParams {
        arm: ArmSpec::default(),
        physics: PhysicsOptions::default(),
        gravity_factor: 0.25,
    };
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args[1].parse().unwrap();
    let mut s = task_scene(TaskKind::BlockPush, n, &p).unwrap();
    s.segments = n;
    let xml = write_scene(&s).unwrap();
    if args.len() > 2 {
        println!("{xml}");
    }
    let m = Arc::new(Model::from_xml(&xml).unwrap());
    println!("{:?}", m);
    let mut d = Data::new(m.clone()).unwrap();
    let t = std::time::Instant::now();
    for _ in 0..2000 {
        d.step().unwrap();
    }
    println!("{:.0} steps/s", 2000.0 / t.elapsed().as_secs_f64());
}
