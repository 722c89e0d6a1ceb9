//! Checkpoints: the kernel state plus what the host recorded, written atomically.
//!
//! File layout (little endian): magic `SPHCKPT4`; the numerics version of the kernel that
//! wrote it (`sph_kernel::NUMERICS`, u64); the run's fingerprint (u64 length + UTF-8: case
//! name, precision and every physical setting); the step (u64); the recorder (gauge count,
//! sample count, the samples as f64 bits; the time of the state before the last step, at which
//! snapshots were last looked at, as f64 bits; the count and the times of the snapshots
//! written; the dam-break samples (time, front, height, sheet front); the probe samples: their
//! count, the values per sample, then each sample's time and values); the length of the
//! kernel's checkpoint (u64); a SHA-256 of the header (everything so far); the kernel's
//! checkpoint (see `Simulation::write_checkpoint`); and a SHA-256 of everything before it. A
//! corrupt file, one written for another case or by a kernel of another numerics version is
//! an error (exit status 2), never a silent restart; a damaged header is reported as damaged,
//! not as another case's.
//!
//! Reading checks before it hashes the whole file: the file must be a regular file (a FIFO
//! would block), its header's checksum must hold, and its length must be the one its header
//! implies, with the kernel's part exactly the length this scene's checkpoint has, so a huge
//! file that merely starts like a checkpoint is refused at once.

use crate::error::InputError;
use crate::error::{IoContext as _, RunError};
use crate::output::io::write_atomic_with;
use crate::run::Recorder;
use sha2::{Digest, Sha256};
use sph_kernel::{Real, Simulation};
use std::fs::File;
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

const MAGIC: &[u8; 8] = b"SPHCKPT4";

fn put_u64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// Writes `path` atomically.
pub(crate) fn write<R: Real>(
    path: &Path,
    fingerprint: &str,
    sim: &Simulation<'_, R>,
    rec: &Recorder,
) -> Result<(), RunError> {
    // The recorder's part is built in memory (small); the kernel's state, hashed on the way,
    // streams to the file (17 MB at 250,000 particles).
    let mut out = Vec::with_capacity(1024);
    out.extend_from_slice(MAGIC);
    put_u64(&mut out, u64::from(sph_kernel::NUMERICS));
    put_u64(&mut out, fingerprint.len() as u64);
    out.extend_from_slice(fingerprint.as_bytes());
    put_u64(&mut out, sim.steps());
    put_u64(&mut out, rec.gauge_y.len() as u64);
    put_u64(&mut out, rec.gauge_t.len() as u64);
    for (k, t) in rec.gauge_t.iter().enumerate() {
        put_u64(&mut out, t.to_bits());
        for g in &rec.gauge_y {
            put_u64(&mut out, g[k].to_bits());
        }
    }
    put_u64(&mut out, rec.snap_checked.to_bits());
    put_u64(&mut out, rec.snapshots_written.len() as u64);
    for t in &rec.snapshots_written {
        put_u64(&mut out, t.to_bits());
    }
    let dam = rec.dam.as_ref();
    put_u64(&mut out, dam.map_or(0, |p| p.times().len()) as u64);
    if let Some(p) = dam {
        for k in 0..p.times().len() {
            for v in [
                p.times()[k],
                p.fronts()[k],
                p.heights()[k],
                p.sheet_fronts()[k],
            ] {
                put_u64(&mut out, v.to_bits());
            }
        }
    }
    let probes = rec.probes.as_ref();
    put_u64(&mut out, probes.map_or(0, |p| p.t.len()) as u64);
    put_u64(&mut out, probes.map_or(0, |p| p.channels()) as u64);
    if let Some(p) = probes {
        for (k, t) in p.t.iter().enumerate() {
            put_u64(&mut out, t.to_bits());
            for v in p.row(k) {
                put_u64(&mut out, v.to_bits());
            }
        }
    }
    put_u64(&mut out, sim.checkpoint_len() as u64);
    let header_hash = Sha256::digest(&out);
    out.extend_from_slice(&header_hash);
    write_atomic_with(path, |w| {
        let mut hash = Sha256::new();
        hash.update(&out);
        w.write_all(&out)?;
        let mut failed = None;
        sim.write_checkpoint(|b| {
            if failed.is_none() {
                hash.update(b);
                failed = w.write_all(b).err();
            }
        });
        match failed {
            Some(e) => Err(e),
            None => w.write_all(&hash.finalize()),
        }
    })
    .at(path)?;
    remember(path, sim.steps(), sim.time().to_f64());
    // The checkpoint of a replaced run kept aside (crate::output::folder) is superseded.
    let _ = std::fs::remove_file(path.with_file_name(crate::output::folder::PREVIOUS_CHECKPOINT));
    Ok(())
}

