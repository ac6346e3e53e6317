//! `render` draws the action beside every frame: per actuator the policy's
//! action (outlined) and the command held (filled, with the obstacle
//! task's action noise), on one [-1, 1] scale. Read back from the PNGs of
//! a real exported episode.
//!
//! Set `RECORD_RENDER_OUT=/some/dir` to keep the images for a look.

use complexity_curriculum::config::Config;
use complexity_curriculum::record::{
    export, random_actor, read_recording, render_recording, ActionBars, Recording, RenderOptions,
    FRAME_SIZE_PX, FRAME_TITLE_PX,
};
use complexity_curriculum::task::TaskKind;
use std::path::{Path, PathBuf};

/// RGB pixels of a PNG, row-major.
struct Image {
    width: usize,
    rgb: Vec<u8>,
}

impl Image {
    fn read(path: &Path) -> Image {
        let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
        buf.truncate(info.buffer_size());
        Image {
            width: info.width as usize,
            rgb: buf,
        }
    }

    fn at(&self, x: i32, y: i32) -> [u8; 3] {
        let i = 3 * (y as usize * self.width + x as usize);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

const ACTION: [u8; 3] = [25, 45, 120];
const APPLIED: [u8; 3] = [0, 150, 136];
const WHITE: [u8; 3] = [255, 255, 255];

/// A random-action episode of `task` exported and read back (20 steps).
fn exported(task: TaskKind, dir: &Path) -> Recording {
    let mut config = Config::default_for(task);
    config.env.episode_steps = 20;
    let file = dir.join("episode.mcap");
    export(&config, &mut random_actor(7), 2, 1, 7, &file).unwrap();
    read_recording(&file).unwrap()
}

fn out_dir(tmp: &Path, name: &str) -> PathBuf {
    match std::env::var_os("RECORD_RENDER_OUT") {
        Some(dir) => PathBuf::from(dir).join(name),
        None => tmp.join(name),
    }
}

/// Checks frame `path` draws `value` in bar columns `x` (its first
/// column: the action's outline, or the filled command) in `color`: from
/// the zero line to the value, and nothing on the other side of zero.
fn assert_bar(img: &Image, bars: &ActionBars, x: i32, value: f64, color: [u8; 3], what: &str) {
    let inside = bars.y_px(value * 0.5);
    assert_eq!(
        img.at(x, inside),
        color,
        "{what} = {value}: its bar at half"
    );
    let beyond = bars.y_px(-value.signum() * 0.5);
    assert_eq!(img.at(x, beyond), WHITE, "{what} = {value}: across zero");
    if value.abs() < 0.9 {
        let past = bars.y_px(value.signum() * (value.abs() + 1.0) / 2.0 + value.signum() * 0.05);
        assert_eq!(img.at(x, past), WHITE, "{what} = {value}: past its end");
    }
}

#[test]
fn every_frame_draws_the_action_and_the_noisy_command_where_they_are() {
    let tmp = tempfile::tempdir().unwrap();
    let rec = exported(TaskKind::PlanarReachObstacle, tmp.path());
    let out = out_dir(tmp.path(), "obstacle");
    let opts = RenderOptions {
        episode: 0,
        every: 1,
    };
    let summary = render_recording(&rec, &out, &opts).unwrap();
    let ep = &rec.episodes[0];
    let bars = ActionBars::frame(FRAME_SIZE_PX, FRAME_TITLE_PX, 4);
    let (mut up, mut down, mut noisy) = (0, 0, 0);
    for (path, state) in summary.frames.iter().zip(&ep.states) {
        let img = Image::read(path);
        for k in 0..4 {
            let (a, applied) = (state.action[k], state.applied_action[k]);
            // Near zero a bar is a few pixels: nothing to tell apart.
            if a.abs() > 0.2 {
                assert_bar(&img, &bars, bars.action_x_px(k).start, a, ACTION, "action");
                // The outline's inside is empty.
                let mid = bars.action_x_px(k);
                assert_eq!(
                    img.at((mid.start + mid.end) / 2, bars.y_px(a * 0.5)),
                    WHITE,
                    "the action is outlined, not filled"
                );
                if a > 0.0 {
                    up += 1;
                } else {
                    down += 1;
                }
            }
            if applied.abs() > 0.2 {
                let x = bars.applied_x_px(k);
                assert_bar(
                    &img,
                    &bars,
                    (x.start + x.end) / 2,
                    applied,
                    APPLIED,
                    "applied",
                );
            }
            if (a - applied).abs() > 0.1 {
                noisy += 1;
            }
        }
    }
    assert!(up > 5 && down > 5, "both signs seen: {up} up, {down} down");
    assert!(noisy > 5, "the noise shows in the commands: {noisy}");
}

#[test]
fn a_recording_without_the_command_draws_the_action_only() {
    let tmp = tempfile::tempdir().unwrap();
    let mut rec = exported(TaskKind::PlanarReach, tmp.path());
    for s in &mut rec.episodes[0].states {
        s.applied_action.clear();
    }
    let out = out_dir(tmp.path(), "no_command");
    let summary = render_recording(&rec, &out, &RenderOptions::default()).unwrap();
    let bars = ActionBars::frame(FRAME_SIZE_PX, FRAME_TITLE_PX, 4);
    let index = |p: &PathBuf| -> usize {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        name.rsplit("frame").next().unwrap().parse().unwrap()
    };
    for path in &summary.frames {
        let img = Image::read(path);
        let state = &rec.episodes[0].states[index(path)];
        for k in 0..4 {
            let a = state.action[k];
            if a.abs() > 0.2 {
                assert_bar(&img, &bars, bars.action_x_px(k).start, a, ACTION, "action");
                let x = bars.applied_x_px(k);
                let y = bars.y_px(a * 0.5);
                assert_eq!(img.at((x.start + x.end) / 2, y), WHITE, "no command bar");
            }
        }
    }
}
