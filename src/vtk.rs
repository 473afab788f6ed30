//! ParaView output (`gelcrawl run --vtk DIR`, docs/paraview.md): a `.pvd` time series of
//! `.vtu` files, one per sample (every `output.sample_interval`), written as one directory
//! through [`crate::atomic::OutputDir`].
//!
//! - `gel_NNNNNN.vtu`: the gel as a 3-D tube of quads, its true discretised shape. Element e is
//!   a cylinder from node x_e to node x_(e+1) (true positions along the channel) of radius
//!   [`crate::geometry::Confined::radius`] of its polymer fraction (the channel radius R in
//!   contact, R_d phi^(-1/3) off the wall; docs/model.md §1), so each element has its own two
//!   rings of [`SEGMENTS`] points. Cell data (per element): strain, phi, axial stress, normal
//!   pressure, radius, contact; point data (per node): velocity, stuck, wall shear, reference X.
//!   The fields are those of [`crate::trajectory::Sample`], as in the recording's profile
//!   message; each sample is written as it comes and only the sample times are kept.
//! - `wall.vtu`: the channel wall over the stretch the gel travelled (two ridge spacings
//!   beyond either end), a surface of revolution: with a ratchet design (s/w) the paper's
//!   ridges of spacing w and height h ([`crate::display::RIDGE_SPACING_M`],
//!   [`crate::display::RIDGE_HEIGHT_M`]), valleys at R + h, tips at R moved forward by s (paper
//!   §2.1); without one, a smooth wall at R.
//! - `run.pvd`: the collection; every time step lists the gel (part 0) and the wall (part 1),
//!   so ParaView shows them as two blocks; the time values are the simulated time in seconds.
//!
//! The files are VTK XML with the arrays appended in binary, each one zlib block
//! (little-endian Float64, Int64 offsets and connectivity, UInt8 types and flags; lossless), so
//! every value is the f64 the run computed. Frame: x along the channel axis (x = 0 is the gel's initial back end), metres.

use crate::atomic::{FileError, OutputDir};
use crate::simulate::{StepEvent, StepObserver};
use crate::trajectory::{Sample, SampleSink, Trajectory};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Points around each ring of the tube and of the wall.
pub const SEGMENTS: usize = 16;
/// The collection file of a series.
pub const PVD_NAME: &str = "run.pvd";
/// The wall block.
pub const WALL_NAME: &str = "wall.vtu";
/// The first line after the XML declaration of every file written here.
const MARK: &str = "<!-- written by gelcrawl";

/// The gel file of sample k.
pub fn gel_file_name(k: usize) -> String {
    format!("gel_{k:06}.vtu")
}

