//! `phong snapshot`'s arguments and their parsers.

use std::path::PathBuf;

use phong_render::{AntiAliasing, Orbit, ShadowMasks};

/// `phong snapshot` arguments.
#[derive(clap::Args)]
pub struct SnapshotArgs {
    /// The scenes: .gltf, .glb or phong scene .json files, and folders searched (with
    /// their subfolders) for .gltf and .glb files. More than one needs --out-dir.
    #[arg(required = true, value_name = "FILE|FOLDER")]
    pub inputs: Vec<PathBuf>,
    /// Output PNG of one input file (with --turntable N: OUT-000.png ... OUT-<N-1>.png).
    #[arg(
        short,
        long,
        required_unless_present = "out_dir",
        conflicts_with = "out_dir"
    )]
    pub output: Option<PathBuf>,
    /// Write one PNG per input into DIR, named after the input (docs/SNAPSHOTS.md): a
    /// file's PNG is DIR/STEM.png, a folder's files keep their place under DIR/FOLDER/.
    /// A file that fails is reported and the others go on.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Width in pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Use the scene's camera with this index.
    #[arg(long, conflicts_with = "orbit")]
    pub camera: Option<usize>,
    /// Orbit camera: yaw and pitch in degrees, distance as a multiple of the distance
    /// that frames the scene (1 fits it). Default 30,25,1 (without --camera).
    #[arg(long, value_name = "YAW,PITCH,DIST", value_parser = parse_orbit)]
    pub orbit: Option<Orbit>,
    /// Lighting per vertex (Gouraud, as fixed-function OpenGL) or per fragment.
    #[arg(long, value_enum, default_value_t = ShadingArg::Fragment)]
    pub shading: ShadingArg,
    /// Shadow plane A,B,C,D (Ax + By + Cz + D = 0); default: the ground under the scene.
    #[arg(long, value_name = "A,B,C,D", value_parser = parse_plane, allow_hyphen_values = true)]
    pub shadow_plane: Option<glam::DVec4>,
    /// Draw no shadows.
    #[arg(long)]
    pub no_shadows: bool,
    /// Where shadow masks are drawn: `screen` is exact at every pixel; `plane` draws them
    /// once on the ground's square (a texel at most a pixel where the view sees it, up to
    /// 2048 a side) and keeps them while only the camera moves (a turntable draws each
    /// shadow once), within a texel of the exact edge (docs/ACCURACY.md, "Shadow masks").
    #[arg(long, value_enum, default_value_t = ShadowMasksArg::Screen)]
    pub shadow_masks: ShadowMasksArg,
    /// Hide the ground (the shadow plane's finite floor).
    #[arg(long)]
    pub no_ground: bool,
    /// Light edits (JSON, `phong eval` field names): change, disable or add lights and
    /// change the light model.
    #[arg(long, value_name = "EDITS.json")]
    pub lights: Option<PathBuf>,
    /// Write N frames around the scene (yaw steps of 360/N degrees).
    #[arg(long, value_name = "N", conflicts_with = "sequence")]
    pub turntable: Option<u32>,
    /// The animation to pose the scene by: its index or name (default: the first).
    #[arg(long, value_name = "N|NAME")]
    pub animation: Option<String>,
    /// The time in the animation, in seconds (default 0).
    #[arg(
        long,
        value_name = "SECONDS",
        conflicts_with = "sequence",
        allow_hyphen_values = true
    )]
    pub time: Option<f32>,
    /// Write the animation as an image sequence at FPS frames a second, from 0 to its
    /// duration (OUT-000.png ...), from a fixed camera that frames its whole range.
    #[arg(long, value_name = "FPS")]
    pub sequence: Option<f32>,
    /// The legacy OpenGL look: lighting results written without sRGB encoding.
    #[arg(long)]
    pub legacy_gl: bool,
    /// One generic pipeline instead of pipelines specialised to the scene (same pixels).
    #[arg(long)]
    pub generic: bool,
    /// Anti-aliasing: `auto` is FXAA on a CPU adapter (lavapipe) and 4x MSAA on a GPU
    /// (docs/ACCURACY.md measures each against a supersampled reference).
    #[arg(long, visible_alias = "aa", value_enum, default_value_t = AntiAliasingArg::Auto)]
    pub antialiasing: AntiAliasingArg,
    /// Render a scene without lights unlit (only the global ambient) instead of with
    /// phong's default key and fill lights.
    #[arg(long)]
    pub no_default_lights: bool,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print where the time went (device, load, upload, pipelines, frames, PNG) to
    /// stderr (one input file).
    #[arg(long, conflicts_with = "out_dir")]
    pub timings: bool,
}

/// `--antialiasing`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum AntiAliasingArg {
    /// FXAA on a CPU adapter, 4x MSAA on a GPU.
    Auto,
    /// 4x multisampling.
    Msaa,
    /// FXAA, a post-process pass.
    Fxaa,
    /// One sample a pixel.
    None,
}

impl AntiAliasingArg {
    /// The renderer's setting.
    pub fn setting(self) -> AntiAliasing {
        match self {
            Self::Auto => AntiAliasing::Auto,
            Self::Msaa => AntiAliasing::Msaa4,
            Self::Fxaa => AntiAliasing::Fxaa,
            Self::None => AntiAliasing::None,
        }
    }
}

/// `--shadow-masks`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ShadowMasksArg {
    /// In screen space, exact.
    Screen,
    /// On the shadow plane, kept across camera moves.
    Plane,
}

impl ShadowMasksArg {
    /// The renderer's setting.
    pub fn setting(self) -> ShadowMasks {
        match self {
            Self::Screen => ShadowMasks::Screen,
            Self::Plane => ShadowMasks::Plane,
        }
    }
}

/// `--shading`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ShadingArg {
    /// Per vertex (Gouraud).
    Vertex,
    /// Per fragment (Phong shading).
    Fragment,
}

fn numbers<const N: usize>(text: &str, what: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "{what} takes {N} comma-separated numbers, not {}",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .map_err(|e| format!("{what}: {p:?} is not a number ({e})"))?;
        if !o.is_finite() {
            return Err(format!("{what}: {p} is not finite"));
        }
    }
    Ok(out)
}

fn parse_orbit(text: &str) -> Result<Orbit, String> {
    let [yaw, pitch, distance] = numbers::<3>(text, "--orbit")?;
    let orbit = Orbit {
        yaw_deg: yaw as f32,
        pitch_deg: pitch as f32,
        distance: distance as f32,
    };
    orbit.validate().map_err(|e| e.to_string())?;
    Ok(orbit)
}

fn parse_plane(text: &str) -> Result<glam::DVec4, String> {
    let p = glam::DVec4::from_array(numbers::<4>(text, "--shadow-plane")?);
    // Normalised here, so that a plane of 1e300 is the plane it means.
    phong_core::Plane::new(p)
        .map(|plane| plane.abcd())
        .map_err(|e| format!("--shadow-plane: {e}"))
}
