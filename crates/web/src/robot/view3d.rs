//! The 3-D view of a URDF arm (pure, tested natively): an orbiting orthographic camera
//! ([`Camera`]), the scene at one sample ([`Scene`]: the bodies as capsules between joint
//! origins, the tool frame's axes, the desired and modified targets, the path, the table or wall
//! plane, the force as an arrow) and its projection onto a canvas, the far side first.

use impedance_core::arm::{ArmParams, ArmRun};
use impedance_core::multibody::{Data, Model};

/// A point, m (world frame, z up for the shipped arms).
pub type P3 = [f64; 3];

/// The camera: it orbits the scene's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The angle about the world's z axis, rad (0: looking from +x).
    pub yaw: f64,
    /// The elevation, rad (0: level, pi/2: from above).
    pub pitch: f64,
    /// The zoom, 1: the scene fills the view.
    pub zoom: f64,
}

/// The named views of the buttons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// From +x, level.
    Front,
    /// From +y, level.
    Side,
    /// From above.
    Top,
}

impl Default for Camera {
    fn default() -> Camera {
        Camera {
            yaw: 0.6,
            pitch: 0.35,
            zoom: 1.0,
        }
    }
}

/// The steepest elevation, rad (just short of the pole, where yaw would be lost).
const PITCH_MAX: f64 = 1.55;

impl Camera {
    /// The camera of a named view (the zoom kept).
    pub fn preset(self, p: Preset) -> Camera {
        let (yaw, pitch) = match p {
            Preset::Front => (0.0, 0.0),
            Preset::Side => (core::f64::consts::FRAC_PI_2, 0.0),
            Preset::Top => (0.0, PITCH_MAX),
        };
        Camera { yaw, pitch, ..self }
    }

    /// The camera turned by a drag of `(dx, dy)` CSS pixels (0.01 rad per pixel).
    pub fn orbit(self, dx: f64, dy: f64) -> Camera {
        Camera {
            yaw: self.yaw - dx * 0.01,
            pitch: (self.pitch + dy * 0.01).clamp(-PITCH_MAX, PITCH_MAX),
            ..self
        }
    }

    /// The camera zoomed by `factor` (kept within 0.2 to 8).
    pub fn zoomed(self, factor: f64) -> Camera {
        Camera {
            zoom: (self.zoom * factor).clamp(0.2, 8.0),
            ..self
        }
    }

    /// The view's axes in the world: right, up, and toward the camera.
    pub fn axes(self) -> [P3; 3] {
        let (sy, cy) = (libm::sin(self.yaw), libm::cos(self.yaw));
        let (sp, cp) = (libm::sin(self.pitch), libm::cos(self.pitch));
        let d = [cp * cy, cp * sy, sp];
        let r = [-sy, cy, 0.0];
        let u = cross(d, r);
        [r, u, d]
    }
}

fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn add(a: P3, b: P3, k: f64) -> P3 {
    [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]
}

/// The projection of a scene onto a view `width` x `height` CSS px.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    axes: [P3; 3],
    centre: P3,
    /// Pixels per metre.
    pub scale: f64,
    /// The view's centre, CSS px.
    pub origin: (f64, f64),
}

impl Projection {
    /// The projection of `camera` fitting a ball of `radius` m around `centre` in the view.
    pub fn new(camera: Camera, centre: P3, radius: f64, width: f64, height: f64) -> Projection {
        let fit = width.min(height).max(1.0) / (2.0 * radius.max(1e-3));
        Projection {
            axes: camera.axes(),
            centre,
            scale: fit * camera.zoom,
            origin: (width / 2.0, height / 2.0),
        }
    }

    /// A point's place in CSS px from the top left, and its depth (m, larger is nearer).
    pub fn project(&self, p: P3) -> (f64, f64, f64) {
        let q = add(p, self.centre, -1.0);
        (
            self.origin.0 + self.scale * dot(q, self.axes[0]),
            self.origin.1 - self.scale * dot(q, self.axes[1]),
            dot(q, self.axes[2]),
        )
    }

    /// The direction toward the camera.
    pub fn toward_camera(&self) -> P3 {
        self.axes[2]
    }

    /// The view's right, in the world.
    pub fn right(&self) -> P3 {
        self.axes[0]
    }

    /// The point that projects to `px` (CSS px) in the plane through `through` that faces the
    /// camera: where a hand that grabbed `through` holds the spring when the pointer is at `px`.
    pub fn unproject(&self, px: (f64, f64), through: P3) -> P3 {
        let (x0, y0, _) = self.project(through);
        let s = self.scale.max(1e-9);
        let a = add(through, self.axes[0], (px.0 - x0) / s);
        add(a, self.axes[1], -(px.1 - y0) / s)
    }
}

