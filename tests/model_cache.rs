//! The on-disk speed-table cache (src/model/cache.rs, issue 11): a table read from the cache
//! evaluates bit for bit as a freshly built one; a corrupt, truncated, stale or
//! inconsistent file is rebuilt (and rewritten) with one warning; nothing is written where
//! the cache is off. Every cache here lives in a fresh directory under target/test-tmp.
//!
//! The reference is always a fresh `Model::new` of the same parameters, never the cache.

#[path = "common/mod.rs"]
mod common;

use flipper_lift::cache::{self, Outcome, TableCache};
use flipper_lift::model::cache::key as table_key;
use flipper_lift::model::{Model, ModelParams, Mount, Planform};

/// A geometry that builds in a fraction of a second (fewer stations and modes than the
/// default's 720 / 96), for the failure cases that rebuild several times.
fn small() -> ModelParams {
    let mut p = ModelParams::default();
    p.numerics.stations = 120;
    p.numerics.modes = 64;
    p
}

/// Every (U, α) of the comparison grid: 30 speeds log-spaced over the table range and
/// beyond it on both sides (floor and max-speed flags), 73 angles from −36° to 36°.
fn grid() -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for i in 0..30 {
        let u = (0.03f64.ln() + i as f64 / 29.0 * (25.0f64.ln() - 0.03f64.ln())).exp();
        for k in 0..73 {
            v.push((u, (-36.0 + k as f64).to_radians()));
        }
    }
    v
}

/// Asserts `a` and `b` evaluate identically on the grid: every field of every prediction
/// (their Debug text: floats in Rust's shortest round-trip form, so equal text is equal
/// bits for every non-NaN value, and -0.0 differs from 0.0), errors included.
fn assert_identical(a: &Model, b: &Model, ctx: &str) {
    let mut n = 0;
    for (u, al) in grid() {
        let (x, y) = (format!("{:?}", a.evaluate(u, al)), format!("{:?}", b.evaluate(u, al)));
        assert_eq!(x, y, "{ctx}: U = {u}, alpha = {al}");
        n += 1;
    }
    assert_eq!(n, 30 * 73);
}

fn warnings_of(r: &cache::Report) -> Vec<String> {
    r.warnings()
}

#[test]
fn a_cached_table_evaluates_bit_for_bit_as_a_fresh_build() {
    let dir = common::temp_dir("cache-identical");
    let c = TableCache::new(&dir);
    let mut tapered = ModelParams::default();
    tapered.wing.planform = Planform::Tapered;
    tapered.wing.taper_ratio = 0.4;
    tapered.wing.mount = Mount::Wall;
    for (name, p) in [("default", ModelParams::default()), ("tapered wall", tapered)] {
        let fresh = Model::new(&p).unwrap();
        let (first, r1) = c.model(&p, Default::default()).unwrap();
        assert_eq!(r1.outcome, Outcome::Miss, "{name}");
        assert!(r1.path.exists() && r1.write_error.is_none(), "{name}: {r1:?}");
        let (cached, r2) = c.model(&p, Default::default()).unwrap();
        assert_eq!(r2.outcome, Outcome::Hit, "{name}");
        assert!(warnings_of(&r2).is_empty());
        assert_eq!(cached.table_nodes(), fresh.table_nodes());
        assert_identical(&fresh, &first, &format!("{name}: built through the cache"));
        assert_identical(&fresh, &cached, &format!("{name}: read from the cache"));
    }
    // one file per geometry, no temporary files left behind
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(
        names.iter().all(|n| n.starts_with("table-") && n.ends_with(".bin")),
        "{names:?}"
    );
}

/// Writes a valid file for `p`, damages it with `damage`, and checks that the next load
/// rebuilds with one warning containing `why`, rewrites a valid file (the load after is a
/// hit) and gives a model identical to a fresh build.
fn rebuilt_after(tag: &str, damage: impl Fn(&mut Vec<u8>), why: &str) {
    let dir = common::temp_dir(tag);
    let c = TableCache::new(&dir);
    let p = small();
    let (_, r) = c.model(&p, Default::default()).unwrap();
    assert_eq!(r.outcome, Outcome::Miss);
    let mut bytes = std::fs::read(&r.path).unwrap();
    damage(&mut bytes);
    std::fs::write(&r.path, &bytes).unwrap();
    let (m, r) = c.model(&p, Default::default()).unwrap();
    match &r.outcome {
        Outcome::Rebuilt(text) => assert!(text.contains(why), "{tag}: {text}"),
        o => panic!("{tag}: {o:?}, expected a rebuild"),
    }
    let w = warnings_of(&r);
    assert_eq!(w.len(), 1, "{tag}: {w:?}");
    assert!(w[0].contains("rebuilt") && w[0].contains(why), "{tag}: {w:?}");
    assert_identical(&Model::new(&p).unwrap(), &m, tag);
    let (_, again) = c.model(&p, Default::default()).unwrap();
    assert_eq!(again.outcome, Outcome::Hit, "{tag}: the rebuilt file is valid");
}

