//! ROS 2 CDR payloads: the 4-byte encapsulation header then the body, through
//! `cdr_encoding` (the encoder ros2-client uses on the wire), so the replay writes exactly
//! the bytes the node publishes.

use byteorder::{BigEndian, LittleEndian};
use serde::{de::DeserializeOwned, Serialize};
use thiserror::Error;

/// Encapsulation header of a little-endian plain CDR payload (`CDR_LE`).
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// Encapsulation header of a big-endian plain CDR payload (`CDR_BE`).
pub const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// Why a payload could not be encoded or decoded.
#[derive(Debug, Error)]
pub enum CdrError {
    #[error("payload of {0} bytes is shorter than the 4-byte CDR encapsulation header")]
    TooShort(usize),
    #[error("unsupported CDR encapsulation {0:02x?} (only plain CDR, big or little endian)")]
    Encapsulation([u8; 2]),
    #[error("CDR: {0}")]
    Codec(#[from] cdr_encoding::Error),
}

/// Serialises `value` as a little-endian CDR payload with its encapsulation header.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, CdrError> {
    let mut out = Vec::with_capacity(128);
    encode_into(value, &mut out)?;
    Ok(out)
}

/// [`encode`] into `out` (cleared first), reusing its allocation.
pub fn encode_into<T: Serialize>(value: &T, out: &mut Vec<u8>) -> Result<(), CdrError> {
    out.clear();
    encode_append(value, out)
}

/// [`encode_into`] appending to `out` (the payload starts at `out.len()`; CDR alignment
/// is relative to the payload's own start, so what was there before does not matter).
pub fn encode_append<T: Serialize>(value: &T, out: &mut Vec<u8>) -> Result<(), CdrError> {
    out.extend_from_slice(&CDR_LE);
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut *out, value)?;
    Ok(())
}

/// Deserialises a CDR payload (either byte order) after its encapsulation header.
pub fn decode<T: DeserializeOwned>(payload: &[u8]) -> Result<T, CdrError> {
    if payload.len() < 4 {
        return Err(CdrError::TooShort(payload.len()));
    }
    let body = &payload[4..];
    let (v, _) = match [payload[0], payload[1]] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<T, LittleEndian>(body)?,
        [0x00, 0x00] => cdr_encoding::from_bytes::<T, BigEndian>(body)?,
        other => return Err(CdrError::Encapsulation(other)),
    };
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::{Float64, Header, LiftPrediction, Time};

    #[test]
    fn float64_matches_rosbags_bytes() {
        // bytes rosbags 0.11 wrote for std_msgs/Float64(data=2.25)
        let p = encode(&Float64 { data: 2.25 }).unwrap();
        assert_eq!(p, [0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0x40]);
        let back: Float64 = decode(&p).unwrap();
        assert_eq!(back, Float64 { data: 2.25 });
        let be = [0u8, 0, 0, 0, 0x40, 2, 0, 0, 0, 0, 0, 0];
        assert_eq!(decode::<Float64>(&be).unwrap(), Float64 { data: 2.25 });
    }

    #[test]
    fn prediction_round_trips_and_bad_payloads_are_errors() {
        let m = LiftPrediction {
            header: Header {
                stamp: Time { sec: 3, nanosec: 7 },
                frame_id: "fl".into(),
            },
            lift: 1.5,
            status: 3,
            status_text: "x".into(),
            ..Default::default()
        };
        let p = encode(&m).unwrap();
        assert_eq!(decode::<LiftPrediction>(&p).unwrap(), m);
        assert!(matches!(decode::<Float64>(&[0, 1]), Err(CdrError::TooShort(2))));
        assert!(decode::<Float64>(&[0, 1, 0, 0, 1, 2]).is_err());
        assert!(matches!(
            decode::<Float64>(&[0, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
            Err(CdrError::Encapsulation(_))
        ));
    }
}
