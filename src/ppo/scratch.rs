use candle_core::{Device, Tensor};
use std::time::Instant;

fn time<F: FnMut() -> candle_core::Result<()>>(name: &str, reps: usize, mut f: F) {
    f().unwrap();
    let mut best = f64::MAX;
    for _ in 0..20 {
        let t = Instant::now();
        for _ in 0..reps {
            f().unwrap();
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e6 / reps as f64);
    }
    println!("{name}: {best:.1} us (best of 20)");
}

#[test]
#[ignore]
fn scratch_small() {
    super::init_threads();
    let dev = Device::Cpu;
    let x = Tensor::randn(0f32, 1.0, (8, 256), &dev).unwrap();
    let x96 = Tensor::randn(0f32, 1.0, (8, 96), &dev).unwrap();
    let w = Tensor::randn(0f32, 0.1, (256, 256), &dev).unwrap();
    let w1 = Tensor::randn(0f32, 0.1, (256, 96), &dev).unwrap();
    let w1t = w1.t().unwrap().contiguous().unwrap();
    let b = Tensor::randn(0f32, 0.1, (256,), &dev).unwrap();
    time("8x256x256 w.t()", 200, || {
        x.matmul(&w.t()?)?;
        Ok(())
    });
    time("8x256x256 w", 200, || {
        x.matmul(&w)?;
        Ok(())
    });
    time("8x96x256 w.t()", 200, || {
        x96.matmul(&w1.t()?)?;
        Ok(())
    });
    time("8x96x256 w [in,out]", 200, || {
        x96.matmul(&w1t)?;
        Ok(())
    });
    time("bias add", 200, || {
        x.broadcast_add(&b)?;
        Ok(())
    });
    time("fast tanh", 200, || {
        super::fast_tanh(&x)?;
        Ok(())
    });
    time("from_slice+to_vec", 200, || {
        let v = vec![0f32; 768];
        let t = Tensor::from_slice(&v, (8, 96), &dev)?;
        t.flatten_all()?.to_vec1::<f32>()?;
        Ok(())
    });
    time("env var read", 2000, || {
        std::hint::black_box(candle_core::utils::get_num_threads());
        Ok(())
    });
    let x512 = Tensor::randn(0f32, 1.0, (512, 256), &dev).unwrap();
    time("512x256x256 w.t()", 20, || {
        x512.matmul(&w.t()?)?;
        Ok(())
    });
    time("512x256x256 w", 20, || {
        x512.matmul(&w)?;
        Ok(())
    });
    time("512x256 ^T x 512x256 (weight grad)", 20, || {
        x512.t()?.matmul(&x512)?;
        Ok(())
    });
}
