//! The foxglove.SceneUpdate of one sample: the gel as a chain of cylinders coloured by strain,
//! the channel wall as a translucent tube with its ratchet ridges, the anchor points as arrows,
//! a text label, the stuck nodes as dark bands on the gel surface and the wall shear as arrows
//! along x below the wall (docs/foxglove.md). Frame "channel": x along the channel axis (x = 0 is the gel's initial back
//! end), z up; metres.

pub use super::messages::Time;
/// The colour scale and ridges, shared with the browser explorer (web/).
pub use crate::display::{RIDGE_HEIGHT_M, RIDGE_SPACING_M, SHEAR_ARROW_M_PER_PA, StrainScale};
use crate::trajectory::Sample;
use serde::Serialize;

/// Frame of every scene entity.
pub const FRAME_ID: &str = "channel";
/// At most this many cylinders draw the gel: consecutive elements are merged beyond it.
pub const MAX_GEL_CYLINDERS: usize = 50;
/// At most this many arrows draw the wall shear: beyond it, each arrow shows the mean of
/// `nodes_per_arrow` consecutive nodes.
pub const MAX_SHEAR_ARROWS: usize = 50;
/// Extra length of a stuck band along x \[m\]: a run of stuck nodes from x_a to x_b is drawn
/// from x_a - STUCK_MARK_M / 2 to x_b + STUCK_MARK_M / 2, so one stuck node is a 0.3 mm tick.
pub const STUCK_MARK_M: f64 = 0.3e-3;
/// Thickness of a stuck band \[m\]; its inner face touches the channel radius R.
pub const STUCK_BAND_THICKNESS_M: f64 = 0.3e-3;
/// The wall-shear arrows' tails lie this far below the wall (z = -(R + h) - this) \[m\].
pub const SHEAR_ARROW_OFFSET_M: f64 = 1e-3;
/// Entity ids in the order of every scene.
pub const ENTITY_IDS: [&str; 6] = [
    "gel",
    "channel",
    "anchor_points",
    "label",
    "stuck",
    "wall_shear",
];

/// Quaternion turning +z (the cylinder axis) into +x (the channel axis), and +x (an arrow's
/// direction) into -z.
const Z_TO_X: [f64; 4] = [
    0.0,
    std::f64::consts::FRAC_1_SQRT_2,
    0.0,
    std::f64::consts::FRAC_1_SQRT_2,
];

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