/// A body: a capsule between two joint origins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// Its ends, m.
    pub a: P3,
    /// Its other end, m.
    pub b: P3,
    /// Its radius, m.
    pub radius: f64,
}

/// The scene at one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The bodies, root first.
    pub bodies: Vec<Capsule>,
    /// The joint origins, root first (the tool's last).
    pub joints: Vec<P3>,
    /// The tool's origin and its axes (unit vectors, world frame).
    pub tool: (P3, [P3; 3]),
    /// The desired position Xd and the modified target X~d of (15), m.
    pub desired: P3,
    /// X~d.
    pub target: P3,
    /// The tool's path over the run.
    pub path: Vec<P3>,
    /// The desired path.
    pub desired_path: Vec<P3>,
    /// The table or wall: four corners, when on.
    pub plane: Option<[P3; 4]>,
    /// The contact force on the tool, N.
    pub force: P3,
    /// The centre and radius that every camera keeps in view.
    pub centre: P3,
    /// The radius, m.
    pub radius: f64,
    /// The bodies' radius, m.
    pub body_radius: f64,
}

/// The points every sample's tool passes through, from run columns `p1..p3`.
fn track(run: &ArmRun, p: &str, from: usize, every: usize) -> Vec<P3> {
    let c: Vec<Option<usize>> = (1..=3).map(|i| run.col(&format!("{p}{i}"))).collect();
    let (Some(a), Some(b), Some(d)) = (c[0], c[1], c[2]) else {
        return Vec::new();
    };
    (from..run.len())
        .step_by(every.max(1))
        .map(|i| {
            let r = run.row(i);
            [r[a], r[b], r[d]]
        })
        .collect()
}

fn triple(run: &ArmRun, row: &[f64], p: &str) -> P3 {
    let g = |i: usize| run.col(&format!("{p}{i}")).map_or(0.0, |c| row[c]);
    [g(1), g(2), g(3)]
}

/// The plane's patch: a square of side `side` m centred on the foot of `near` on it.
pub fn plane_patch(params: &ArmParams, near: P3, side: f64) -> Option<[P3; 4]> {
    let w = &params.wall;
    if !w.enabled {
        return None;
    }
    let len = dot(w.normal, w.normal).sqrt();
    if len < 1e-12 {
        return None;
    }
    let n = [w.normal[0] / len, w.normal[1] / len, w.normal[2] / len];
    let foot = add(near, n, -dot(add(near, w.point, -1.0), n));
    let helper = if n[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let e1 = cross(n, helper);
    let l1 = dot(e1, e1).sqrt();
    let e1 = [e1[0] / l1, e1[1] / l1, e1[2] / l1];
    let e2 = cross(n, e1);
    let h = side / 2.0;
    let c = |s: f64, t: f64| add(add(foot, e1, s * h), e2, t * h);
    Some([c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)])
}

impl Scene {
    /// The scene of sample `i` of `run` (`model` is the run's arm, `data` its workspace).
    pub fn of_run(run: &ArmRun, model: &Model, data: &mut Data, i: usize) -> Option<Scene> {
        Scene::of_rows(run, model, data, i, 0)
    }

    /// [`Scene::of_run`] with the paths drawn from sample `from` on (the live loop's last
    /// seconds out of the longer window its plots scroll over).
    pub fn of_rows(
        run: &ArmRun,
        model: &Model,
        data: &mut Data,
        i: usize,
        from: usize,
    ) -> Option<Scene> {
        if run.is_empty() {
            return None;
        }
        let i = i.min(run.len() - 1);
        let row = run.row(i);
        let q: Vec<f64> = (1..=run.n)
            .filter_map(|j| run.col(&format!("q{j}")).map(|c| row[c]))
            .collect();
        model.forward(data, &q).ok()?;
        let mut joints = vec![[0.0; 3]];
        for w in &data.world {
            joints.push([w.r[0], w.r[1], w.r[2]]);
        }
        let t = &data.tool;
        let tool_o = [t.r[0], t.r[1], t.r[2]];
        joints.push(tool_o);
        // Coincident origins (the Panda's wrist) make no body.
        let reach = joints
            .iter()
            .map(|p| dot(*p, *p).sqrt())
            .fold(0.0f64, f64::max)
            .max(0.1);
        let radius = reach * 0.045;
        let bodies = joints
            .windows(2)
            .filter(|w| dot(add(w[1], w[0], -1.0), add(w[1], w[0], -1.0)) > 1e-8)
            .map(|w| Capsule {
                a: w[0],
                b: w[1],
                radius,
            })
            .collect();
        let axes = [0, 1, 2].map(|c| [t.e[(0, c)], t.e[(1, c)], t.e[(2, c)]]);
        let from = from.min(run.len() - 1);
        let every = ((run.len() - from) / 400).max(1);
        let centre = [0.0, 0.0, reach * 0.45];
        let plane = plane_patch(&run.params, tool_o, reach * 0.8);
        Some(Scene {
            bodies,
            joints,
            tool: (tool_o, axes),
            desired: triple(run, row, "xd"),
            target: triple(run, row, "xt"),
            path: track(run, "x", from, every),
            desired_path: track(run, "xd", from, every),
            plane,
            force: triple(run, row, "fe"),
            centre,
            radius: reach * 0.8,
            body_radius: radius,
        })
    }

