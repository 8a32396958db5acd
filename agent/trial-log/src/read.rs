//! Reading a finished log back: its metadata records and its `/result` message, and where two
//! logs first differ.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::LogError;
use crate::layout::topics;

/// What [`read_log`] takes out of a log.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LogContents {
    /// The metadata records by name, each its keys and values.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The `/result` message as written (JSON), if the log has one.
    pub result: Option<Vec<u8>>,
}

/// Reads the metadata records and the `/result` message of the MCAP file `bytes` (read from
/// `path`, which errors name). A file that is not MCAP, or that ends before its footer (its
/// writer did not finish), is an error saying which.
pub fn read_log(path: &Path, bytes: &[u8]) -> Result<LogContents, LogError> {
    let unreadable = |reason: String| LogError::Read {
        path: path.to_path_buf(),
        reason,
    };
    check_framing(bytes).map_err(unreadable)?;
    let summary = mcap::Summary::read(bytes)
        .map_err(|e| unreadable(format!("its summary cannot be read: {e}")))?
        .ok_or_else(|| unreadable("it has no summary section".into()))?;
    let mut metadata = BTreeMap::new();
    for index in &summary.metadata_indexes {
        let record = mcap::read::metadata(bytes, index)
            .map_err(|e| unreadable(format!("metadata record {:?}: {e}", index.name)))?;
        metadata.insert(record.name, record.metadata);
    }
    let mut result = None;
    let messages = mcap::MessageStream::new(bytes).map_err(|e| unreadable(e.to_string()))?;
    for message in messages {
        let message = message.map_err(|e| unreadable(format!("a message: {e}")))?;
        if message.channel.topic == topics::RESULT {
            result = Some(message.data.into_owned());
        }
    }
    Ok(LogContents { metadata, result })
}

/// Why `bytes` cannot be a complete MCAP file, if it cannot.
fn check_framing(bytes: &[u8]) -> Result<(), String> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err("not an MCAP file (it does not start with the MCAP magic bytes)".into());
    }
    if bytes.len() < 2 * mcap::MAGIC.len() || !bytes.ends_with(mcap::MAGIC) {
        return Err(format!(
            "truncated: {} bytes and no MCAP footer (the run that wrote it did not finish)",
            bytes.len()
        ));
    }
    Ok(())
}

/// Where two complete MCAP files first differ, in words: a metadata record's key, or a
/// message (its topic, index and log time); `None` when every metadata record and message is
/// the same. Files that are not readable MCAP compare by their bytes.
pub fn first_log_difference(a: &[u8], b: &[u8]) -> Option<String> {
    if a == b {
        return None;
    }
    let (Ok(left), Ok(right)) = (
        read_log(Path::new("a"), a).map(|c| c.metadata),
        read_log(Path::new("b"), b).map(|c| c.metadata),
    ) else {
        return Some(first_byte_difference(a, b));
    };
    let names: std::collections::BTreeSet<&String> = left.keys().chain(right.keys()).collect();
    for name in names {
        let (l, r) = (left.get(name), right.get(name));
        let Some((l, r)) = l.zip(r) else {
            return Some(format!("metadata record {name:?} is in one log only"));
        };
        let keys: std::collections::BTreeSet<&String> = l.keys().chain(r.keys()).collect();
        if let Some(key) = keys.into_iter().find(|k| l.get(*k) != r.get(*k)) {
            return Some(format!("metadata {name}.{key}"));
        }
    }
    let (Ok(left), Ok(right)) = (mcap::MessageStream::new(a), mcap::MessageStream::new(b)) else {
        return Some(first_byte_difference(a, b));
    };
    let mut right = right;
    for (i, l) in left.enumerate() {
        let Ok(l) = l else {
            return Some(first_byte_difference(a, b));
        };
        let Some(Ok(r)) = right.next() else {
            return Some(format!("the second log ends after {i} messages"));
        };
        if l.channel.topic != r.channel.topic || l.log_time != r.log_time || l.data != r.data {
            return Some(format!(
                "message {i} ({} at t = {:.3} s)",
                l.channel.topic,
                l.log_time as f64 * 1e-9
            ));
        }
    }
    if right.next().is_some() {
        return Some("the first log ends before the second".into());
    }
    // Same records and messages in another layout (chunking, compression).
    Some(first_byte_difference(a, b))
}

fn first_byte_difference(a: &[u8], b: &[u8]) -> String {
    let at = a
        .iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    format!("byte {at} (sizes {} and {})", a.len(), b.len())
}