fn colour(c: [f64; 4]) -> Color {
    Color {
        r: c[0],
        g: c[1],
        b: c[2],
        a: c[3],
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

fn pose(x: f64, y: f64, z: f64, q: [f64; 4]) -> Pose {
    Pose {
        position: Vector3 { x, y, z },
        orientation: Quaternion {
            x: q[0],
            y: q[1],
            z: q[2],
            w: q[3],
        },
    }
}

const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];
/// Half turn about z: an arrow along -x.
const X_TO_MINUS_X: [f64; 4] = [0.0, 0.0, 1.0, 0.0];

#[derive(Debug, Clone, Serialize)]
pub struct KeyValuePair {
    pub key: String,
    pub value: String,
}

fn kv(key: &str, value: impl std::fmt::Display) -> KeyValuePair {
    KeyValuePair {
        key: key.into(),
        value: value.to_string(),
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct ArrowPrimitive {
    pub pose: Pose,
    pub shaft_length: f64,
    pub shaft_diameter: f64,
    pub head_length: f64,
    pub head_diameter: f64,
    pub color: Color,
}

/// foxglove.CubePrimitive and SpherePrimitive.
#[derive(Debug, Clone, Serialize)]
pub struct BoxPrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub color: Color,
}

#[derive(Debug, Clone, Serialize)]
pub struct CylinderPrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub bottom_scale: f64,
    pub top_scale: f64,
    pub color: Color,
}

#[derive(Debug, Clone, Serialize)]
pub struct LinePrimitive {
    /// 0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST.
    #[serde(rename = "type")]
    pub kind: u8,
    pub pose: Pose,
    pub thickness: f64,
    pub scale_invariant: bool,
    pub points: Vec<Vector3>,
    pub color: Color,
    pub colors: Vec<Color>,
    pub indices: Vec<u32>,
}

#[derive(Debug, Clone, Serialize)]
pub struct TextPrimitive {
    pub pose: Pose,
    pub billboard: bool,
    pub font_size: f64,
    pub scale_invariant: bool,
    pub color: Color,
    pub text: String,
}

/// foxglove.SceneEntity; the primitive kinds gelcrawl never draws are always empty.
#[derive(Debug, Clone, Serialize)]
pub struct SceneEntity {
    pub timestamp: Time,
    pub frame_id: &'static str,
    pub id: &'static str,
    pub lifetime: Time,
    pub frame_locked: bool,
    pub metadata: Vec<KeyValuePair>,
    pub arrows: Vec<ArrowPrimitive>,
    pub cubes: Vec<BoxPrimitive>,
    pub spheres: Vec<BoxPrimitive>,
    pub cylinders: Vec<CylinderPrimitive>,
    pub lines: Vec<LinePrimitive>,
    pub triangles: [(); 0],
    pub texts: Vec<TextPrimitive>,
    pub models: [(); 0],
}

impl SceneEntity {
    fn new(ns: u64, id: &'static str) -> SceneEntity {
        SceneEntity {
            timestamp: Time::from_ns(ns),
            frame_id: FRAME_ID,
            id,
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: [],
            texts: Vec::new(),
            models: [],
        }
    }
}

/// foxglove.SceneUpdate (never with deletions: every sample replaces the same six entities,
/// [`ENTITY_IDS`]).
#[derive(Debug, Clone, Serialize)]
pub struct SceneUpdate {
    pub deletions: [(); 0],
    pub entities: Vec<SceneEntity>,
}

fn cylinder(x_mid: f64, radius: f64, length: f64, c: [f64; 4]) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: pose(x_mid, 0.0, 0.0, Z_TO_X),
        size: Vector3 {
            x: 2.0 * radius,
            y: 2.0 * radius,
            z: length,
        },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: colour(c),
    }
}