#[test]
fn a_corrupt_payload_is_rebuilt() {
    // one bit of one float in the middle of the payload
    rebuilt_after(
        "cache-corrupt",
        |b| {
            let i = b.len() / 2;
            b[i] ^= 0x04
        },
        "checksum",
    );
}

#[test]
fn a_truncated_file_is_rebuilt() {
    rebuilt_after("cache-truncated", |b| b.truncate(b.len() * 2 / 3), "truncated");
    rebuilt_after("cache-header-only", |b| b.truncate(20), "truncated");
    rebuilt_after("cache-empty", |b| b.clear(), "truncated");
}

#[test]
fn a_foreign_or_other_version_file_is_rebuilt() {
    rebuilt_after("cache-magic", |b| b[0] = b'X', "magic");
    rebuilt_after("cache-format", |b| b[8] = b[8].wrapping_add(1), "format version");
}

#[test]
fn a_stale_key_is_rebuilt() {
    // the file of another geometry under this geometry's name (as if the parameters had
    // changed and the name were not part of the key)
    let dir = common::temp_dir("cache-stale");
    let c = TableCache::new(&dir);
    let p = small();
    let mut q = small();
    q.wing.semi_span *= 1.01;
    let (_, rp) = c.model(&p, Default::default()).unwrap();
    let path_q = c.path(&table_key(&q, Default::default()));
    std::fs::copy(&rp.path, &path_q).unwrap();
    let (m, rq) = c.model(&q, Default::default()).unwrap();
    assert_eq!(rq.path, path_q);
    assert!(
        matches!(&rq.outcome, Outcome::Rebuilt(t) if t.contains("stale")),
        "{rq:?}"
    );
    assert_eq!(warnings_of(&rq).len(), 1);
    assert_identical(&Model::new(&q).unwrap(), &m, "stale key");
}

#[test]
fn a_valid_file_of_another_station_count_is_refused() {
    // a file whose header is right for this geometry (key rewritten, checksum of the
    // payload still valid) but whose table was built for 119 stations: the structural
    // check refuses it before any query could index past the wing
    let dir = common::temp_dir("cache-inconsistent");
    let c = TableCache::new(&dir);
    let p = small();
    let mut q = small();
    q.numerics.stations = 119;
    let (_, rq) = c.model(&q, Default::default()).unwrap();
    let key_p = table_key(&p, Default::default());
    let mut bytes = std::fs::read(&rq.path).unwrap();
    bytes[12..44].copy_from_slice(&key_p);
    std::fs::write(c.path(&key_p), &bytes).unwrap();
    let (m, rp) = c.model(&p, Default::default()).unwrap();
    assert!(
        matches!(&rp.outcome, Outcome::Rebuilt(t) if t.contains("inconsistent")),
        "{rp:?}"
    );
    assert_identical(&Model::new(&p).unwrap(), &m, "inconsistent table");
}

#[test]
fn an_unwritable_directory_warns_and_still_builds() {
    let dir = common::temp_dir("cache-unwritable");
    // a file where the cache directory should be
    let not_a_dir = dir.join("file");
    std::fs::write(&not_a_dir, b"x").unwrap();
    let (m, r) = TableCache::new(&not_a_dir).model(&small(), Default::default()).unwrap();
    assert!(r.write_error.is_some(), "{r:?}");
    assert_eq!(warnings_of(&r).len(), 1, "{r:?}");
    assert_identical(&Model::new(&small()).unwrap(), &m, "unwritable");
}

#[test]
fn cache_off_builds_without_writing() {
    let (m, report) = cache::build(None, &small()).unwrap();
    assert!(report.is_none());
    assert_identical(&Model::new(&small()).unwrap(), &m, "cache off");
}