/// The last checkpoint this process wrote or resumed, by path: step and time.
static LAST: std::sync::Mutex<Vec<(std::path::PathBuf, u64, f64)>> =
    std::sync::Mutex::new(Vec::new());

fn remember(path: &Path, step: u64, t: f64) {
    let mut last = LAST.lock().unwrap_or_else(|e| e.into_inner());
    last.retain(|(p, ..)| p != path);
    last.push((path.to_path_buf(), step, t));
}

/// The step and time of the checkpoint at `path` that this process wrote or resumed last.
pub fn last(path: &Path) -> Option<(u64, f64)> {
    let last = LAST.lock().unwrap_or_else(|e| e.into_inner());
    last.iter()
        .find(|(p, ..)| p == path)
        .map(|&(_, s, t)| (s, t))
}

/// The newest checkpoint this process wrote or resumed (for the message of a second signal).
pub fn newest() -> Option<(std::path::PathBuf, u64, f64)> {
    let last = LAST.lock().unwrap_or_else(|e| e.into_inner());
    last.last().cloned()
}

/// Forgets the checkpoint at `path` (a new run starts there).
pub fn forget(path: &Path) {
    LAST.lock()
        .unwrap_or_else(|e| e.into_inner())
        .retain(|(p, ..)| p != path);
}

/// Reads the file's fields in order, counting and hashing the bytes it has consumed.
struct Reader<R> {
    inner: R,
    pos: u64,
    hash: Sha256,
}

impl<R: Read> Reader<R> {
    fn take(&mut self, n: usize) -> Option<Vec<u8>> {
        let mut v = vec![0; n];
        self.inner.read_exact(&mut v).ok()?;
        self.pos += n as u64;
        self.hash.update(&v);
        Some(v)
    }
    fn u64(&mut self) -> Option<u64> {
        let mut a = [0u8; 8];
        self.inner.read_exact(&mut a).ok()?;
        self.pos += 8;
        self.hash.update(a);
        Some(u64::from_le_bytes(a))
    }
}

/// Feeds `len` bytes of `file` from `offset` to `sink` in pieces of 64 KiB.
fn stream(file: &mut File, offset: u64, len: u64, sink: &mut dyn FnMut(&[u8])) -> io::Result<()> {
    file.seek(SeekFrom::Start(offset))?;
    let mut buf = vec![0u8; 1 << 16];
    let mut left = len;
    while left > 0 {
        let n = buf.len().min(usize::try_from(left).unwrap_or(usize::MAX));
        file.read_exact(&mut buf[..n])?;
        sink(&buf[..n]);
        left -= n as u64;
    }
    Ok(())
}

/// Restores `sim` and `rec` from `path`; errors name the file and what is wrong. The file is
/// read in pieces (the kernel's state is 17 MB at 250,000 particles): the header first (its
/// lengths checked against the file's), then once for its digest, twice for the kernel's part
/// (checked, then filled), all through one open handle, so a checkpoint replaced meanwhile
/// (they are written atomically) is not mixed in.
pub(crate) fn restore<R: Real>(
    path: &Path,
    fingerprint: &str,
    sim: &mut Simulation<'_, R>,
    rec: &mut Recorder,
) -> Result<(), RunError> {
    let err = |m: &str| resume_error(path, m);
    let cannot = |e: io::Error| err(&format!("cannot read: {e}"));
    let (mut file, size) = open_checkpoint(path)?;
    let body = size - 32;
    let h = read_header(&mut file, body).ok_or_else(|| err(MALFORMED))?;
    h.check(fingerprint, sim, rec, size).map_err(|m| err(&m))?;
    let mut hash = Sha256::new();
    stream(&mut file, 0, body, &mut |b| hash.update(b)).map_err(cannot)?;
    let mut digest = [0u8; 32];
    file.read_exact(&mut digest).map_err(cannot)?;
    if hash.finalize().as_slice() != digest {
        return Err(err("checksum mismatch: the checkpoint is corrupt"));
    }
    let mut failed = None;
    let restored = sim.restore_checkpoint_from(|sink| {
        if failed.is_none() {
            failed = stream(&mut file, h.offset, h.klen, sink).err();
        }
    });
    if let Some(e) = failed {
        return Err(cannot(e));
    }
    restored.map_err(|e| err(&e.to_string()))?;
    remember(path, sim.steps(), sim.time().to_f64());
    h.apply(rec);
    Ok(())
}

