//! Reading a gelcrawl recording back into the typed messages it was written from: the one
//! reader behind `gelcrawl inspect`, `gelcrawl plot run --mcap` and the tests.

use super::messages::{LogMessage, ProfileMessage, StateMessage};
use super::schemas::{METADATA_NAME, TOPIC_LOG, TOPIC_PROFILE, TOPIC_SCENE, TOPIC_STATE};
use crate::error::Context;
use crate::limits::{MAX_CHUNK_RATIO, MAX_RECORD_BYTES};
use std::collections::BTreeMap;
use std::io::{Read, Seek, SeekFrom};

/// A message with its MCAP log time.
#[derive(Debug, Clone, PartialEq)]
pub struct Stamped<T> {
    /// Log time [ns].
    pub log_time: u64,
    pub message: T,
}

/// One channel of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    pub id: u16,
    pub topic: String,
    pub message_encoding: String,
    pub schema_name: String,
    pub schema_encoding: String,
    /// The schema record's data (for `jsonschema`, the JSON schema text).
    pub schema: Vec<u8>,
    /// Messages on this channel in the file.
    pub messages: u64,
}

/// One chunk, from the summary's chunk index.
#[derive(Debug, Clone, PartialEq)]
pub struct ChunkInfo {
    pub compression: String,
    pub message_start_time: u64,
    pub message_end_time: u64,
    /// Messages listed in the chunk's message indexes (0 when it has none).
    pub indexed_messages: usize,
}

/// An attachment record.
#[derive(Debug, Clone, PartialEq)]
pub struct AttachmentInfo {
    pub name: String,
    pub media_type: String,
    pub data: Vec<u8>,
}

/// What to decode besides the states and logs (profiles are the bulk of a file).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReadOptions {
    pub profiles: bool,
}

/// A recording as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub bytes: u64,
    pub chunks: Vec<ChunkInfo>,
    /// Channels in id order.
    pub channels: Vec<ChannelInfo>,
    /// The gelcrawl metadata record (version, command line, resolved scenario...).
    pub metadata: BTreeMap<String, String>,
    pub attachments: Vec<AttachmentInfo>,
    /// Every /crawler/state message in file order.
    pub states: Vec<Stamped<StateMessage>>,
    /// Every /crawler/profile message (when asked for).
    pub profiles: Vec<Stamped<ProfileMessage>>,
    pub logs: Vec<Stamped<LogMessage>>,
    /// First and last log time of any message [ns] (0, 0 for a file without messages).
    pub log_start_ns: u64,
    pub log_end_ns: u64,
}

/// A file that is not a readable recording: bad input.
fn bad(msg: impl std::fmt::Display) -> crate::Error {
    crate::error::input!("not a readable gelcrawl recording: {msg}")
}

fn decode<T: serde::de::DeserializeOwned>(topic: &str, data: &[u8]) -> crate::Result<T> {
    serde_json::from_slice(data).map_err(|e| bad(format!("a {topic} message: {e}")))
}

/// Receives every /crawler/profile message while the file is read (so that a caller keeps what
/// it needs of each instead of every profile).
pub type ProfileVisitor<'a> = &'a mut dyn FnMut(Stamped<ProfileMessage>) -> crate::Result<()>;

/// Reads a recording from its bytes. Every message on a gelcrawl topic must decode to its type.
pub fn read_bytes(data: &[u8], opts: ReadOptions) -> crate::Result<Recording> {
    read_from(std::io::Cursor::new(data), opts, None)
}

/// Reads a recording from a file, streaming it: the messages are decoded chunk by chunk through
/// a small buffer and the index, metadata and attachment records read where the summary puts
/// them, so memory holds the decoded states and logs (and the profiles, if asked for), never
/// the file (README, "Recording").
pub fn read_file(path: &std::path::Path, opts: ReadOptions) -> crate::Result<Recording> {
    read_path(path, opts, None)
}

/// [`read_file`] handing every profile to `on_profile` instead of keeping them.
pub fn read_file_visiting(
    path: &std::path::Path,
    on_profile: ProfileVisitor,
) -> crate::Result<Recording> {
    read_path(path, ReadOptions { profiles: true }, Some(on_profile))
}

