//! Python bindings of complexity-curriculum: the Rust environments behind
//! the Gymnasium classes of `python/complexity_curriculum/`, which add the
//! spaces, seeding and autoreset rules in Python. The physics, observation
//! and recording stay the Rust crate's, so Python and the CLI simulate the
//! very same thing.

mod args;
mod errors;
mod frames;
mod single;
mod vector;

use complexity_curriculum::record::FRAME_SIZE_PX;
use pyo3::prelude::*;

/// The observation layout of `task`: (field, start, end, meaning) in order.
#[pyfunction]
fn layout(task: &str) -> PyResult<Vec<(String, usize, usize, String)>> {
    let task = args::task(task)?;
    Ok(task
        .layout()
        .ranges()
        .map(|(f, r)| (f.name.to_string(), r.start, r.end, f.doc.to_string()))
        .collect())
}

/// The extension module `complexity_curriculum._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<single::EnvCore>()?;
    m.add_class::<vector::VecCore>()?;
    m.add_function(wrap_pyfunction!(layout, m)?)?;
    m.add_function(wrap_pyfunction!(frames::read_recording, m)?)?;
    m.add("FRAME_SIZE_PX", FRAME_SIZE_PX)?;
    m.add("MAX_SEGMENTS", complexity_curriculum::arm::MAX_SEGMENTS)?;
    Ok(())
}