/// The message of a checkpoint that is cut short or does not parse.
const MALFORMED: &str = "truncated or malformed checkpoint";

/// A checkpoint that cannot be resumed: bad input naming the file and `--resume`.
fn resume_error(path: &Path, message: &str) -> RunError {
    RunError::Input(InputError {
        file: path.display().to_string(),
        key: "--resume".into(),
        message: message.to_string(),
    })
}

/// Opens a checkpoint, after its magic (its size in bytes beside it): refused when it is not
/// a regular file, too short, or not a checkpoint of this format.
fn open_checkpoint(path: &Path) -> Result<(File, u64), RunError> {
    let err = |m: &str| resume_error(path, m);
    let cannot = |e: io::Error| err(&format!("cannot read: {e}"));
    // Before opening: opening a FIFO blocks until a writer comes.
    let meta = std::fs::metadata(path).map_err(cannot)?;
    if !meta.is_file() {
        return Err(err(
            "not a regular file (a directory, FIFO, socket or device): expected a checkpoint file",
        ));
    }
    let mut file = File::open(path).map_err(cannot)?;
    let size = file.metadata().map_err(cannot)?.len();
    let mut magic = [0u8; 8];
    if size < (MAGIC.len() + 64) as u64 || file.read_exact(&mut magic).is_err() || &magic != MAGIC {
        if let Some(v) = magic
            .strip_prefix(b"SPHCKPT")
            .filter(|v| v[0] != MAGIC[7] && v[0].is_ascii_digit())
        {
            return Err(err(&format!(
                "an sph checkpoint of format {}, written by an earlier sph (this one reads \
                 format {}): it cannot be resumed by this version; rerun from the start",
                v[0] as char, MAGIC[7] as char
            )));
        }
        return Err(err("not an sph checkpoint of this version"));
    }
    Ok((file, size))
}

/// A checkpoint's header (after the magic): the writer's numerics version and the run's
/// fingerprint, what the host recorded, and where the kernel's part lies.
struct Header {
    numerics: u64,
    fingerprint: Vec<u8>,
    gauge_t: Vec<f64>,
    gauge_y: Vec<Vec<f64>>,
    snap_checked: f64,
    snapshots_written: Vec<f64>,
    /// The dam-break samples: time, front, height, sheet front.
    dam: Vec<[f64; 4]>,
    /// The probes' values per sample, and each sample's time and values.
    channels: u64,
    probe_rows: Vec<(f64, Vec<f64>)>,
    /// The kernel's part: its length and where it starts in the file.
    klen: u64,
    offset: u64,
    /// Whether the header's SHA-256 matches the one stored after it.
    intact: bool,
}

