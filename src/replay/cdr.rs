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

/// A `LiftPrediction` payload (little-endian, with its encapsulation header) appended to
/// `out`, written field by field: the bytes [`encode_append`] gives for the message with
/// these fields (tested against it), without building the message or going through serde.
/// `numbers` are the 13 numeric fields in message order ([`LiftPrediction::numbers`]).
///
/// The layout (plain CDR, alignment relative to the body after the 4-byte header): stamp
/// `int32 sec` at 0, `uint32 nanosec` at 4; `frame_id` as `uint32` length (bytes + NUL)
/// at 8, the bytes, NUL; the 13 `float64` each on an 8-byte boundary; `uint8 status`;
/// `status_text` with its length on a 4-byte boundary.
pub fn encode_lift_prediction(
    stamp: crate::msgs::Time,
    frame_id: &str,
    numbers: &[f64; 13],
    status: u8,
    status_text: &str,
    out: &mut Vec<u8>,
) -> Result<(), CdrError> {
    fn string(s: &str, body: &mut Vec<u8>, start: usize) -> Result<(), CdrError> {
        pad(body, start, 4);
        let len = u32::try_from(s.len() + 1)
            .map_err(|_| CdrError::Codec(cdr_encoding::Error::Message("string too long".into())))?;
        body.extend_from_slice(&len.to_le_bytes());
        body.extend_from_slice(s.as_bytes());
        body.push(0);
        Ok(())
    }
    fn pad(body: &mut Vec<u8>, start: usize, to: usize) {
        let at = body.len() - start;
        body.resize(body.len() + (to - at % to) % to, 0);
    }
    out.reserve(4 + 12 + frame_id.len() + 8 + 13 * 8 + 8 + status_text.len() + 1);
    out.extend_from_slice(&CDR_LE);
    let start = out.len();
    out.extend_from_slice(&stamp.sec.to_le_bytes());
    out.extend_from_slice(&stamp.nanosec.to_le_bytes());
    string(frame_id, out, start)?;
    pad(out, start, 8);
    for x in numbers {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out.push(status);
    string(status_text, out, start)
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

    /// The hand-written encoder against serde's (`cdr_encoding`, what the node publishes):
    /// every frame_id and status text length 0..=17 (all alignments of the strings and of
    /// the numbers after them), numbers with distinct bit patterns, every status.
    #[test]
    fn the_field_by_field_encoder_gives_serde_s_bytes() {
        let mut n = 0u64;
        for frame_len in 0..=17usize {
            for text_len in 0..=17usize {
                let mut numbers = [0.0; 13];
                for (k, x) in numbers.iter_mut().enumerate() {
                    n += 1;
                    *x = f64::from_bits(0x3ff0_0000_0000_0000 ^ (n.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 12))
                        * if k % 2 == 0 { 1.0 } else { -1.0 };
                }
                let m = LiftPrediction {
                    header: Header {
                        stamp: Time {
                            sec: -3 + frame_len as i32,
                            nanosec: 999_999_999 - text_len as u32,
                        },
                        frame_id: "abcdefghijklmnopqr"[..frame_len].into(),
                    },
                    flow_speed: numbers[0],
                    angle_of_attack: numbers[1],
                    lift: numbers[2],
                    lift_coefficient: numbers[3],
                    stall_fraction: numbers[4],
                    stall_margin: numbers[5],
                    onset_margin: numbers[6],
                    lift_slope: numbers[7],
                    validity_number: numbers[8],
                    drag: numbers[9],
                    drag_coefficient: numbers[10],
                    root_bending_moment: numbers[11],
                    span_center_of_pressure: numbers[12],
                    status: (frame_len + text_len) as u8 % 5,
                    status_text: "stale input: ok, x"[..text_len].into(),
                };
                let want = encode(&m).unwrap();
                let mut got = vec![7u8; frame_len]; // appended after other bytes
                encode_lift_prediction(
                    m.header.stamp,
                    &m.header.frame_id,
                    &numbers,
                    m.status,
                    &m.status_text,
                    &mut got,
                )
                .unwrap();
                assert_eq!(
                    &got[frame_len..],
                    &want[..],
                    "frame_id {frame_len} B, text {text_len} B"
                );
                assert_eq!(decode::<LiftPrediction>(&got[frame_len..]).unwrap(), m);
            }
        }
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
