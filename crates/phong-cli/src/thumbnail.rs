//! `phong thumbnail IN OUT --size N`: the freedesktop thumbnailer contract
//! (`assets/phong.thumbnailer` runs it for file managers): a square PNG of N x N pixels
//! of the model framed, without the ground and its shadows unless asked, nothing on
//! standard output, exit status 0 when OUT was written and 1 when it was not.

use std::path::PathBuf;

use crate::snapshot::{AntiAliasingArg, ShadingArg, ShadowMasksArg, SnapshotArgs};

/// The largest thumbnail side (freedesktop's largest size is 1024, "xx-large").
const MAX_SIZE: u32 = 4096;

/// `phong thumbnail` arguments.
#[derive(clap::Args)]
pub struct ThumbnailArgs {
    /// The scene: .gltf, .glb or a phong scene .json.
    pub input: PathBuf,
    /// The PNG to write. Replaced if it exists (the file manager hands over a path of
    /// its own), never when it is a file the scene reads.
    pub output: PathBuf,
    /// Width and height in pixels.
    #[arg(short, long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SIZE)))]
    pub size: u32,
    /// Draw the ground and the shadows on it.
    #[arg(long)]
    pub ground: bool,
}

impl ThumbnailArgs {
    /// The snapshot that makes this thumbnail: square, framed by the default orbit,
    /// per-fragment lighting, anti-aliased as the adapter kind's default (`--aa auto`).
    pub fn snapshot(&self) -> SnapshotArgs {
        SnapshotArgs {
            inputs: vec![self.input.clone()],
            output: Some(self.output.clone()),
            out_dir: None,
            width: self.size,
            height: self.size,
            camera: None,
            orbit: None,
            shading: ShadingArg::Fragment,
            shadow_plane: None,
            no_shadows: !self.ground,
            shadow_masks: ShadowMasksArg::Screen,
            no_ground: !self.ground,
            lights: None,
            turntable: None,
            animation: None,
            time: None,
            sequence: None,
            legacy_gl: false,
            generic: false,
            antialiasing: AntiAliasingArg::Auto,
            no_default_lights: false,
            force: true,
            timings: false,
        }
    }
}
