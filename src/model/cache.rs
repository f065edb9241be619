//! The speed table as a cache file's bytes, and back (the second of the model's build: the
//! lifting line and the sections take milliseconds and are always computed afresh). Pure:
//! the files themselves are [`crate::cache`]'s.
//!
//! One file per geometry, `table-<key>.bin` in the cache directory, the key a SHA-256 of
//! everything the table depends on: the crate version, the file format version, the source
//! text of the model (every file of `src/model`, so that a changed build of the same
//! version never reads an old table) and every model parameter with the downwash choice
//! (their `Debug` text: every field, floats printed to round-trip exactly). A file is used
//! only if its magic, format version, key, length and payload CRC-32 all match and the
//! decoded table fits the freshly built wing (sizes and every stored index in range);
//! otherwise the table is rebuilt and the file rewritten, and the caller gets one warning
//! naming why. Files are written to a temporary name in the same directory and renamed
//! into place (atomic on POSIX), so a reader never sees half a file; the directory keeps
//! the [`KEEP`] newest tables. The payload is the table's `postcard` encoding (floats as
//! their 8 little-endian bytes: a cached model evaluates bit for bit as a fresh one).

use super::{Downwash, GeometryError, Model, ModelParams, SpeedTable, SpeedTableChoice, BINS, LINEAR, NEAR_BREAK, SUB};
use sha2::{Digest, Sha256};

/// The first bytes of a table file.
const MAGIC: &[u8; 8] = b"FLTABLE\n";
/// Version of the file layout and of the table's encoding; part of the key too (2: the
/// piecewise derived-angle levels, levels.rs; 4: the α_CLmax tie segments).
pub const FORMAT_VERSION: u32 = 4;
/// magic, format version, key, payload length, payload CRC-32.
const HEADER: usize = 8 + 4 + 32 + 8 + 4;

/// The model's source text, hashed into the key (a file added to src/model goes here too).
const SOURCES: &[&str] = &[
    include_str!("mod.rs"),
    include_str!("cache.rs"),
    include_str!("breaks.rs"),
    include_str!("error.rs"),
    include_str!("joukowski.rs"),
    include_str!("levels.rs"),
    include_str!("lift.rs"),
    include_str!("lifting_line.rs"),
    include_str!("params.rs"),
    include_str!("roots.rs"),
    include_str!("stall.rs"),
    include_str!("stratford.rs"),
    include_str!("wing.rs"),
];

/// The cache key of a table: crate version, format version, model source, parameters.
pub fn key(params: &ModelParams, downwash: Downwash) -> [u8; 32] {
    let mut h = Sha256::new();
    let mut field = |b: &[u8]| {
        h.update((b.len() as u64).to_le_bytes());
        h.update(b);
    };
    field(env!("CARGO_PKG_VERSION").as_bytes());
    field(&FORMAT_VERSION.to_le_bytes());
    for s in SOURCES {
        field(s.as_bytes());
    }
    field(format!("{params:?}").as_bytes());
    field(format!("{downwash:?}").as_bytes());
    h.finalize().into()
}

/// The table in `bytes` if the header matches `key` and the payload its length and CRC.
fn decode(bytes: &[u8], key: &[u8; 32]) -> Result<SpeedTable, String> {
    if bytes.len() < HEADER {
        return Err(format!("truncated ({} bytes, header {HEADER})", bytes.len()));
    }
    if &bytes[..8] != MAGIC {
        return Err("not a flipper_lift table file (magic)".into());
    }
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().expect("4 bytes"));
    let format = u32_at(8);
    if format != FORMAT_VERSION {
        return Err(format!("format version {format}, this build reads {FORMAT_VERSION}"));
    }
    if &bytes[12..44] != key {
        return Err("stale: written for other parameters or another build".into());
    }
    let len = u64::from_le_bytes(bytes[44..52].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(format!(
            "truncated or padded: payload {} bytes, header says {len}",
            payload.len()
        ));
    }
    if crc32fast::hash(payload) != u32_at(52) {
        return Err("corrupt: payload checksum mismatch".into());
    }
    postcard::from_bytes(payload).map_err(|e| format!("corrupt: cannot decode the table: {e}"))
}

impl Model {
    /// The model of `params` without its speed table (the lifting line and the sections,
    /// milliseconds): for [`Self::install_table_image`] or [`Self::build_speed_table`].
    pub fn without_table(params: &ModelParams, downwash: Downwash) -> Result<Model, GeometryError> {
        Model::build(params, downwash, SpeedTableChoice::Skip)
    }