/// Reads the header, every count bounded by `body` (the file's length before its digest)
/// before anything is allocated for it; `None` for a truncated or malformed one. Nothing in
/// it may be compared with this run's scene before [`Header::intact`] says it is.
fn read_header(file: &mut File, body: u64) -> Option<Header> {
    let mut r = Reader {
        inner: BufReader::new(file),
        pos: 8,
        hash: Sha256::new(),
    };
    r.hash.update(MAGIC);
    let numerics = r.u64()?;
    let flen = r.u64()?;
    if flen > body {
        return None;
    }
    let fingerprint = r.take(flen as usize)?;
    let _step = r.u64()?;
    let gauges = r.u64()?;
    let samples = r.u64()?;
    if samples
        .checked_mul(gauges.saturating_add(1))
        .is_none_or(|n| n > body / 8)
    {
        return None;
    }
    let (gauges, samples) = (gauges as usize, samples as usize);
    let (mut gauge_t, mut gauge_y) = (
        Vec::with_capacity(samples),
        vec![Vec::with_capacity(samples); gauges],
    );
    for _ in 0..samples {
        gauge_t.push(f64::from_bits(r.u64()?));
        for g in gauge_y.iter_mut() {
            g.push(f64::from_bits(r.u64()?));
        }
    }
    let snap_checked = f64::from_bits(r.u64()?);
    let n_snap = r.u64()?;
    if n_snap > body / 8 {
        return None;
    }
    let mut snapshots_written = Vec::with_capacity(n_snap as usize);
    for _ in 0..n_snap {
        snapshots_written.push(f64::from_bits(r.u64()?));
    }
    let dam_samples = r.u64()? as usize;
    if dam_samples as u64 > body / 32 {
        return None;
    }
    let mut dam = Vec::with_capacity(dam_samples);
    for _ in 0..dam_samples {
        let mut v = [0.0; 4];
        for x in v.iter_mut() {
            *x = f64::from_bits(r.u64()?);
        }
        dam.push(v);
    }
    let probe_samples = r.u64()?;
    let channels = r.u64()?;
    if probe_samples
        .checked_mul(channels.saturating_add(1))
        .is_none_or(|n| n > body / 8)
    {
        return None;
    }
    let mut probe_rows = Vec::with_capacity(probe_samples as usize);
    for _ in 0..probe_samples {
        let t = f64::from_bits(r.u64()?);
        let mut row = Vec::with_capacity(channels as usize);
        for _ in 0..channels {
            row.push(f64::from_bits(r.u64()?));
        }
        probe_rows.push((t, row));
    }
    let klen = r.u64()?;
    let header_hash = r.hash.clone().finalize();
    let stored = r.take(32)?;
    Some(Header {
        numerics,
        fingerprint,
        gauge_t,
        gauge_y,
        snap_checked,
        snapshots_written,
        dam,
        channels,
        probe_rows,
        klen,
        offset: r.pos,
        intact: header_hash.as_slice() == stored,
    })
}

impl Header {
    /// Whether this run may resume from it: an intact header of this numerics version and
    /// this run's fingerprint, with the run's instruments and the kernel's length (`size`:
    /// the file's); else what is wrong.
    fn check<R: Real>(
        &self,
        fingerprint: &str,
        sim: &Simulation<'_, R>,
        rec: &Recorder,
        size: u64,
    ) -> Result<(), String> {
        if !self.intact {
            return Err(
                "damaged: the checksum of its header does not match (a changed, \
                        flipped or missing byte): the checkpoint cannot be resumed"
                    .into(),
            );
        }
        if self.numerics != u64::from(sph_kernel::NUMERICS) {
            return Err(format!(
                "written by an sph of numerics version {}, and this sph computes with numerics \
                 version {}: the resumed run could not equal an uninterrupted one; rerun from \
                 the start, or resume with the sph that wrote it",
                self.numerics,
                sph_kernel::NUMERICS
            ));
        }
        if self.fingerprint != fingerprint.as_bytes() {
            return Err(
                "written for another case or other settings (the physics must match to resume)"
                    .into(),
            );
        }
        if self.gauge_y.len() != rec.gauge_y.len()
            || (!self.dam.is_empty() && rec.dam.is_none())
            || self.channels != rec.probes.as_ref().map_or(0, |p| p.channels()) as u64
        {
            return Err(MALFORMED.into());
        }
        let body = size - 32;
        if self.klen != sim.checkpoint_len() as u64
            || self.offset.checked_add(self.klen) != Some(body)
        {
            return Err(format!(
                "{MALFORMED}: {size} bytes, expected {} from its header",
                self.offset
                    .saturating_add(sim.checkpoint_len() as u64)
                    .saturating_add(32)
            ));
        }
        Ok(())
    }

    /// Puts what the host recorded back into `rec`.
    fn apply(self, rec: &mut Recorder) {
        rec.gauge_t = self.gauge_t;
        rec.gauge_y = self.gauge_y;
        rec.snap_checked = self.snap_checked;
        rec.snapshots_written = self.snapshots_written;
        if let Some(p) = rec.dam.as_mut() {
            *p = crate::instruments::dambreak::DamBreakProbe::new(p.a, p.n2, p.g, p.dx)
                .in_tank(p.length);
            for [t, front, height, sheet] in self.dam {
                p.push_raw(t, front, height, sheet);
            }
        }
        if let Some(p) = rec.probes.as_mut() {
            *p = crate::instruments::probes::ProbeRecord {
                t: Vec::new(),
                p: vec![Vec::new(); p.p.len()],
                force: vec![Vec::new(); p.force.len()],
                walls: p.walls.clone(),
                spec: p.spec.clone(),
            };
            for (t, row) in self.probe_rows {
                p.push_row(t, &row);
            }
        }
    }
}
