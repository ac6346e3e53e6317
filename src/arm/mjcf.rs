//! The MJCF writer: a scene is the soft-arm chain plus what a task adds
//! (floor, block, target), written as readable, commented XML.

use super::spec::{ArmError, ArmSpec, Discretization};
use super::xml::{num, nums, XmlWriter};
use crate::mujoco::Integrator;

/// The plane the arm bends in, as two orthonormal world axes.
///
/// Plane coordinates are (lateral, along): the arm rests along `along` from
/// `origin_m`; hinge axes are `along x lateral`, so a positive angle bends the
/// arm toward `lateral`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFrame {
    /// World position of the arm's base, m.
    pub origin_m: [f64; 3],
    /// Unit world axis of the lateral plane coordinate.
    pub lateral: [f64; 3],
    /// Unit world axis of the arm's rest direction.
    pub along: [f64; 3],
}

impl PlaneFrame {
    /// The world axis of every hinge.
    pub fn hinge_axis(&self) -> [f64; 3] {
        cross(self.along, self.lateral)
    }

    /// World position of a point given in plane coordinates (m).
    pub fn to_world(&self, p: [f64; 2]) -> [f64; 3] {
        let mut w = self.origin_m;
        for (i, wi) in w.iter_mut().enumerate() {
            *wi += p[0] * self.lateral[i] + p[1] * self.along[i];
        }
        w
    }

    /// Plane coordinates of a world point (m).
    pub fn to_plane(&self, w: [f64; 3]) -> [f64; 2] {
        let d = [
            w[0] - self.origin_m[0],
            w[1] - self.origin_m[1],
            w[2] - self.origin_m[2],
        ];
        [dot(d, self.lateral), dot(d, self.along)]
    }

    /// Plane components of a world vector.
    pub fn vector_to_plane(&self, v: [f64; 3]) -> [f64; 2] {
        [dot(v, self.lateral), dot(v, self.along)]
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Constraint solvers MuJoCo 2.2 offers (`<option solver>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Projected Gauss-Seidel on the dual: cheapest with few constraints
    /// (pushing: the block's 4 floor contacts and the arm's touches).
    Pgs,
    /// Conjugate gradient on the primal.
    Cg,
    /// Newton on the primal (MuJoCo's default): factorizes an nv x nv
    /// Hessian, a third O(nv^3) factorization per step on the arm's chain.
    Newton,
}

impl Solver {
    /// The MJCF attribute value.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Solver::Pgs => "PGS",
            Solver::Cg => "CG",
            Solver::Newton => "Newton",
        }
    }
}

/// How MuJoCo stores constraint Jacobians (`<option jacobian>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Jacobian {
    /// Dense rows.
    Dense,
    /// Sparse rows.
    Sparse,
    /// Dense below 60 dofs, sparse above (MuJoCo's default).
    Auto,
}

impl Jacobian {
    /// The MJCF attribute value.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Jacobian::Dense => "dense",
            Jacobian::Sparse => "sparse",
            Jacobian::Auto => "auto",
        }
    }
}

/// Solver and integration settings written into `<option>` (and the one
/// step-size correction written into the hinges' damping).
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsOptions {
    /// Physics time step, s.
    pub timestep_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Disable collision detection altogether (for scenes without contacts).
    pub disable_contacts: bool,
    /// Constraint solver iterations (MuJoCo's default 100).
    pub solver_iterations: usize,
    /// Constraint solver tolerance (MuJoCo's default 1e-8).
    pub solver_tolerance: f64,
    /// Constraint solver (MuJoCo's default Newton).
    pub solver: Solver,
    /// Constraint Jacobian storage (MuJoCo's default auto).
    pub jacobian: Jacobian,
    /// Spring-midpoint correction `c` (0 = none): every hinge's damping is
    /// raised by `c x timestep x stiffness`. MuJoCo's Euler integrates joint
    /// damping implicitly but the spring explicitly; the extra damping makes
    /// it see the spring force at `q + c dt qvel'`, i.e. at `(1-c) q_k + c
    /// q_k+1`. c = 1/2 is the trapezoidal rule, second order for the arm's
    /// overdamped relaxation (every mode's slow eigenvalue is -1/damping
    /// time), but it slows the lightly damped first bending mode (4% low in
    /// frequency at 5 ms); c = 0 leaves that mode 6% underdamped. The default
    /// 0.3 balances the two (measured: the smallest worst-seed error of both
    /// tasks at 5 ms). The correction vanishes as dt -> 0: the reference
    /// (0.1 ms, c = 0) is the same physics.
    pub spring_midpoint: f64,
}

impl Default for PhysicsOptions {
    fn default() -> Self {
        PhysicsOptions {
            timestep_s: 0.001,
            integrator: Integrator::Euler,
            disable_contacts: false,
            solver_iterations: 100,
            solver_tolerance: 1e-8,
            solver: Solver::Newton,
            jacobian: Jacobian::Auto,
            spring_midpoint: 0.0,
        }
    }
}

impl PhysicsOptions {
    /// The hinge damping the scene writes: the physical damping plus the
    /// spring-midpoint correction.
    pub fn hinge_damping(&self, disc: &Discretization) -> f64 {
        disc.joint_damping_n_m_s_per_rad
            + self.spring_midpoint * self.timestep_s * disc.joint_stiffness_n_m_per_rad
    }
}

/// A free cube resting on the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSpec {
    /// Edge length, m.
    pub edge_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Sliding friction coefficient with the floor and the arm.
    pub friction: f64,
    /// Start position in plane coordinates, m.
    pub start_plane_m: [f64; 2],
}

