//! A rosbag2 bag writer (MCAP storage), writing what `ros2 bag record -s mcap` (Jazzy) writes:
//!
//! * a bag folder `DIR/` with one `DIR_0.mcap` and, on [`BagWriter::finish`], `metadata.yaml`
//!   (`rosbag2_bagfile_information` version 9, `ros_distro: jazzy`);
//! * MCAP profile `ros2`; per type one schema (name `pkg/msg/Type`, encoding `ros2msg`, the full
//!   definition text); per topic one channel (message encoding `cdr`, metadata
//!   `offered_qos_profiles` (YAML) and `topic_type_hash` (RIHS01)); messages with log time (the
//!   receive time) and publish time; zstd-compressed chunks, message indexes, summary, and a
//!   `rosbag2` metadata record holding the serialized metadata, as rosbag2's MCAP plugin does.
//!
//! Crash safety: a chunk is assembled in memory and written whole, and the writer finishes the
//! current chunk and flushes it to the OS at least every `flush_interval` (default 1 s) or when
//! it exceeds `chunk_size`. After a SIGKILL every chunk written before is complete in the file
//! and a streaming MCAP reader reads all of them (what `ros2 bag reindex` relies on).
//!
//! Pure file I/O, no ROS: the recorder node feeds it CDR bytes it received.

mod errors;
mod metadata;
mod qos;
mod yaml;

use std::collections::{BTreeMap, HashMap};
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use errors::BagError;
pub use metadata::{BagMetadata, FileInfo, TopicInfo};
pub use qos::{qos_profiles_from_yaml, qos_profiles_to_yaml, QosProfile, QosTime};

use crate::RosMessage;

/// Chunk compression.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compression {
    None,
    Zstd,
    Lz4,
}

/// Writer options; `Default` is what rosbag2's MCAP plugin uses (zstd level 1, 768 KiB chunks) plus a
/// 1 s flush interval.
#[derive(Clone, Debug)]
pub struct BagOptions {
    pub compression: Compression,
    /// Target uncompressed chunk size in bytes.
    pub chunk_size: u64,
    /// Finish and flush the current chunk at least this often (wall clock, checked on write).
    pub flush_interval: Duration,
}

impl Default for BagOptions {
    fn default() -> Self {
        Self {
            compression: Compression::Zstd,
            chunk_size: 768 * 1024,
            flush_interval: Duration::from_secs(1),
        }
    }
}

/// Handle of a topic added to a [`BagWriter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TopicId(usize);

struct Topic {
    info: TopicInfo,
    channel_id: u16,
    sequence: u32,
}

/// Writes one rosbag2 bag folder. See the module docs.
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    schemas: HashMap<String, (u16, String)>,
    topics: Vec<Topic>,
    by_name: HashMap<String, usize>,
    options: BagOptions,
    last_flush: Instant,
    first_ns: Option<u64>,
    last_ns: u64,
    count: u64,
    custom_data: BTreeMap<String, String>,
}

impl BagWriter {
    /// Creates the bag folder `dir` (it must not exist, or be empty) with default options.
    pub fn create(dir: impl AsRef<Path>) -> Result<Self, BagError> {
        Self::create_with(dir, BagOptions::default())
    }

