//! Renders of short recordings: the expected PNGs, at the documented sizes.
//!
//! Set `RECORD_RENDER_OUT=/some/dir` to keep the images for a look.

mod record_common;

use complexity_curriculum::record::{
    read_recording, render_recording, RecordError, RenderOptions, FILMSTRIP_SIZE_PX, FRAME_SIZE_PX,
};
use record_common::write;
use std::path::{Path, PathBuf};

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert!(bytes.len() > 2000, "{} is nearly empty", path.display());
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}

fn out_dir(tmp: &Path, name: &str) -> PathBuf {
    match std::env::var_os("RECORD_RENDER_OUT") {
        Some(dir) => PathBuf::from(dir).join(name),
        None => tmp.join(name),
    }
}

fn render(task: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("run.mcap");
    write(&file, task, 3, 2, 10);
    let rec = read_recording(&file).unwrap();
    let out = out_dir(tmp.path(), task);
    let opts = RenderOptions {
        episode: 1,
        ..RenderOptions::default()
    };
    let summary = render_recording(&rec, &out, &opts).unwrap();
    assert_eq!(summary.episode, 1);
    // Every 5th of 10 steps plus the last: steps 0, 5, 9.
    let names: Vec<String> = summary
        .frames
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "ep001_frame00000.png",
            "ep001_frame00005.png",
            "ep001_frame00009.png"
        ]
    );
    for f in &summary.frames {
        assert_eq!(png_size(f), FRAME_SIZE_PX);
    }
    assert_eq!(summary.filmstrip, out.join("ep001_filmstrip.png"));
    assert_eq!(png_size(&summary.filmstrip), FILMSTRIP_SIZE_PX);
    assert_eq!(FRAME_SIZE_PX, (640, 640));
    assert_eq!(FILMSTRIP_SIZE_PX, (1280, 1000));
}

#[test]
fn reach_renders() {
    render("planar_reach");
}

#[test]
fn push_renders() {
    render("block_push");
}

#[test]
fn obstacle_renders() {
    render("planar_reach_obstacle");
}

#[test]
fn bad_render_requests_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("run.mcap");
    write(&file, "planar_reach", 1, 1, 3);
    let rec = read_recording(&file).unwrap();
    let out = tmp.path().join("png");
    let missing = RenderOptions {
        episode: 1,
        every: 5,
    };
    assert!(matches!(
        render_recording(&rec, &out, &missing),
        Err(RecordError::InvalidRender(_))
    ));
    let zero = RenderOptions {
        episode: 0,
        every: 0,
    };
    assert!(matches!(
        render_recording(&rec, &out, &zero),
        Err(RecordError::InvalidRender(_))
    ));
}