/// Everything needed to write one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSpec {
    /// Model name (e.g. `planar_reach_n05`).
    pub name: String,
    /// One-line description for the header comment.
    pub description: String,
    /// The arm.
    pub arm: ArmSpec,
    /// Segments per actuator, N.
    pub segments: usize,
    /// Where the arm sits and bends.
    pub frame: PlaneFrame,
    /// Gravity vector, m/s^2.
    pub gravity_m_s2: [f64; 3],
    /// Solver settings.
    pub physics: PhysicsOptions,
    /// Floor plane at world z = 0.
    pub floor: bool,
    /// A free block, if the task has one (body `block`).
    pub block: Option<BlockSpec>,
    /// A mocap body and site `target`, movable per episode through the data.
    pub target_plane_m: Option<[f64; 2]>,
}

/// Collision bit masks: the arm touches only the block, the block touches
/// the arm and the floor, the floor touches only the block.
const ARM_CONTYPE: u32 = 2;
const BLOCK_CONTYPE: u32 = 1;
const BLOCK_CONAFFINITY: u32 = 3;
const FLOOR_CONTYPE: u32 = 1;

/// Writes the scene as MJCF text.
pub fn write_scene(scene: &SceneSpec) -> Result<String, ArmError> {
    let disc = scene.arm.discretize(scene.segments)?;
    let arm = &scene.arm;
    let mut w = XmlWriter::default();
    w.comment(&header_lines(scene, &disc));
    w.open("mujoco", &[("model", scene.name.clone())]);
    w.leaf(
        "compiler",
        &[
            ("angle", "radian".into()),
            ("inertiafromgeom", "false".into()),
        ],
    );
    w.open(
        "option",
        &[
            ("timestep", num(scene.physics.timestep_s)),
            ("integrator", scene.physics.integrator.mjcf_name().into()),
            ("gravity", nums(&scene.gravity_m_s2)),
            ("solver", scene.physics.solver.mjcf_name().into()),
            ("iterations", scene.physics.solver_iterations.to_string()),
            ("tolerance", num(scene.physics.solver_tolerance)),
            ("jacobian", scene.physics.jacobian.mjcf_name().into()),
        ],
    );
    if scene.physics.disable_contacts {
        w.leaf("flag", &[("contact", "disable".into())]);
    }
    w.close();

    let axis = scene.frame.hinge_axis();
    let arm_contype = if scene.block.is_some() {
        ARM_CONTYPE
    } else {
        0
    };
    w.open("default", &[]);
    w.leaf(
        "joint",
        &[
            ("type", "hinge".into()),
            ("axis", nums(&axis)),
            ("stiffness", num(disc.joint_stiffness_n_m_per_rad)),
            ("damping", num(scene.physics.hinge_damping(&disc))),
            ("springref", "0".into()),
        ],
    );
    w.leaf(
        "geom",
        &[
            ("type", "capsule".into()),
            ("size", num(arm.radius_m)),
            ("contype", arm_contype.to_string()),
            ("conaffinity", "0".into()),
            ("rgba", "0.85 0.55 0.2 1".into()),
        ],
    );
    w.close();

    w.open("worldbody", &[]);
    if scene.floor {
        w.leaf(
            "geom",
            &[
                ("name", "floor".into()),
                ("type", "plane".into()),
                ("size", "0.3 0.3 0.01".into()),
                ("contype", FLOOR_CONTYPE.to_string()),
                ("conaffinity", "0".into()),
                (
                    "friction",
                    format!("{} 0.005 0.0001", num(block_friction(scene))),
                ),
                ("rgba", "0.8 0.8 0.8 1".into()),
            ],
        );
    }
    if let Some(target) = scene.target_plane_m {
        w.open(
            "body",
            &[
                ("name", "target".into()),
                ("mocap", "true".into()),
                ("pos", nums(&scene.frame.to_world(target))),
            ],
        );
        w.leaf(
            "site",
            &[
                ("name", "target".into()),
                ("size", "0.004".into()),
                ("rgba", "0.1 0.8 0.2 0.8".into()),
            ],
        );
        w.close();
    }
    if let Some(block) = &scene.block {
        write_block(&mut w, scene, block);
    }
    write_arm_chain(&mut w, scene, &disc);
    // Close the arm's nested bodies, then worldbody.
    for _ in 0..disc.joints + 1 {
        w.close();
    }
    w.close();

    write_actuation(&mut w, scene, &disc);
    Ok(w.finish())
}

