//! What a type needs to travel on a topic.

use serde::{de::DeserializeOwned, Serialize};

/// A ROS 2 message type: serde (CDR through ros2-client) plus its ROS type name
/// `pkg/msg/Type`. Implemented for every `coop_msgs::RosMessage`.
pub trait Message: Serialize + DeserializeOwned + Clone + Send + Sync + 'static {
    /// `pkg/msg/Type`, e.g. `std_msgs/msg/String`.
    fn type_name() -> &'static str;
}

impl<T: coop_msgs::RosMessage + Send + Sync + 'static> Message for T {
    fn type_name() -> &'static str {
        T::TYPE_NAME
    }
}

/// Splits `pkg/msg/Type` (or `pkg/Type`) into (`pkg`, `Type`).
pub fn split_type_name(full: &str) -> Option<(&str, &str)> {
    let mut it = full.split('/');
    let pkg = it.next()?;
    let a = it.next()?;
    match (it.next(), it.next()) {
        (None, None) => Some((pkg, a)),
        (Some(t), None) if a == "msg" => Some((pkg, t)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn split() {
        assert_eq!(
            super::split_type_name("std_msgs/msg/String"),
            Some(("std_msgs", "String"))
        );
        assert_eq!(super::split_type_name("a/B"), Some(("a", "B")));
        assert_eq!(super::split_type_name("a/srv/B"), None);
        assert_eq!(super::split_type_name("a"), None);
    }
}