    /// Builds the speed table of a model made by [`Self::without_table`].
    pub fn build_speed_table(&mut self) -> Result<(), GeometryError> {
        self.table = self.build_table()?;
        Ok(())
    }

    /// The speed table as the bytes of a cache file for `key`: magic, format version, key,
    /// payload length, payload CRC-32, payload.
    pub fn table_image(&self, key: &[u8; 32]) -> Result<Vec<u8>, String> {
        let payload = postcard::to_stdvec(&self.table).map_err(|e| format!("encoding the table: {e}"))?;
        let mut bytes = Vec::with_capacity(HEADER + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(key);
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        Ok(bytes)
    }

    /// Takes the speed table from a cache file's `bytes` if its header matches `key`, the
    /// payload its length and CRC, and the table this model's wing; otherwise says why and
    /// leaves the model as it was.
    pub fn install_table_image(&mut self, bytes: &[u8], key: &[u8; 32]) -> Result<(), String> {
        let mut table = decode(bytes, key)?;
        table.check(self.wing.stations.len())?;
        table.pack_candidates();
        self.table = table;
        Ok(())
    }
}

impl SpeedTable {
    /// Whether a decoded table fits a wing of `n_st` stations: every length as
    /// [`Model::build_table`] makes it, every stored index in range (so the query cannot
    /// index out of bounds even if a file with a valid checksum held nonsense).
    pub(super) fn check(&self, n_st: usize) -> Result<(), String> {
        let fail = |what: &str| Err(format!("inconsistent table: {what}"));
        let n = self.nodes;
        if n < 4 || self.n_st != n_st || !(self.step.is_finite() && self.step > 0.0) || !self.ln_lo.is_finite() {
            return fail("node count, station count or spacing");
        }
        let intervals = (n - 1) * n_st;
        if self.edges.len() != n * n_st
            || self.bounds.len() != intervals
            || self.over_index.len() != intervals
            || self.bins.len() != (n - 1) * BINS
            || self.sub_nodes != (n - 1) * SUB + 1
            || self.sub_levels.len() != self.sub_nodes
            || self.sub_candidates.len() != self.n_candidates * self.sub_nodes
            || self.sub_stencil_candidates.len() != self.sub_nodes - 3
        {
            return fail("array lengths");
        }
        if let Err(what) = self.levels.check(self.sub_nodes) {
            return fail(what);
        }
        if self
            .bins
            .iter()
            .any(|b| b.start > b.end || b.end as usize > self.members.len())
        {
            return fail("bin ranges");
        }
        if self.members.iter().any(|&m| (m & !NEAR_BREAK) as usize >= n_st) {
            return fail("bin members");
        }
        if self
            .over_index
            .iter()
            .any(|&k| k != u32::MAX && k as usize >= self.overrides.len())
        {
            return fail("override indices");
        }
        if self
            .sub_stencil_candidates
            .iter()
            .flatten()
            .any(|&c| (c & !LINEAR) as usize >= self.n_candidates)
        {
            return fail("candidate indices");
        }
        let ties_ordered = self.tie_index.len() == self.sub_nodes
            && self.tie_index.first() == Some(&0)
            && self.tie_index.last().map(|&k| k as usize) == Some(self.ties.len())
            && self.tie_index.windows(2).all(|w| w[0] <= w[1]);
        let segments_sound = self.ties.iter().all(|s| {
            (0.0..=1.0).contains(&s.x0)
                && s.x0 < s.x1
                && s.x1 <= 1.0
                && !s.knots.is_empty()
                && s.knots.windows(2).all(|w| w[0].0 <= w[1].0)
                && s.knots.iter().all(|k| k.0.is_finite() && k.1.is_finite())
        });
        if !ties_ordered || !segments_sound {
            return fail("tie segments");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_changes_with_every_kind_of_input() {
        let p = ModelParams::default();
        let k = key(&p, Downwash::Full);
        assert_eq!(
            k,
            key(&p.clone(), Downwash::Full),
            "the key is a function of its inputs"
        );
        assert_ne!(k, key(&p, Downwash::Uniform));
        let mut q = p.clone();
        // the smallest change of a float: one ulp
        q.wing.semi_span = f64::from_bits(q.wing.semi_span.to_bits() + 1);
        assert_ne!(k, key(&q, Downwash::Full));
        let mut q = p.clone();
        q.numerics.stations += 1;
        assert_ne!(k, key(&q, Downwash::Full));
    }
}
