//! Why an import failed: one variant per cause, each naming where in the file.

use std::path::PathBuf;

/// An import that cannot produce a scene.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The glTF JSON or GLB container is malformed or fails glTF's validation rules.
    #[error("not a valid glTF file: {0}")]
    Parse(String),
    /// A `.json` file that is not a phong scene.
    #[error("{path} is not a phong scene: {reason}")]
    SceneJson {
        /// The file.
        path: PathBuf,
        /// What serde said.
        reason: String,
    },
    /// `extensionsRequired` names an extension phong does not implement.
    #[error("the file requires extension {0}, which phong does not implement")]
    UnsupportedExtension(String),
    /// A URI points outside the glTF's folder, or is an absolute path or URL.
    #[error("{what} {index}: URI {uri:?} is refused: {reason}")]
    UriRefused {
        /// `buffer` or `image`.
        what: &'static str,
        /// Its index.
        index: usize,
        /// The URI as written.
        uri: String,
        /// Why.
        reason: &'static str,
    },
    /// A buffer is missing, too short, or undecodable.
    #[error("buffer {index}: {reason}")]
    Buffer {
        /// Buffer index.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// An accessor reads outside its buffer view, or has an unusable layout.
    #[error("accessor {index}: {reason}")]
    Accessor {
        /// Accessor index.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A primitive's data is unusable.
    #[error("mesh {mesh} primitive {primitive}: {reason}")]
    Primitive {
        /// Mesh index.
        mesh: usize,
        /// Primitive index within the mesh.
        primitive: usize,
        /// What is wrong.
        reason: String,
    },
    /// The node graph has a cycle or is too deep.
    #[error("node {node}: {reason}")]
    Node {
        /// Node index.
        node: usize,
        /// What is wrong.
        reason: String,
    },
    /// A resource limit was exceeded.
    #[error("{what} is {value}, over the limit of {limit}")]
    Limit {
        /// What was counted.
        what: String,
        /// Its value.
        value: u64,
        /// The limit.
        limit: u64,
    },
    /// What the file describes breaks a rule every scene keeps (a world position past
    /// single precision, say), though each value read was legal.
    #[error("the file's scene cannot be used: {0}")]
    Scene(#[from] phong_scene::SceneError),
}