fn block_friction(scene: &SceneSpec) -> f64 {
    scene.block.as_ref().map_or(1.0, |b| b.friction)
}

fn header_lines(scene: &SceneSpec, disc: &Discretization) -> Vec<String> {
    let arm = &scene.arm;
    vec![
        format!("complexity-curriculum scene '{}': {}", scene.name, scene.description),
        "Generated by `complexity-curriculum mjcf`; edit the spec, not this file.".into(),
        format!(
            "Arm: {} m, {} actuators of {} m, radius {} m, mass {} kg, EI {} N m^2",
            num(arm.length_m),
            arm.actuators,
            num(arm.actuator_length_m()),
            num(arm.radius_m),
            num(arm.mass_kg),
            num(arm.bending_stiffness_n_m2)
        ),
        format!(
            "Discretization: N = {} segments per actuator, {} hinges at segment midpoints",
            disc.segments, disc.joints
        ),
        format!(
            "Per hinge: stiffness EI*N/L_act = {} N m/rad, damping = stiffness x {} s = {} N m s/rad",
            num(disc.joint_stiffness_n_m_per_rad),
            num(arm.damping_time_s),
            num(disc.joint_damping_n_m_s_per_rad)
        ),
        format!(
            "Per segment: length {} m, mass {} kg (half of each at the two arm ends)",
            num(disc.segment_length_m),
            num(disc.segment_mass_kg)
        ),
        format!(
            "Actuation: one motor per actuator on a fixed tendon (coefficient 1 on each of its N hinges); full torque {} N m bends a free actuator by {} rad",
            num(arm.max_torque_n_m()),
            num(arm.max_bend_rad)
        ),
        format!(
            "Physics: dt {} s, integrator {}, solver {}{}",
            num(scene.physics.timestep_s),
            scene.physics.integrator.mjcf_name(),
            scene.physics.solver.mjcf_name(),
            if scene.physics.spring_midpoint > 0.0 {
                format!(
                    "; hinge damping written as {} N m s/rad: + {} x dt x stiffness, the spring-midpoint correction of Euler's step (vanishes as dt -> 0)",
                    num(scene.physics.hinge_damping(disc)),
                    num(scene.physics.spring_midpoint)
                )
            } else {
                String::new()
            }
        ),
    ]
}