/// Whether `name` is a file this module writes (an existing series may be replaced).
pub fn is_series_file(name: &str) -> bool {
    name == PVD_NAME
        || name == WALL_NAME
        || name
            .strip_prefix("gel_")
            .and_then(|r| r.strip_suffix(".vtu"))
            .is_some_and(|d| d.len() >= 6 && d.bytes().all(|b| b.is_ascii_digit()))
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct VtkStats {
    pub dir: PathBuf,
    /// Samples (gel files).
    pub samples: usize,
    pub bytes: u64,
}

/// A VTK XML UnstructuredGrid piece with appended raw arrays.
struct Vtu {
    xml: String,
    data: Vec<u8>,
    raw: Vec<u8>,
    zbuf: Vec<u8>,
}

/// zlib level of the arrays: 1 (fastest) compresses the series of the default run from 223 MB
/// raw to 22 MB (the cell data repeats around each ring), at a small cost in time.
const COMPRESSION: u32 = 1;

impl Vtu {
    fn new(points: usize, cells: usize, comment: &str) -> Vtu {
        let mut xml = String::new();
        xml.push_str("<?xml version=\"1.0\"?>\n");
        let _ = writeln!(xml, "{MARK} {}: {comment} -->", env!("CARGO_PKG_VERSION"));
        xml.push_str(
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n",
        );
        let _ = writeln!(
            xml,
            "<Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">"
        );
        Vtu {
            xml,
            data: Vec::new(),
            raw: Vec::new(),
            zbuf: Vec::new(),
        }
    }

    /// Appends one array as a single zlib block: the header (blocks = 1, block size, last
    /// block size, compressed size; UInt64) and the compressed bytes.
    fn array(&mut self, ty: &str, name: &str, components: usize, bytes: impl Iterator<Item = u8>) {
        use flate2::{Compression, write::ZlibEncoder};
        use std::io::Write as _;
        let offset = self.data.len();
        self.raw.clear();
        self.raw.extend(bytes);
        let mut z = ZlibEncoder::new(
            std::mem::take(&mut self.zbuf),
            Compression::new(COMPRESSION),
        );
        // writing to a Vec cannot fail
        let _ = z.write_all(&self.raw);
        let compressed = z.finish().unwrap_or_default();
        let len = self.raw.len() as u64;
        for h in [1, len, len, compressed.len() as u64] {
            self.data.extend_from_slice(&h.to_le_bytes());
        }
        self.data.extend_from_slice(&compressed);
        self.zbuf = compressed;
        self.zbuf.clear();
        let _ = writeln!(
            self.xml,
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{components}\" \
             format=\"appended\" offset=\"{offset}\"/>"
        );
    }

    fn f64s(&mut self, name: &str, components: usize, v: impl Iterator<Item = f64>) {
        self.array("Float64", name, components, v.flat_map(f64::to_le_bytes));
    }

    fn u8s(&mut self, name: &str, v: impl Iterator<Item = u8>) {
        self.array("UInt8", name, 1, v);
    }

    fn i64s(&mut self, name: &str, v: impl Iterator<Item = i64>) {
        self.array("Int64", name, 1, v.flat_map(i64::to_le_bytes));
    }

    fn open(&mut self, tag: &str) {
        let _ = writeln!(self.xml, "<{tag}>");
    }

    fn close(&mut self, tag: &str) {
        let _ = writeln!(self.xml, "</{tag}>");
    }

    /// Quads of a surface of revolution whose points are `rings` rings of SEGMENTS points, ring
    /// pairs (2j, 2j+1) when `paired`, else consecutive rings.
    fn quads(&mut self, rings: usize, paired: bool) {
        let bands: Vec<usize> = if paired {
            (0..rings / 2).map(|j| 2 * j).collect()
        } else {
            (0..rings.saturating_sub(1)).collect()
        };
        let m = SEGMENTS;
        self.open("Cells");
        let conn = bands.iter().flat_map(|&b| {
            (0..m).flat_map(move |j| {
                let (a0, a1) = (b * m + j, b * m + (j + 1) % m);
                let (b0, b1) = (a0 + m, a1 + m);
                [a0, a1, b1, b0].map(|p| p as i64)
            })
        });
        self.i64s("connectivity", conn.collect::<Vec<_>>().into_iter());
        let cells = bands.len() * m;
        self.i64s("offsets", (1..=cells).map(|c| 4 * c as i64));
        // VTK_QUAD
        self.u8s("types", std::iter::repeat_n(9u8, cells));
        self.close("Cells");
    }

    fn finish(mut self) -> Vec<u8> {
        self.xml
            .push_str("</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_");
        let mut out = self.xml.into_bytes();
        out.extend_from_slice(&self.data);
        out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
        out
    }
}

/// Points of ring `(x, r)`: angle 2 pi j / SEGMENTS, y = r cos, z = r sin.
fn ring(x: f64, r: f64) -> impl Iterator<Item = f64> {
    (0..SEGMENTS).flat_map(move |j| {
        let a = 2.0 * std::f64::consts::PI * j as f64 / SEGMENTS as f64;
        [x, r * a.cos(), r * a.sin()]
    })
}

/// The gel file of one sample, `p` (a trajectory holding only that sample, its profiles kept).
fn gel_vtu(e: &Sample, p: &Trajectory) -> Vec<u8> {
    let n = p.elements;
    let g = e.crawler.geom();
    let radius: Vec<f64> = p.phi.iter().map(|&phi| g.radius(phi)).collect();
    let m = SEGMENTS;
    let mut v = Vtu::new(2 * n * m, n * m, &format!("gel at t = {} s", e.snapshot.t));
    v.open("Points");
    let pts = (0..n).flat_map(|k| ring(p.x_m[k], radius[k]).chain(ring(p.x_m[k + 1], radius[k])));
    v.f64s("Points", 3, pts.collect::<Vec<_>>().into_iter());
    v.close("Points");
    v.quads(2 * n, true);
    // point data: the node's value on both rings that sit at node i
    let node = |a: &[f64]| -> Vec<f64> {
        (0..n)
            .flat_map(|k| std::iter::repeat_n(a[k], m).chain(std::iter::repeat_n(a[k + 1], m)))
            .collect()
    };
    v.open("PointData Scalars=\"velocity_m_s\"");
    v.f64s("velocity_m_s", 1, node(&p.velocity_m_s).into_iter());
    v.f64s("wall_shear_pa", 1, node(&p.wall_shear_pa).into_iter());
    v.f64s("X_m", 1, node(&p.reference_x_m).into_iter());
    let stuck: Vec<f64> = p.stuck.iter().map(|&s| f64::from(u8::from(s))).collect();
    v.u8s("stuck", node(&stuck).into_iter().map(|s| s as u8));
    v.close("PointData");
    // cell data: the element's value on its SEGMENTS quads
    let cell =
        |a: &[f64]| -> Vec<f64> { a.iter().flat_map(|&x| std::iter::repeat_n(x, m)).collect() };
    v.open("CellData Scalars=\"strain\"");
    v.f64s("strain", 1, cell(&p.strain).into_iter());
    v.f64s("phi", 1, cell(&p.phi).into_iter());
    v.f64s("axial_stress_pa", 1, cell(&p.axial_stress_pa).into_iter());
    v.f64s(
        "normal_pressure_pa",
        1,
        cell(&p.normal_pressure_pa).into_iter(),
    );
    v.f64s("radius_m", 1, cell(&radius).into_iter());
    v.u8s(
        "in_contact",
        p.phi
            .iter()
            .flat_map(|&phi| std::iter::repeat_n(u8::from(g.in_contact(phi)), m)),
    );
    v.f64s("element_X_m", 1, cell(&p.element_x_m).into_iter());
    v.close("CellData");
    v.finish()
}

/// The wall's profile r(x) over [xa, xb]: ridges of spacing w with tips at R moved forward by
/// s = (s/w) w from the middle of each period, valleys at R + h; a smooth wall at R without a
/// ratchet design.
pub fn wall_profile(
    channel_radius: f64,
    s_over_w: Option<f64>,
    xa: f64,
    xb: f64,
) -> Vec<(f64, f64)> {
    use crate::display::{RIDGE_HEIGHT_M as H, RIDGE_SPACING_M as W};
    let r = channel_radius;
    match s_over_w {
        None => vec![(xa, r), (xb, r)],
        Some(sw) => {
            let k0 = (xa / W).floor() as i64;
            let k1 = (xb / W).ceil() as i64;
            let tip = (0.5 + sw.clamp(-0.5, 0.5)) * W;
            let mut out = Vec::new();
            for k in k0..k1 {
                let x = k as f64 * W;
                out.push((x, r + H));
                out.push((x + tip, r));
            }
            out.push((k1 as f64 * W, r + H));
            out
        }
    }
}

fn wall_vtu(profile: &[(f64, f64)], comment: &str) -> Vec<u8> {
    let m = SEGMENTS;
    let rings = profile.len();
    let mut v = Vtu::new(rings * m, rings.saturating_sub(1) * m, comment);
    v.open("Points");
    let pts: Vec<f64> = profile.iter().flat_map(|&(x, r)| ring(x, r)).collect();
    v.f64s("Points", 3, pts.into_iter());
    v.close("Points");
    v.quads(rings, false);
    v.open("PointData Scalars=\"radius_m\"");
    v.f64s(
        "radius_m",
        1,
        profile.iter().flat_map(|&(_, r)| std::iter::repeat_n(r, m)),
    );
    v.close("PointData");
    v.finish()
}

/// A [`StepObserver`] that writes one gel file per sample into a staged directory, forwarding
/// every step (and sample) to `inner`; [`VtkSeries::finish`] adds the wall and the collection
/// and puts the directory in place.
pub struct VtkSeries<'a> {
    out: OutputDir,
    dir: PathBuf,
    inner: &'a mut dyn StepObserver,
    interval: f64,
    /// The current sample's fields (one sample, its buffers reused).
    profile: Trajectory,
    times: Vec<f64>,
    x_range: (f64, f64),
    channel_radius: f64,
    s_over_w: Option<f64>,
    scenario: String,
    bytes: u64,
}