/// Builds the scene of one sample.
pub fn scene_update(e: &Sample, ns: u64, scale: &StrainScale, label: &str) -> SceneUpdate {
    let s = &e.snapshot;
    let c = e.coefficients;
    let n = s.n();
    let r_channel = e.crawler.geom().channel_radius;

    // the gel: groups of `per` elements
    let per = n.div_ceil(MAX_GEL_CYLINDERS).max(1);
    let mut gel = SceneEntity::new(ns, "gel");
    let mut x = s.x0;
    let mut e0 = 0;
    while e0 < n {
        let e1 = (e0 + per).min(n);
        let len: f64 = s.lambda[e0..e1].iter().sum::<f64>() * s.dx;
        let radius = (e0..e1)
            .map(|k| (c.area[k] / std::f64::consts::PI).sqrt())
            .sum::<f64>()
            / (e1 - e0) as f64;
        let strain = s.lambda[e0..e1].iter().map(|l| l - 1.0).sum::<f64>() / (e1 - e0) as f64;
        gel.cylinders
            .push(cylinder(x + 0.5 * len, radius, len, scale.colour(strain)));
        x += len;
        e0 = e1;
    }
    gel.metadata = vec![
        kv(
            "colour_scale",
            "strain: blue at strain_lo, white at 0, red at strain_hi",
        ),
        kv("strain_lo", scale.lo),
        kv("strain_hi", scale.hi),
        kv("elements_per_cylinder", per),
    ];

    // the channel around the gel: tube at R + h, ridges at multiples of w
    let w = RIDGE_SPACING_M;
    let h = RIDGE_HEIGHT_M;
    let k0 = ((s.back() - 2.0 * w) / w).floor() as i64;
    let k1 = ((s.front() + 2.0 * w) / w).ceil() as i64;
    let (xa, xb) = (k0 as f64 * w, k1 as f64 * w);
    let mut channel = SceneEntity::new(ns, "channel");
    channel.cylinders.push(cylinder(
        0.5 * (xa + xb),
        r_channel + h,
        xb - xa,
        [0.6, 0.65, 0.7, 0.15],
    ));
    const RING_POINTS: usize = 24;
    let ring: Vec<Vector3> = (0..RING_POINTS)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / RING_POINTS as f64;
            Vector3 {
                x: 0.0,
                y: r_channel * a.cos(),
                z: r_channel * a.sin(),
            }
        })
        .collect();
    for k in k0..=k1 {
        let xr = k as f64 * w;
        for z in [r_channel + 0.5 * h, -(r_channel + 0.5 * h)] {
            channel.cubes.push(BoxPrimitive {
                pose: pose(xr, 0.0, z, IDENTITY),
                size: Vector3 {
                    x: 0.15 * w,
                    y: 0.3 * r_channel,
                    z: h,
                },
                color: colour([0.35, 0.38, 0.42, 0.8]),
            });
        }
        channel.lines.push(LinePrimitive {
            kind: 1,
            pose: pose(xr, 0.0, 0.0, IDENTITY),
            thickness: 2.0,
            scale_invariant: true,
            points: ring.clone(),
            color: colour([0.35, 0.38, 0.42, 0.6]),
            colors: Vec::new(),
            indices: Vec::new(),
        });
    }
    channel.metadata = vec![
        kv("channel_radius_m", r_channel),
        kv("ridge_spacing_m", w),
        kv("ridge_height_m", h),
    ];

    // anchor points: arrows pointing down onto the channel, a sphere at the tip
    let top = r_channel + h;
    let mut anchors = SceneEntity::new(ns, "anchor_points");
    for ap in e.anchor_points {
        let col = colour(if ap.extending {
            [0.1, 0.7, 0.2, 1.0]
        } else {
            [0.95, 0.55, 0.1, 1.0]
        });
        anchors.arrows.push(ArrowPrimitive {
            pose: pose(ap.position_m, 0.0, top + 3e-3, Z_TO_X),
            shaft_length: 2e-3,
            shaft_diameter: 0.3e-3,
            head_length: 1e-3,
            head_diameter: 0.8e-3,
            color: col,
        });
        anchors.spheres.push(BoxPrimitive {
            pose: pose(ap.position_m, 0.0, top, IDENTITY),
            size: Vector3 {
                x: 0.6e-3,
                y: 0.6e-3,
                z: 0.6e-3,
            },
            color: col,
        });
    }

    let mut text = SceneEntity::new(ns, "label");
    text.texts.push(TextPrimitive {
        pose: pose(s.centre(), 0.0, top + 5e-3, IDENTITY),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: colour([0.95, 0.8, 0.25, 1.0]),
        text: label.to_string(),
    });

    let stuck = stuck_entity(e, ns);
    let shear = shear_entity(e, ns);
    SceneUpdate {
        deletions: [],
        entities: vec![gel, channel, anchors, text, stuck, shear],
    }
}

