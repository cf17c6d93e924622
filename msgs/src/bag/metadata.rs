//! `metadata.yaml` of a rosbag2 bag folder, as Jazzy writes it (version 9).

use std::collections::BTreeMap;

use super::qos::QosProfile;
use super::yaml::{quote, Yaml};

/// One topic of the bag.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicInfo {
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    pub serialization_format: String,
    pub offered_qos_profiles: Vec<QosProfile>,
    /// RIHS01 hash, `""` if unknown.
    pub type_description_hash: String,
    pub message_count: u64,
}

/// One storage file of the bag.
#[derive(Clone, Debug, PartialEq)]
pub struct FileInfo {
    pub path: String,
    pub starting_time_ns: u64,
    pub duration_ns: u64,
    pub message_count: u64,
}

/// `rosbag2_bagfile_information`.
#[derive(Clone, Debug, PartialEq)]
pub struct BagMetadata {
    pub version: u32,
    pub storage_identifier: String,
    pub duration_ns: u64,
    pub starting_time_ns: u64,
    pub message_count: u64,
    pub topics: Vec<TopicInfo>,
    pub compression_format: String,
    pub compression_mode: String,
    pub relative_file_paths: Vec<String>,
    pub files: Vec<FileInfo>,
    pub custom_data: BTreeMap<String, String>,
    pub ros_distro: String,
}

impl BagMetadata {
    fn emit(&self, y: &mut Yaml) {
        y.scalar("version", &self.version.to_string());
        y.scalar("storage_identifier", &quote(&self.storage_identifier));
        y.open("duration");
        y.scalar("nanoseconds", &self.duration_ns.to_string());
        y.close();
        y.open("starting_time");
        y.scalar(
            "nanoseconds_since_epoch",
            &self.starting_time_ns.to_string(),
        );
        y.close();
        y.scalar("message_count", &self.message_count.to_string());
        if self.topics.is_empty() {
            y.scalar("topics_with_message_count", "[]");
        } else {
            y.open_list("topics_with_message_count");
            for t in &self.topics {
                y.list_item();
                y.open("topic_metadata");
                y.scalar("name", &quote(&t.name));
                y.scalar("type", &quote(&t.type_name));
                y.scalar("serialization_format", &quote(&t.serialization_format));
                if t.offered_qos_profiles.is_empty() {
                    y.scalar("offered_qos_profiles", "[]");
                } else {
                    y.open_list("offered_qos_profiles");
                    for q in &t.offered_qos_profiles {
                        y.list_item();
                        q.emit(y);
                        y.end_item();
                    }
                    y.close();
                }
                y.scalar("type_description_hash", &quote(&t.type_description_hash));
                y.close();
                y.scalar("message_count", &t.message_count.to_string());
                y.end_item();
            }
            y.close();
        }
        y.scalar("compression_format", &quote(&self.compression_format));
        y.scalar("compression_mode", &quote(&self.compression_mode));
        y.open_list("relative_file_paths");
        for p in &self.relative_file_paths {
            y.list_scalar(&quote(p));
        }
        y.close();
        y.open_list("files");
        for f in &self.files {
            y.list_item();
            y.scalar("path", &quote(&f.path));
            y.open("starting_time");
            y.scalar("nanoseconds_since_epoch", &f.starting_time_ns.to_string());
            y.close();
            y.open("duration");
            y.scalar("nanoseconds", &f.duration_ns.to_string());
            y.close();
            y.scalar("message_count", &f.message_count.to_string());
            y.end_item();
        }
        y.close();
        if self.custom_data.is_empty() {
            y.scalar("custom_data", "~");
        } else {
            y.open("custom_data");
            for (k, v) in &self.custom_data {
                y.scalar(&quote(k), &quote(v));
            }
            y.close();
        }
        y.scalar("ros_distro", &quote(&self.ros_distro));
    }

    /// The `metadata.yaml` text.
    pub fn to_yaml(&self) -> String {
        let mut y = Yaml::new(2);
        self.emit(&mut y);
        format!("rosbag2_bagfile_information:\n{}", y.finish())
    }

    /// The metadata without the top-level key: what rosbag2 stores in the MCAP `rosbag2`
    /// metadata record as `serialized_metadata`.
    pub fn to_yaml_body(&self) -> String {
        let mut y = Yaml::new(0);
        self.emit(&mut y);
        y.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_parses_back_with_the_rosbag2_keys() {
        let m = BagMetadata {
            version: 9,
            storage_identifier: "mcap".into(),
            duration_ns: 5,
            starting_time_ns: 7,
            message_count: 2,
            topics: vec![TopicInfo {
                name: "/a".into(),
                type_name: "std_msgs/msg/String".into(),
                serialization_format: "cdr".into(),
                offered_qos_profiles: vec![QosProfile::reliable(10)],
                type_description_hash: "RIHS01_00".into(),
                message_count: 2,
            }],
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: vec!["b_0.mcap".into()],
            files: vec![FileInfo {
                path: "b_0.mcap".into(),
                starting_time_ns: 7,
                duration_ns: 5,
                message_count: 2,
            }],
            custom_data: BTreeMap::new(),
            ros_distro: "jazzy".into(),
        };
        let v: serde_yaml::Value = serde_yaml::from_str(&m.to_yaml()).unwrap();
        let b = &v["rosbag2_bagfile_information"];
        assert_eq!(b["version"], 9);
        assert_eq!(b["starting_time"]["nanoseconds_since_epoch"], 7);
        let t = &b["topics_with_message_count"][0];
        assert_eq!(t["message_count"], 2);
        assert_eq!(t["topic_metadata"]["name"], "/a");
        assert_eq!(
            t["topic_metadata"]["offered_qos_profiles"][0]["history"],
            "keep_last"
        );
        assert_eq!(b["compression_format"], "");
        assert!(b["custom_data"].is_null());
        assert_eq!(b["files"][0]["path"], "b_0.mcap");
        assert_eq!(b["relative_file_paths"][0], "b_0.mcap");
        let body: serde_yaml::Value = serde_yaml::from_str(&m.to_yaml_body()).unwrap();
        assert_eq!(&body, b);
    }
}