impl<'a> VtkSeries<'a> {
    /// Prepares the directory `dir` (see [`OutputDir::create`]: a new or empty directory, or a
    /// previous series) for a run of `s` sampled every `s.output.sample_interval`.
    pub fn new(
        s: &crate::scenario::Scenario,
        dir: &Path,
        inner: &'a mut dyn StepObserver,
    ) -> crate::Result<VtkSeries<'a>> {
        Ok(Self::create(s, dir, inner)?)
    }

    /// [`VtkSeries::new`] with the kind of failure (refused, or an I/O error).
    pub fn create(
        s: &crate::scenario::Scenario,
        dir: &Path,
        inner: &'a mut dyn StepObserver,
    ) -> Result<VtkSeries<'a>, FileError> {
        let interval = s.output.sample_interval;
        if !(interval.is_finite() && interval > 0.0) {
            return Err(FileError::refused(format!(
                "output.sample_interval must be positive for --vtk, got {interval}"
            )));
        }
        let out = OutputDir::create(dir, &is_series_file)?;
        Ok(VtkSeries {
            out,
            dir: dir.to_path_buf(),
            inner,
            interval,
            profile: Trajectory::new(true),
            times: Vec::new(),
            x_range: (f64::INFINITY, f64::NEG_INFINITY),
            channel_radius: s.geometry.confinement_and_radius().1,
            s_over_w: s.friction.law.s_over_w(),
            scenario: s.name.clone(),
            bytes: 0,
        })
    }

    /// Writes the wall and the collection and puts the directory in place.
    pub fn finish(self) -> crate::Result<VtkStats> {
        Ok(self.complete()?)
    }

    /// [`VtkSeries::finish`] with the kind of failure (refused, or an I/O error).
    pub fn complete(self) -> Result<VtkStats, FileError> {
        use crate::display::RIDGE_SPACING_M as W;
        let (lo, hi) = self.x_range;
        let (xa, xb) = if lo.is_finite() && hi.is_finite() {
            (lo - 2.0 * W, hi + 2.0 * W)
        } else {
            (-2.0 * W, 2.0 * W)
        };
        let profile = wall_profile(self.channel_radius, self.s_over_w, xa, xb);
        let wall = wall_vtu(
            &profile,
            &format!("channel wall of {}", xml_escape(&self.scenario)),
        );
        self.out.write(WALL_NAME, &wall)?;
        let mut pvd = String::new();
        pvd.push_str("<?xml version=\"1.0\"?>\n");
        let _ = writeln!(
            pvd,
            "{MARK} {}: ParaView series of the scenario {}; time in seconds -->",
            env!("CARGO_PKG_VERSION"),
            xml_escape(&self.scenario)
        );
        pvd.push_str(
            "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">\n<Collection>\n",
        );
        for (k, t) in self.times.iter().enumerate() {
            let _ = writeln!(
                pvd,
                "<DataSet timestep=\"{t:?}\" part=\"0\" name=\"gel\" file=\"{}\"/>",
                gel_file_name(k)
            );
            let _ = writeln!(
                pvd,
                "<DataSet timestep=\"{t:?}\" part=\"1\" name=\"wall\" file=\"{WALL_NAME}\"/>"
            );
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        self.out.write(PVD_NAME, pvd.as_bytes())?;
        let bytes = self.bytes + wall.len() as u64 + pvd.len() as u64;
        let samples = self.times.len();
        self.out.commit()?;
        Ok(VtkStats {
            dir: self.dir,
            samples,
            bytes,
        })
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace("--", "- -")
}

impl StepObserver for VtkSeries<'_> {
    fn step(&mut self, e: &StepEvent) -> crate::Result<()> {
        self.inner.step(e)
    }

    fn sample_interval(&self) -> Option<f64> {
        Some(self.interval)
    }

    fn sample(&mut self, e: &Sample) -> crate::Result<()> {
        self.inner.sample(e)?;
        self.profile.clear();
        self.profile.push(e)?;
        let s = &e.snapshot;
        self.x_range = (self.x_range.0.min(s.back()), self.x_range.1.max(s.front()));
        let bytes = gel_vtu(e, &self.profile);
        self.out.write(&gel_file_name(self.times.len()), &bytes)?;
        self.bytes += bytes.len() as u64;
        self.times.push(s.t);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_names_and_ridges() {
        assert!(is_series_file("run.pvd") && is_series_file("gel_000012.vtu"));
        assert!(!is_series_file("gel_12.vtu") && !is_series_file("notes.txt"));
        // s/w = 0.5: each tip one full spacing after its valley (a sawtooth); tips at R
        let p = wall_profile(3e-3, Some(0.5), 0.0, 6e-3);
        assert_eq!(p.len(), 5);
        assert!((p[1].0 - 3e-3).abs() < 1e-15 && p[1].1 == 3e-3);
        assert!((p[0].1 - 3.8e-3).abs() < 1e-15);
        assert_eq!(wall_profile(3e-3, None, 0.0, 1.0).len(), 2);
    }
}
