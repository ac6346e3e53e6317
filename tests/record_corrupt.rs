//! Damaged recordings give errors, never panics.

mod record_common;

use complexity_curriculum::record::{read_recording, RecordError};
use record_common::write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

fn good_file(dir: &Path) -> Vec<u8> {
    let path = dir.join("good.mcap");
    write(&path, "block_push", 3, 2, 10);
    std::fs::read(&path).unwrap()
}

/// `read_recording` of `bytes`, panics caught and reported as such.
fn read_bytes(dir: &Path, bytes: &[u8]) -> Result<Result<(), RecordError>, String> {
    let path = dir.join("damaged.mcap");
    std::fs::write(&path, bytes).unwrap();
    catch_unwind(AssertUnwindSafe(|| read_recording(&path).map(|_| ())))
        .map_err(|_| "read_recording panicked".to_string())
}

#[test]
fn truncated_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = good_file(dir.path());
    assert!(read_bytes(dir.path(), &bytes).unwrap().is_ok());
    let len = bytes.len();
    let mut cuts: Vec<usize> = (0..60).map(|k| k * len / 60).collect();
    cuts.extend([1, 7, 8, 9, len / 2, len - 9, len - 8, len - 1]);
    for cut in cuts {
        let r = read_bytes(dir.path(), &bytes[..cut]).unwrap_or_else(|p| panic!("cut {cut}: {p}"));
        assert!(r.is_err(), "file cut at {cut} of {len} was accepted");
    }
}

#[test]
fn garbage_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut noise = Vec::with_capacity(4096);
    let mut x: u32 = 12345;
    for _ in 0..4096 {
        x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
        noise.push((x >> 16) as u8);
    }
    let magic = b"\x89MCAP0\r\n".to_vec();
    let mut framed = magic.clone();
    framed.extend(&noise);
    framed.extend(&magic);
    for (what, bytes) in [
        ("empty", Vec::new()),
        ("noise", noise),
        ("magic only", magic.clone()),
        ("two magics", [magic.clone(), magic.clone()].concat()),
        ("noise between magics", framed),
        ("text", b"not an mcap file\n".to_vec()),
    ] {
        let r = read_bytes(dir.path(), &bytes).unwrap_or_else(|p| panic!("{what}: {p}"));
        assert!(r.is_err(), "{what} was accepted");
    }
}

#[test]
fn flipped_bytes_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = good_file(dir.path());
    let len = bytes.len();
    let mut errors = 0;
    for k in 0..120 {
        let at = 8 + k * (len - 16) / 120;
        let mut damaged = bytes.clone();
        damaged[at] ^= 0x5a;
        // The data and summary section CRCs cover every byte.
        if read_bytes(dir.path(), &damaged)
            .unwrap_or_else(|p| panic!("flip at {at}: {p}"))
            .is_err()
        {
            errors += 1;
        }
    }
    assert_eq!(errors, 120, "only {errors} of 120 flips were noticed");
}

#[test]
fn a_foreign_mcap_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("foreign.mcap");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let mut w = mcap::Writer::new(file).unwrap();
        w.finish().unwrap();
    }
    assert!(matches!(
        read_recording(&path),
        Err(RecordError::Malformed { .. })
    ));
    assert!(matches!(
        read_recording(&dir.path().join("missing.mcap")),
        Err(RecordError::Io { .. })
    ));
}