fn read_path(
    path: &std::path::Path,
    opts: ReadOptions,
    on_profile: Option<ProfileVisitor>,
) -> crate::Result<Recording> {
    // an OS error opening the input is bad input (or the interruption of a FIFO wait)
    let file = crate::atomic::open_read(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    read_from(file, opts, on_profile).map_err(|e| e.context(path.display()))
}

/// The bytes `[offset, offset + len)` of the source.
fn read_range<R: Read + Seek>(
    src: &mut R,
    size: u64,
    offset: u64,
    len: u64,
) -> crate::Result<Vec<u8>> {
    if offset.checked_add(len).is_none_or(|end| end > size) {
        return Err(bad("an index points past the end of the file"));
    }
    src.seek(SeekFrom::Start(offset)).map_err(bad)?;
    let mut buf = vec![0; usize::try_from(len).map_err(bad)?];
    src.read_exact(&mut buf).map_err(bad)?;
    Ok(buf)
}

/// The number of entries of the message index record at `offset` (for channel `channel`).
fn message_index_entries<R: Read + Seek>(
    src: &mut R,
    size: u64,
    offset: u64,
    channel: u16,
) -> crate::Result<usize> {
    let head = read_range(src, size, offset, 9)?;
    let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
    if head[0] != mcap::records::op::MESSAGE_INDEX {
        return Err(bad(
            "a chunk index points at a record that is not a message index",
        ));
    }
    let body = read_range(src, size, offset + 9, len)?;
    match mcap::parse_record(mcap::records::op::MESSAGE_INDEX, &body).map_err(bad)? {
        mcap::records::Record::MessageIndex(i) if i.channel_id == channel => Ok(i.records.len()),
        _ => Err(bad("a message index does not match its chunk index")),
    }
}

/// Walks the file's top-level records by their length fields before anything is decoded
/// (README "Limits"): every record must end inside the file, and every chunk's claimed
/// uncompressed size must be at most [`MAX_RECORD_BYTES`] and at most [`MAX_CHUNK_RATIO`]
/// times its compressed size, so that a corrupt length is refused here instead of being
/// allocated by the mcap crate (0.26 reserves a chunk's claimed uncompressed size, and a record's
/// claimed length, before reading them). Returns the largest length seen (a record's, or a
/// chunk's uncompressed size): no record inside a chunk can be longer, so it bounds the mcap
/// reader's record length limit.
fn check_lengths<R: Read + Seek>(src: &mut R, size: u64) -> crate::Result<u64> {
    use mcap::records::op;
    let magic = mcap::MAGIC.len() as u64;
    let end = size.saturating_sub(magic);
    let mut pos = magic;
    let mut head = [0u8; 9];
    let mut largest = 0u64;
    while pos < end {
        if end - pos < 9 {
            return Err(bad(format!(
                "the record at byte {pos} is cut off by the end of the file (truncated?)"
            )));
        }
        src.seek(SeekFrom::Start(pos)).map_err(bad)?;
        src.read_exact(&mut head).map_err(bad)?;
        let opcode = head[0];
        let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        let body = pos + 9;
        if len > end - body {
            return Err(bad(format!(
                "the record at byte {pos} (opcode {opcode:#04x}) claims {len} bytes, past the end \
                 of the {size}-byte file (truncated or corrupt)"
            )));
        }
        if opcode == op::CHUNK {
            // message start and end time, uncompressed size, CRC, compression string (its
            // length, then the name), records (their length, then the bytes)
            let mut fixed = [0u8; 32];
            if len < 32 + 8 {
                return Err(bad(format!(
                    "the chunk at byte {pos} is too short ({len} bytes)"
                )));
            }
            src.read_exact(&mut fixed).map_err(bad)?;
            let uncompressed = u64::from_le_bytes(fixed[16..24].try_into().expect("8 bytes"));
            let name_len = u64::from(u32::from_le_bytes(fixed[28..32].try_into().expect("4")));
            let compressed = len.checked_sub(32 + name_len + 8).ok_or_else(|| {
                bad(format!(
                    "the chunk at byte {pos} claims a {name_len}-byte compression name, longer \
                     than the chunk"
                ))
            })?;
            let bound = MAX_RECORD_BYTES.min(compressed.saturating_mul(MAX_CHUNK_RATIO).max(4096));
            if uncompressed > bound {
                return Err(bad(format!(
                    "the chunk at byte {pos} claims {uncompressed} bytes uncompressed from \
                     {compressed} compressed, above the limit of {bound} ({MAX_CHUNK_RATIO} times \
                     the compressed size, at most {MAX_RECORD_BYTES}): the file is corrupt"
                )));
            }
            largest = largest.max(uncompressed);
        } else if len > MAX_RECORD_BYTES {
            return Err(bad(format!(
                "the record at byte {pos} (opcode {opcode:#04x}) claims {len} bytes, above the \
                 limit of {MAX_RECORD_BYTES}: the file is corrupt"
            )));
        }
        largest = largest.max(len);
        if opcode == op::FOOTER {
            break;
        }
        pos = body + len;
    }
    Ok(largest)
}

/// The summary section, read by seeking to it (mcap's sans-io summary reader).
fn read_summary<R: Read + Seek>(src: &mut R, size: u64) -> crate::Result<Option<mcap::Summary>> {
    use mcap::sans_io::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
    let mut reader = SummaryReader::new_with_options(
        SummaryReaderOptions::default()
            .with_file_size(size)
            .with_record_length_limit(MAX_RECORD_BYTES as usize),
    );
    while let Some(event) = reader.next_event() {
        match event.map_err(bad)? {
            SummaryReadEvent::ReadRequest(n) => {
                let read = src.read(reader.insert(n)).map_err(bad)?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = src.seek(to).map_err(bad)?;
                reader.notify_seeked(pos);
            }
        }
    }
    Ok(reader.finish())
}

fn read_from<R: Read + Seek>(
    mut src: R,
    opts: ReadOptions,
    mut on_profile: Option<ProfileVisitor>,
) -> crate::Result<Recording> {
    let size = src.seek(SeekFrom::End(0)).map_err(bad)?;
    src.seek(SeekFrom::Start(0)).map_err(bad)?;
    let mut magic = [0u8; 8];
    let magic_len = mcap::MAGIC.len();
    if size < magic_len as u64
        || src.read_exact(&mut magic[..magic_len]).is_err()
        || &magic[..magic_len] != mcap::MAGIC
    {
        return Err(bad("not an MCAP file"));
    }
    let mut tail = [0u8; 8];
    src.seek(SeekFrom::End(-(magic_len as i64))).map_err(bad)?;
    if size < 2 * magic_len as u64
        || src.read_exact(&mut tail[..magic_len]).is_err()
        || &tail[..magic_len] != mcap::MAGIC
    {
        return Err(bad(format!(
            "the file is truncated or not a complete MCAP recording: it starts as one but does \
             not end with MCAP's closing magic bytes ({size} bytes; was the run that wrote it \
             killed?)"
        )));
    }
    let largest = check_lengths(&mut src, size)?;
    let summary =
        read_summary(&mut src, size)?.ok_or_else(|| bad("the file has no summary section"))?;
    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    let (mut start, mut end) = (u64::MAX, 0u64);
    let (mut states, mut profiles, mut logs) = (Vec::new(), Vec::new(), Vec::new());
    src.seek(SeekFrom::Start(0)).map_err(bad)?;
    let stream = mcap::io::MessageReader::new_with_options(
        std::io::BufReader::with_capacity(1 << 16, &mut src),
        // a chunk's records are parsed only once its CRC matched (a chunk written without one,
        // CRC 0, is not checked): corrupt compressed data could otherwise decompress into a
        // record whose string length field asks the parser for gigabytes (tests/fuzz.rs)
        mcap::sans_io::LinearReaderOptions::default()
            .with_record_length_limit(usize::try_from(largest).map_err(bad)?)
            .with_prevalidate_chunk_crcs(true),
    );
    for m in stream {
        let m = m.map_err(bad)?;
        *counts.entry(m.channel.id).or_default() += 1;
        start = start.min(m.log_time);
        end = end.max(m.log_time);
        let log_time = m.log_time;
        match m.channel.topic.as_str() {
            TOPIC_STATE => states.push(Stamped {
                log_time,
                message: decode(TOPIC_STATE, &m.data)?,
            }),
            TOPIC_PROFILE if opts.profiles => {
                let p = Stamped {
                    log_time,
                    message: decode(TOPIC_PROFILE, &m.data)?,
                };
                match on_profile.as_mut() {
                    // the visitor's error keeps its kind
                    Some(visit) => visit(p)?,
                    None => profiles.push(p),
                }
            }
            TOPIC_LOG => logs.push(Stamped {
                log_time,
                message: decode(TOPIC_LOG, &m.data)?,
            }),
            TOPIC_SCENE | TOPIC_PROFILE => {}
            other => return Err(bad(format!("unexpected topic {other}"))),
        }
    }
    let mut channels: Vec<ChannelInfo> = summary
        .channels
        .values()
        .map(|c| ChannelInfo {
            id: c.id,
            topic: c.topic.clone(),
            message_encoding: c.message_encoding.clone(),
            schema_name: c
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default(),
            schema_encoding: c
                .schema
                .as_ref()
                .map(|s| s.encoding.clone())
                .unwrap_or_default(),
            schema: c
                .schema
                .as_ref()
                .map(|s| s.data.to_vec())
                .unwrap_or_default(),
            messages: counts.get(&c.id).copied().unwrap_or(0),
        })
        .collect();
    channels.sort_by_key(|c| c.id);
    let mut chunks = Vec::with_capacity(summary.chunk_indexes.len());
    for c in &summary.chunk_indexes {
        let mut indexed_messages = 0;
        for (&channel, &offset) in &c.message_index_offsets {
            if !summary.channels.contains_key(&channel) {
                return Err(bad(format!(
                    "a message index names unknown channel {channel}"
                )));
            }
            indexed_messages += message_index_entries(&mut src, size, offset, channel)?;
        }
        chunks.push(ChunkInfo {
            compression: c.compression.clone(),
            message_start_time: c.message_start_time,
            message_end_time: c.message_end_time,
            indexed_messages,
        });
    }
    let mut metadata = BTreeMap::new();
    for idx in summary
        .metadata_indexes
        .iter()
        .filter(|m| m.name == METADATA_NAME)
    {
        let record = read_range(&mut src, size, idx.offset, idx.length)?;
        let local = mcap::records::MetadataIndex {
            offset: 0,
            ..idx.clone()
        };
        metadata = mcap::read::metadata(&record, &local).map_err(bad)?.metadata;
    }
    let mut attachments = Vec::new();
    for idx in &summary.attachment_indexes {
        let record = read_range(&mut src, size, idx.offset, idx.length)?;
        let local = mcap::records::AttachmentIndex {
            offset: 0,
            ..idx.clone()
        };
        let a = mcap::read::attachment(&record, &local).map_err(bad)?;
        attachments.push(AttachmentInfo {
            name: a.name,
            media_type: a.media_type,
            data: a.data.into_owned(),
        });
    }
    if start == u64::MAX {
        start = 0;
    }
    Ok(Recording {
        bytes: size,
        chunks,
        channels,
        metadata,
        attachments,
        states,
        profiles,
        logs,
        log_start_ns: start,
        log_end_ns: end,
    })
}

impl Recording {
    /// The fixed-interval samples as a [`crate::trajectory::Trajectory`] (each sample state
    /// paired with its profile, in order; profiles kept when they were read). A recording does
    /// not hold the elements' cross-sections, so `area_m2` stays empty.
    pub fn trajectory(&self) -> crate::Result<crate::trajectory::Trajectory> {
        use super::messages::RecordKind;
        let states: Vec<&StateMessage> = self
            .states
            .iter()
            .map(|s| &s.message)
            .filter(|s| s.record == RecordKind::Sample)
            .collect();
        let profiles = !self.profiles.is_empty();
        if profiles && states.len() != self.profiles.len() {
            return Err(crate::Error::input(format!(
                "{} sample states but {} profiles",
                states.len(),
                self.profiles.len()
            )));
        }
        let mut tr = crate::trajectory::Trajectory::new(profiles);
        for (k, st) in states.iter().enumerate() {
            let aps: Vec<crate::observe::AnchorPoint> =
                st.anchor_points.iter().map(Into::into).collect();
            let phase = st.phase.into();
            tr.time_s.push(st.t_s);
            tr.cycle.push((st.cycle as usize).saturating_sub(1));
            tr.phase.push(phase);
            tr.cycles_finished.push(st.cycles_finished as usize);
            tr.last_step_m.push(st.last_step_m);
            tr.bath_temperature_k.push(st.bath_temperature_k);
            tr.gel_temperature_k.push(st.gel_temperature_k);
            tr.back_m.push(st.back_m);
            tr.centre_m.push(st.centre_m);
            tr.front_m.push(st.front_m);
            tr.length_m.push(st.length_m);
            let anchor = if profiles {
                let p = &self.profiles[k].message;
                let dx = match p.X_m.as_slice() {
                    [a, b, ..] => b - a,
                    _ => 0.0,
                };
                if p.velocity_m_s.len() >= 2 {
                    crate::observe::phase_anchor(&aps, &p.velocity_m_s, dx, phase).copied()
                } else {
                    None
                }
            } else {
                aps.iter()
                    .find(|a| a.extending == (phase == crate::schedule::Phase::Swell))
                    .copied()
            };
            tr.phase_anchor.push(anchor);
            tr.anchor_points.extend_from_slice(&aps);
            tr.anchor_start.push(tr.anchor_points.len());
            if profiles {
                let p = &self.profiles[k].message;
                if k == 0 {
                    tr.nodes = p.nodes as usize;
                    tr.elements = p.elements as usize;
                    tr.reference_x_m = p.X_m.clone();
                    tr.element_x_m = p.element_X_m.clone();
                }
                tr.x_m.extend_from_slice(&p.x_m);
                tr.velocity_m_s.extend_from_slice(&p.velocity_m_s);
                tr.stuck.extend(p.stuck.iter().map(|&s| s != 0));
                tr.wall_shear_pa.extend_from_slice(&p.wall_shear_pa);
                tr.strain.extend_from_slice(&p.strain);
                tr.phi.extend_from_slice(&p.phi);
                tr.axial_stress_pa.extend_from_slice(&p.axial_stress_pa);
                tr.normal_pressure_pa
                    .extend_from_slice(&p.normal_pressure_pa);
            }
        }
        Ok(tr)
    }
}