fn write_block(w: &mut XmlWriter, scene: &SceneSpec, block: &BlockSpec) {
    let half = 0.5 * block.edge_m;
    let mut pos = scene.frame.to_world(block.start_plane_m);
    pos[2] = half;
    let inertia = block.mass_kg * block.edge_m * block.edge_m / 6.0;
    w.open("body", &[("name", "block".into()), ("pos", nums(&pos))]);
    w.leaf("freejoint", &[("name", "block".into())]);
    w.leaf(
        "inertial",
        &[
            ("pos", "0 0 0".into()),
            ("mass", num(block.mass_kg)),
            ("diaginertia", nums(&[inertia, inertia, inertia])),
        ],
    );
    w.leaf(
        "geom",
        &[
            ("name", "block".into()),
            ("type", "box".into()),
            ("size", nums(&[half, half, half])),
            ("contype", BLOCK_CONTYPE.to_string()),
            ("conaffinity", BLOCK_CONAFFINITY.to_string()),
            ("friction", format!("{} 0.005 0.0001", num(block.friction))),
            ("rgba", "0.2 0.4 0.9 1".into()),
        ],
    );
    w.close();
}

/// Principal inertia of a solid cylinder (length `len`, radius `r`) about
/// the world axes, given its axis direction (a world axis).
fn cylinder_inertia(mass: f64, len: f64, r: f64, along: [f64; 3]) -> [f64; 3] {
    let axial = 0.5 * mass * r * r;
    let transverse = mass * (3.0 * r * r + len * len) / 12.0;
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = if along[i].abs() > 0.5 {
            axial
        } else {
            transverse
        };
    }
    out
}

/// The chain: a fixed base half segment, then one body per hinge. Body k
/// (k >= 1) starts at hinge k-1 and reaches the next hinge (or the tip for the
/// last, a half segment). Bodies are left open; the caller closes them.
fn write_arm_chain(w: &mut XmlWriter, scene: &SceneSpec, disc: &Discretization) {
    let along = scene.frame.along;
    let l = disc.segment_length_m;
    let r = scene.arm.radius_m;
    w.open(
        "body",
        &[
            ("name", "base".into()),
            ("pos", nums(&scene.frame.origin_m)),
        ],
    );
    w.leaf(
        "geom",
        &[
            ("name", "base".into()),
            ("fromto", format!("0 0 0 {}", nums(&scale(along, 0.5 * l)))),
        ],
    );
    for j in 0..disc.joints {
        let last = j + 1 == disc.joints;
        let len = if last { 0.5 * l } else { l };
        let mass = if last {
            0.5 * disc.segment_mass_kg
        } else {
            disc.segment_mass_kg
        };
        let offset = if j == 0 { 0.5 * l } else { l };
        let actuator = disc.actuator_of_joint(j);
        let within = j % disc.segments;
        let name = format!("a{actuator}s{within}");
        w.open(
            "body",
            &[("name", name.clone()), ("pos", nums(&scale(along, offset)))],
        );
        w.leaf("joint", &[("name", name.clone())]);
        w.leaf(
            "inertial",
            &[
                ("pos", nums(&scale(along, 0.5 * len))),
                ("mass", num(mass)),
                ("diaginertia", nums(&cylinder_inertia(mass, len, r, along))),
            ],
        );
        w.leaf(
            "geom",
            &[
                ("name", name),
                ("fromto", format!("0 0 0 {}", nums(&scale(along, len)))),
            ],
        );
        if last {
            w.leaf(
                "site",
                &[
                    ("name", "tip".into()),
                    ("pos", nums(&scale(along, len))),
                    ("size", num(0.6 * r)),
                    ("rgba", "0.9 0.1 0.1 1".into()),
                ],
            );
        }
    }
}

fn write_actuation(w: &mut XmlWriter, scene: &SceneSpec, disc: &Discretization) {
    let max = scene.arm.max_torque_n_m();
    w.open("tendon", &[]);
    for a in 0..scene.arm.actuators {
        w.open("fixed", &[("name", format!("act{a}"))]);
        for s in 0..disc.segments {
            w.leaf(
                "joint",
                &[("joint", format!("a{a}s{s}")), ("coef", "1".into())],
            );
        }
        w.close();
    }
    w.close();
    w.open("actuator", &[]);
    for a in 0..scene.arm.actuators {
        w.leaf(
            "motor",
            &[
                ("name", format!("act{a}")),
                ("tendon", format!("act{a}")),
                ("gear", "1".into()),
                ("ctrllimited", "true".into()),
                ("ctrlrange", nums(&[-max, max])),
            ],
        );
    }
    w.close();
}
