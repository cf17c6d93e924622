//! CDR (XCDR1, as ROS 2 with Fast DDS and rustdds put it on the wire and rosbag2 stores it).
//!
//! The payload is the 4-byte encapsulation header (`00 01 00 00` = CDR little endian, options 0)
//! followed by the body, aligned relative to the body start. The body is encoded with
//! `cdr-encoding` 0.11, the crate rustdds 0.15 (ros2-client 0.12) uses, so our bags hold the same
//! bytes as our publishers send.

use byteorder::{BigEndian, LittleEndian};
use serde::{de::DeserializeOwned, Serialize};

use crate::errors::CdrError;

/// Encapsulation header for CDR little endian (`CDR_LE`), options zero.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Serializes `msg` to a CDR payload with the encapsulation header.
pub fn to_cdr<T: Serialize>(msg: &T) -> Result<Vec<u8>, CdrError> {
    let mut out = Vec::with_capacity(64);
    out.extend_from_slice(&CDR_LE_HEADER);
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, msg)?;
    Ok(out)
}

/// Serializes into `buf` (cleared first), reusing its allocation.
pub fn to_cdr_into<T: Serialize>(msg: &T, buf: &mut Vec<u8>) -> Result<(), CdrError> {
    buf.clear();
    buf.extend_from_slice(&CDR_LE_HEADER);
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut *buf, msg)?;
    Ok(())
}

/// Deserializes a CDR payload (with encapsulation header, little or big endian).
pub fn from_cdr<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    if bytes.len() < 4 {
        return Err(CdrError::TooShort(bytes.len()));
    }
    let body = &bytes[4..];
    match (bytes[0], bytes[1]) {
        (0x00, 0x01) => Ok(cdr_encoding::from_bytes::<T, LittleEndian>(body)?.0),
        (0x00, 0x00) => Ok(cdr_encoding::from_bytes::<T, BigEndian>(body)?.0),
        (a, b) => Err(CdrError::Encapsulation(a, b)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::std_msgs::String as RosString;

    #[test]
    fn string_bytes_as_rmw_writes_them() {
        let b = to_cdr(&RosString {
            data: "hello".into(),
        })
        .unwrap();
        assert_eq!(b, [0, 1, 0, 0, 6, 0, 0, 0, b'h', b'e', b'l', b'l', b'o', 0]);
        let back: RosString = from_cdr(&b).unwrap();
        assert_eq!(back.data, "hello");
    }

    #[test]
    fn bad_headers_are_errors() {
        assert!(matches!(
            from_cdr::<RosString>(&[0, 1]),
            Err(CdrError::TooShort(2))
        ));
        assert!(matches!(
            from_cdr::<RosString>(&[0, 7, 0, 0, 1, 0, 0, 0, 0]),
            Err(CdrError::Encapsulation(0, 7))
        ));
        assert!(matches!(
            from_cdr::<RosString>(&[0, 1, 0, 0, 9, 0, 0, 0, b'x']),
            Err(CdrError::Codec(_))
        ));
    }
}