    /// The bodies in drawing order: the farthest first.
    pub fn far_first(&self, p: &Projection) -> Vec<Capsule> {
        let mut b = self.bodies.clone();
        let depth = |c: &Capsule| p.project(c.a).2 + p.project(c.b).2;
        b.sort_by(|x, y| depth(x).total_cmp(&depth(y)));
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::arm::{simulate_arm, ArmLoop};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn the_named_views_look_along_the_axes() {
        let c = Camera::default();
        let front = Projection::new(c.preset(Preset::Front), [0.0; 3], 1.0, 200.0, 200.0);
        // From +x: y to the right, z up, x toward the camera.
        let (x, y, d) = front.project([0.0, 0.5, 0.0]);
        assert!(close(x, 150.0) && close(y, 100.0) && close(d, 0.0));
        let (_, y, _) = front.project([0.0, 0.0, 0.5]);
        assert!(close(y, 50.0), "z is up");
        assert!(close(front.project([0.5, 0.0, 0.0]).2, 0.5), "x is near");
        let side = Projection::new(c.preset(Preset::Side), [0.0; 3], 1.0, 200.0, 200.0);
        assert!(
            close(side.project([0.5, 0.0, 0.0]).0, 50.0),
            "from +y, x is to the left"
        );
        let top = Projection::new(c.preset(Preset::Top), [0.0; 3], 1.0, 200.0, 200.0);
        assert!(
            top.project([0.0, 0.0, 1.0]).2 > 0.99,
            "from above, z is near"
        );
    }

    #[test]
    fn a_pixel_unprojects_into_the_plane_facing_the_camera() {
        let c = Camera::default().orbit(37.0, -21.0).zoomed(1.7);
        let p = Projection::new(c, [0.1, -0.2, 0.4], 0.8, 640.0, 480.0);
        let grab = [0.3, 0.1, 0.5];
        let (x, y, d) = p.project(grab);
        let q = p.unproject((x + 40.0, y - 25.0), grab);
        let (qx, qy, qd) = p.project(q);
        assert!(
            close(qx, x + 40.0) && close(qy, y - 25.0),
            "it projects back"
        );
        assert!(
            close(qd, d),
            "in the plane through the grab point facing the camera"
        );
        let moved = add(q, grab, -1.0);
        assert!(close(
            dot(moved, moved).sqrt(),
            47.169_905_660_283_02 / p.scale
        ));
        assert!(close(dot(p.right(), p.toward_camera()), 0.0));
    }

    #[test]
    fn orbit_and_zoom_change_the_view_within_bounds() {
        let c = Camera::default();
        let o = c.orbit(100.0, 0.0);
        assert!(close(o.yaw, c.yaw - 1.0));
        assert!(c.orbit(0.0, 1e4).pitch <= PITCH_MAX);
        assert_eq!(c.zoomed(100.0).zoom, 8.0);
        let a = Projection::new(c, [0.0; 3], 1.0, 200.0, 200.0).project([0.3, 0.1, 0.2]);
        let b = Projection::new(o, [0.0; 3], 1.0, 200.0, 200.0).project([0.3, 0.1, 0.2]);
        assert!((a.0 - b.0).abs() > 1.0);
    }

    #[test]
    fn the_panda_s_scene_ends_at_the_tool_and_draws_far_first() {
        let mut p = ArmParams::preset("panda-table").unwrap();
        p.sim.duration = 0.02;
        let run = simulate_arm(&p, None).unwrap();
        let lp = ArmLoop::new(&p, None).unwrap();
        let mut data = Data::new(lp.model());
        let s = Scene::of_run(&run, lp.model(), &mut data, usize::MAX).unwrap();
        let last = run.row(run.len() - 1);
        let x = triple(&run, last, "x");
        for (a, b) in s.tool.0.iter().zip(x) {
            assert!((a - b).abs() < 1e-9, "the tool is the run's x");
        }
        assert!(s.plane.is_some(), "the table is on");
        assert!(s.bodies.len() >= 5);
        let proj = Projection::new(Camera::default(), s.centre, s.radius, 400.0, 300.0);
        let order = s.far_first(&proj);
        let d: Vec<f64> = order
            .iter()
            .map(|c| proj.project(c.a).2 + proj.project(c.b).2)
            .collect();
        assert!(d.windows(2).all(|w| w[0] <= w[1]));
    }
}
