//! Raw (undecoded) samples: a rustdds deserializer adapter that keeps the serialized bytes.
//!
//! rustdds hands a decoder the payload after the 4-byte encapsulation header together with
//! its representation identifier. The adapter puts the header back (representation
//! identifier, options zero: RTPS 2.3 section 10.5 says the receiver ignores the options) and
//! keeps the payload bytes exactly as received, so the bag holds what the publisher sent,
//! never a re-serialisation.

use ros2_client::dds::rustdds::no_key::{Decode, DefaultDecoder, DeserializerAdapter};
use ros2_client::dds::rustdds::RepresentationIdentifier;

/// One serialized message: encapsulation header (4 bytes) + CDR payload.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawSample(pub Vec<u8>);

/// Decoding failure: a representation other than plain CDR.
#[derive(Debug, thiserror::Error)]
#[error("unsupported data representation {0:?} (only CDR little/big endian are recorded)")]
pub struct RawError(pub [u8; 2]);

/// The adapter type given to `create_simple_datareader_no_key`.
pub struct RawAdapter;

/// The (stateless) decoder.
#[derive(Clone, Copy, Debug, Default)]
pub struct RawDecoder;

/// The two header bytes of a representation identifier.
pub fn representation_bytes(r: RepresentationIdentifier) -> Option<[u8; 2]> {
    if r == RepresentationIdentifier::CDR_LE {
        Some([0x00, 0x01])
    } else if r == RepresentationIdentifier::CDR_BE {
        Some([0x00, 0x00])
    } else {
        None
    }
}

/// Header + payload in one buffer.
pub fn with_header(rep: [u8; 2], payload: &[u8]) -> Vec<u8> {
    let mut v = Vec::with_capacity(payload.len() + 4);
    v.extend_from_slice(&[rep[0], rep[1], 0, 0]);
    v.extend_from_slice(payload);
    v
}

impl<'de> Decode<'de, RawSample> for RawDecoder {
    type Error = RawError;

    fn decode_bytes(
        self,
        input_bytes: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<RawSample, RawError> {
        match representation_bytes(encoding) {
            Some(rep) => Ok(RawSample(with_header(rep, input_bytes))),
            None => Err(RawError([0xff, 0xff])),
        }
    }
}

impl DeserializerAdapter<RawSample> for RawAdapter {
    type Error = RawError;
    type Decoded = RawSample;

    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &[
            RepresentationIdentifier::CDR_LE,
            RepresentationIdentifier::CDR_BE,
        ]
    }

    fn transform_decoded(decoded: RawSample) -> RawSample {
        decoded
    }
}

impl DefaultDecoder<RawSample> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_restored_and_bytes_kept() {
        let payload = [1u8, 2, 3, 4, 5, 6, 7];
        let s = RawAdapter::from_bytes(&payload, RepresentationIdentifier::CDR_LE).unwrap();
        assert_eq!(s.0, vec![0, 1, 0, 0, 1, 2, 3, 4, 5, 6, 7]);
        let s = RawAdapter::from_bytes(&payload, RepresentationIdentifier::CDR_BE).unwrap();
        assert_eq!(&s.0[..4], &[0, 0, 0, 0]);
        assert!(RawDecoder
            .decode_bytes(&payload, RepresentationIdentifier::PL_CDR_LE)
            .is_err());
    }

    #[test]
    fn same_bytes_as_coop_msgs_serialisation() {
        // A sample serialized by coop_msgs (ros2-client's CDR) comes back byte for byte.
        let m = coop_msgs::std_msgs::String {
            data: "hello".into(),
        };
        let full = coop_msgs::to_cdr(&m).unwrap();
        let s = RawAdapter::from_bytes(&full[4..], RepresentationIdentifier::CDR_LE).unwrap();
        assert_eq!(s.0, full);
    }
}