    /// Creates the bag folder `dir` with the given options.
    pub fn create_with(dir: impl AsRef<Path>, options: BagOptions) -> Result<Self, BagError> {
        let dir = dir.as_ref().to_path_buf();
        if dir.exists() {
            let mut entries = fs::read_dir(&dir).map_err(|e| BagError::io(&dir, "read", e))?;
            if entries.next().is_some() {
                return Err(BagError::NotEmpty(dir));
            }
        } else {
            fs::create_dir_all(&dir).map_err(|e| BagError::io(&dir, "create directory", e))?;
        }
        let stem = dir
            .file_name()
            .and_then(|s| s.to_str())
            .filter(|s| !s.is_empty())
            .unwrap_or("rosbag2")
            .to_string();
        let file_name = format!("{stem}_0.mcap");
        let path = dir.join(&file_name);
        let file = File::create_new(&path).map_err(|e| BagError::io(&path, "create", e))?;
        let compression = match options.compression {
            Compression::None => None,
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
        };
        let opts = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!(
                "coop_msgs ",
                env!("CARGO_PKG_VERSION"),
                " (mcap-rs)"
            ))
            .compression(compression)
            // zstd level 1: what rosbag2's MCAP plugin writes (mcap's C++ writer maps
            // `CompressionLevel::Default` to zstd level 1; mcap-rs's 0 would mean zstd's own 3)
            .compression_level(match options.compression {
                Compression::Zstd => 1,
                _ => 0,
            })
            // compress on the writer's own thread: mcap's default starts one zstd worker per
            // physical CPU, and on a 2-core machine those took the control loop's core (the
            // recorder component cost the team 38 % of its lockstep speed, most of it there)
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size))
            .use_chunks(true)
            // chunks are built in memory and written whole: a kill never leaves a chunk
            // header pointing at data that is not there, except while that write is running
            .disable_seeking(true);
        let mcap = opts
            .create(BufWriter::with_capacity(1 << 16, file))
            .map_err(|e| BagError::mcap(&path, e))?;
        Ok(Self {
            dir,
            file_name,
            mcap: Some(mcap),
            schemas: HashMap::new(),
            topics: Vec::new(),
            by_name: HashMap::new(),
            options,
            last_flush: Instant::now(),
            first_ns: None,
            last_ns: 0,
            count: 0,
            custom_data: BTreeMap::new(),
        })
    }

    /// The bag folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Path of the MCAP file in the bag folder.
    pub fn mcap_path(&self) -> PathBuf {
        self.dir.join(&self.file_name)
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>, BagError> {
        self.mcap.as_mut().ok_or(BagError::Finished)
    }

    /// Adds a topic of `type_name` (`pkg/msg/Type`) with its complete `ros2msg` `definition`
    /// and the publishers' QoS as an `offered_qos_profiles` YAML string (see
    /// [`qos_profiles_to_yaml`]; `""` for none). The type hash is taken from this crate's
    /// registry when it knows the type, else left empty; use [`Self::add_topic_with_hash`]
    /// to give it.
    pub fn add_topic(
        &mut self,
        name: &str,
        type_name: &str,
        definition: &str,
        qos_yaml: &str,
    ) -> Result<TopicId, BagError> {
        let hash = crate::find_type(type_name)
            .map(|t| (t.type_hash)())
            .unwrap_or_default();
        self.add_topic_with_hash(name, type_name, definition, qos_yaml, &hash)
    }

    /// Adds a topic of a message type of this crate.
    pub fn add_typed_topic<T: RosMessage>(
        &mut self,
        name: &str,
        qos: &[QosProfile],
    ) -> Result<TopicId, BagError> {
        self.add_topic_with_hash(
            name,
            T::TYPE_NAME,
            &T::definition(),
            &qos_profiles_to_yaml(qos),
            &T::type_hash(),
        )
    }

    /// [`Self::add_topic`] with an explicit RIHS01 `type_hash`.
    pub fn add_topic_with_hash(
        &mut self,
        name: &str,
        type_name: &str,
        definition: &str,
        qos_yaml: &str,
        type_hash: &str,
    ) -> Result<TopicId, BagError> {
        if self.by_name.contains_key(name) {
            return Err(BagError::DuplicateTopic(name.to_string()));
        }
        if !name.starts_with('/') || name.len() < 2 {
            return Err(BagError::BadTopic {
                topic: name.to_string(),
                reason: "topic names must be absolute (start with '/')".into(),
            });
        }
        crate::schema::split_type_name(type_name).map_err(|e| BagError::BadTopic {
            topic: name.to_string(),
            reason: e.to_string(),
        })?;
        if !type_name.contains("/msg/") {
            return Err(BagError::BadTopic {
                topic: name.to_string(),
                reason: format!("type `{type_name}` must be written pkg/msg/Type"),
            });
        }
        let qos = qos_profiles_from_yaml(qos_yaml).map_err(|reason| BagError::BadTopic {
            topic: name.to_string(),
            reason: format!("offered_qos_profiles: {reason}"),
        })?;
        let path = self.mcap_path();
        let schema_id = match self.schemas.get(type_name) {
            Some((id, def)) => {
                if def != definition {
                    return Err(BagError::BadTopic {
                        topic: name.to_string(),
                        reason: format!("type `{type_name}` added before with another definition"),
                    });
                }
                *id
            }
            None => {
                let id = self
                    .writer()?
                    .add_schema(type_name, "ros2msg", definition.as_bytes())
                    .map_err(|e| BagError::mcap(&path, e))?;
                self.schemas
                    .insert(type_name.to_string(), (id, definition.to_string()));
                id
            }
        };
        let mut meta = BTreeMap::new();
        meta.insert(
            "offered_qos_profiles".to_string(),
            qos_profiles_to_yaml(&qos),
        );
        meta.insert("topic_type_hash".to_string(), type_hash.to_string());
        let channel_id = self
            .writer()?
            .add_channel(schema_id, name, "cdr", &meta)
            .map_err(|e| BagError::mcap(&path, e))?;
        self.topics.push(Topic {
            info: TopicInfo {
                name: name.to_string(),
                type_name: type_name.to_string(),
                serialization_format: "cdr".into(),
                offered_qos_profiles: qos,
                type_description_hash: type_hash.to_string(),
                message_count: 0,
            },
            channel_id,
            sequence: 0,
        });
        self.by_name.insert(name.to_string(), self.topics.len() - 1);
        Ok(TopicId(self.topics.len() - 1))
    }

    /// The id of a topic added before.
    pub fn topic_id(&self, name: &str) -> Option<TopicId> {
        self.by_name.get(name).map(|&i| TopicId(i))
    }

    /// Sets a `custom_data` entry of `metadata.yaml`.
    pub fn set_custom_data(&mut self, key: &str, value: &str) {
        self.custom_data.insert(key.to_string(), value.to_string());
    }

    /// Writes one message (CDR payload with encapsulation header) on topic `name`, received at
    /// `log_time_ns` and published at `publish_time_ns`.
    pub fn write(
        &mut self,
        name: &str,
        log_time_ns: u64,
        publish_time_ns: u64,
        cdr: &[u8],
    ) -> Result<(), BagError> {
        let id = self
            .topic_id(name)
            .ok_or_else(|| BagError::UnknownTopic(name.to_string()))?;
        self.write_id(id, log_time_ns, publish_time_ns, cdr)
    }

    /// [`Self::write`] by topic id.
    pub fn write_id(
        &mut self,
        id: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        cdr: &[u8],
    ) -> Result<(), BagError> {
        let path = self.mcap_path();
        let topic = self
            .topics
            .get(id.0)
            .ok_or_else(|| BagError::UnknownTopic(format!("#{}", id.0)))?;
        if cdr.len() < 4 || cdr[0] != 0 {
            return Err(BagError::BadPayload {
                topic: topic.info.name.clone(),
                len: cdr.len(),
            });
        }
        let header = mcap::records::MessageHeader {
            channel_id: topic.channel_id,
            sequence: topic.sequence.wrapping_add(1),
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        self.writer()?
            .write_to_known_channel(&header, cdr)
            .map_err(|e| BagError::mcap(&path, e))?;
        let topic = &mut self.topics[id.0];
        topic.sequence = header.sequence;
        topic.info.message_count += 1;
        self.count += 1;
        self.first_ns = Some(self.first_ns.map_or(log_time_ns, |f| f.min(log_time_ns)));
        self.last_ns = self.last_ns.max(log_time_ns);
        if self.last_flush.elapsed() >= self.options.flush_interval {
            self.flush()?;
        }
        Ok(())
    }

    /// Serializes and writes a message of this crate's types.
    pub fn write_msg<T: RosMessage>(
        &mut self,
        id: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        msg: &T,
    ) -> Result<(), BagError> {
        let bytes = crate::to_cdr(msg).map_err(|e| BagError::Encode(e.to_string()))?;
        self.write_id(id, log_time_ns, publish_time_ns, &bytes)
    }

    /// Finishes the current chunk and hands everything written so far to the OS.
    pub fn flush(&mut self) -> Result<(), BagError> {
        let path = self.mcap_path();
        self.writer()?
            .flush()
            .map_err(|e| BagError::mcap(&path, e))?;
        self.last_flush = Instant::now();
        Ok(())
    }

    /// Flushes if `flush_interval` has passed since the last flush; call it from a timer so
    /// the last chunk reaches the file even when no messages arrive. Returns whether it flushed.
    pub fn flush_if_due(&mut self) -> Result<bool, BagError> {
        if self.last_flush.elapsed() >= self.options.flush_interval {
            self.flush()?;
            return Ok(true);
        }
        Ok(false)
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.count
    }

    /// The bag's metadata as it stands (what `metadata.yaml` will say).
    pub fn metadata(&self) -> BagMetadata {
        let start = self.first_ns.unwrap_or(0);
        let duration = self.last_ns.saturating_sub(start);
        BagMetadata {
            version: 9,
            storage_identifier: "mcap".into(),
            duration_ns: duration,
            starting_time_ns: start,
            message_count: self.count,
            topics: self.topics.iter().map(|t| t.info.clone()).collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: vec![self.file_name.clone()],
            files: vec![FileInfo {
                path: self.file_name.clone(),
                starting_time_ns: start,
                duration_ns: duration,
                message_count: self.count,
            }],
            custom_data: self.custom_data.clone(),
            ros_distro: "jazzy".into(),
        }
    }

    /// Writes the summary and index, closes the MCAP file and writes `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagMetadata, BagError> {
        self.finish_inner()
    }

    fn finish_inner(&mut self) -> Result<BagMetadata, BagError> {
        let path = self.mcap_path();
        let meta = self.metadata();
        let mut w = self.mcap.take().ok_or(BagError::Finished)?;
        let mut rec = BTreeMap::new();
        rec.insert("serialized_metadata".to_string(), meta.to_yaml_body());
        w.write_metadata(&mcap::records::Metadata {
            name: "rosbag2".into(),
            metadata: rec,
        })
        .map_err(|e| BagError::mcap(&path, e))?;
        w.finish().map_err(|e| BagError::mcap(&path, e))?;
        let buf = w.into_inner();
        let file = buf
            .into_inner()
            .map_err(|e| BagError::io(&path, "flush", e.into_error()))?;
        file.sync_all()
            .map_err(|e| BagError::io(&path, "sync", e))?;
        let yaml_path = self.dir.join("metadata.yaml");
        let tmp = self.dir.join("metadata.yaml.tmp");
        fs::write(&tmp, meta.to_yaml()).map_err(|e| BagError::io(&tmp, "write", e))?;
        fs::rename(&tmp, &yaml_path).map_err(|e| BagError::io(&yaml_path, "rename", e))?;
        Ok(meta)
    }
}

impl Drop for BagWriter {
    fn drop(&mut self) {
        if self.mcap.is_some() {
            if let Err(e) = self.finish_inner() {
                eprintln!(
                    "coop_msgs::bag: closing {} on drop failed: {e}",
                    self.dir.display()
                );
            }
        }
    }
}
