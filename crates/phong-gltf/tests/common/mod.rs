//! Helpers shared by the integration tests that build glTF documents in memory.

use base64::Engine as _;

/// `bytes` as a base64 `data:` URI of a buffer.
pub fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}