/// The stuck nodes ([`crate::observe::Snapshot::stuck`], the test of the locking verdict and of
/// the recorded `stuck` field): one dark band on the top and one on the bottom of the gel
/// surface (z = +-(R + STUCK_BAND_THICKNESS_M / 2)) per run of consecutive stuck nodes; the
/// runs as inclusive node ranges (0 = back end) in the metadata key `stuck_nodes`.
fn stuck_entity(e: &Sample, ns: u64) -> SceneEntity {
    use std::fmt::Write;
    let s = &e.snapshot;
    let n = s.n();
    let r = e.crawler.geom().channel_radius;
    let mut ent = SceneEntity::new(ns, "stuck");
    let mut ranges = String::new();
    let mut count = 0usize;
    let band = |ent: &mut SceneEntity, xa: f64, xb: f64| {
        for z in [
            r + 0.5 * STUCK_BAND_THICKNESS_M,
            -(r + 0.5 * STUCK_BAND_THICKNESS_M),
        ] {
            ent.cubes.push(BoxPrimitive {
                pose: pose(0.5 * (xa + xb), 0.0, z, IDENTITY),
                size: Vector3 {
                    x: xb - xa + STUCK_MARK_M,
                    y: 0.8 * r,
                    z: STUCK_BAND_THICKNESS_M,
                },
                color: colour([0.05, 0.05, 0.08, 0.95]),
            });
        }
    };
    let mut x = s.x0;
    let mut x_prev = x;
    let mut start: Option<(usize, f64)> = None;
    for i in 0..=n {
        if i > 0 {
            x += s.lambda[i - 1] * s.dx;
        }
        let stuck = s.stuck(i);
        count += usize::from(stuck);
        if stuck && start.is_none() {
            start = Some((i, x));
        }
        if let Some((i0, x0)) = start
            && (!stuck || i == n)
        {
            let (i1, x1) = if stuck { (i, x) } else { (i - 1, x_prev) };
            band(&mut ent, x0, x1);
            if !ranges.is_empty() {
                ranges.push(',');
            }
            let _ = write!(ranges, "{i0}-{i1}");
            start = None;
        }
        x_prev = x;
    }
    ent.metadata = vec![
        kv("stuck_nodes", ranges),
        kv("stuck_count", count),
        kv(
            "meaning",
            "dark bands: nodes at rest on the wall (the profile's stuck = 1)",
        ),
    ];
    ent
}

/// The wall shear ([`crate::model::Crawler::wall_shear`], the recorded `wall_shear_pa`, the
/// wall's stress on the gel along +x): one arrow per `nodes_per_arrow` consecutive nodes (the
/// last group may be shorter), its tail at their mean position below the wall, pointing +x
/// where the wall pushes the gel forward, of total length |mean shear| x SHEAR_ARROW_M_PER_PA.
fn shear_entity(e: &Sample, ns: u64) -> SceneEntity {
    let s = &e.snapshot;
    let c = e.coefficients;
    let n = s.n();
    let z = -(e.crawler.geom().channel_radius + RIDGE_HEIGHT_M + SHEAR_ARROW_OFFSET_M);
    let per = (n + 1).div_ceil(MAX_SHEAR_ARROWS).max(1);
    let mut ent = SceneEntity::new(ns, "wall_shear");
    let mut x = s.x0;
    let mut i = 0;
    while i <= n {
        let i1 = (i + per).min(n + 1);
        let (mut sx, mut st) = (0.0, 0.0);
        for j in i..i1 {
            if j > 0 {
                x += s.lambda[j - 1] * s.dx;
            }
            sx += x;
            st += e.crawler.wall_shear(c, s.v, j);
        }
        let k = (i1 - i) as f64;
        let tau = st / k;
        let len = tau.abs() * SHEAR_ARROW_M_PER_PA;
        let head = (0.35 * len).min(0.5e-3);
        ent.arrows.push(ArrowPrimitive {
            pose: pose(
                sx / k,
                0.0,
                z,
                if tau < 0.0 { X_TO_MINUS_X } else { IDENTITY },
            ),
            shaft_length: len - head,
            shaft_diameter: 0.25e-3,
            head_length: head,
            head_diameter: 0.6e-3,
            color: colour(if tau < 0.0 {
                [0.85, 0.3, 0.75, 1.0]
            } else {
                [0.2, 0.8, 0.9, 1.0]
            }),
        });
        i = i1;
    }
    ent.metadata = vec![
        kv("nodes_per_arrow", per),
        kv("arrow_m_per_pa", SHEAR_ARROW_M_PER_PA),
        kv(
            "meaning",
            "wall shear on the gel: +x (cyan) = the wall pushes the gel forward, -x (magenta) = backward; 1 mm per 100 kPa",
        ),
    ];
    ent
}
