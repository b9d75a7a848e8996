//! From the parsed file to a [`Model`]: every field is checked (indices in range, parents
//! before children, addresses contiguous, quaternions and axes non-zero), then the derived
//! tables the kinematics uses (dof chains, subtree masses) are built once.

use super::file::{self, ModelFile};
use super::{Body, Camera, DofMotion, Joint, JointKind, Model, ModelError, Site};
use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};

struct Checker<'a> {
    origin: &'a str,
}

impl Checker<'_> {
    fn fail<T>(&self, field: String, reason: impl Into<String>) -> Result<T, ModelError> {
        Err(ModelError::Invalid {
            origin: self.origin.to_string(),
            field,
            reason: reason.into(),
        })
    }

    fn finite(&self, field: String, values: &[f64]) -> Result<(), ModelError> {
        match values.iter().find(|v| !v.is_finite()) {
            Some(v) => self.fail(field, format!("{v} is not finite")),
            None => Ok(()),
        }
    }

    fn vector(&self, field: String, v: [f64; 3]) -> Result<Vector3<f64>, ModelError> {
        self.finite(field, &v)?;
        Ok(Vector3::from(v))
    }

    /// A (w, x, y, z) quaternion, normalised; zero or non-finite ones are rejected.
    fn quat(&self, field: String, q: [f64; 4]) -> Result<UnitQuaternion<f64>, ModelError> {
        self.finite(field.clone(), &q)?;
        let q = Quaternion::new(q[0], q[1], q[2], q[3]);
        if q.norm() < 1e-10 {
            return self.fail(field, "quaternion has zero norm");
        }
        Ok(UnitQuaternion::from_quaternion(q))
    }

    fn index(
        &self,
        field: String,
        index: usize,
        count: usize,
        what: &str,
    ) -> Result<(), ModelError> {
        if index >= count {
            return self.fail(
                field,
                format!("{what} index {index} out of range (0..{count})"),
            );
        }
        Ok(())
    }
}

pub(super) fn build(file: ModelFile, origin: &str) -> Result<Model, ModelError> {
    let c = Checker { origin };
    if file.format != file::FORMAT {
        return c.fail(
            "format".into(),
            format!("{:?} is not {:?}", file.format, file::FORMAT),
        );
    }
    if file.version != file::VERSION {
        return c.fail(
            "version".into(),
            format!(
                "version {} is not supported (this build reads {})",
                file.version,
                file::VERSION
            ),
        );
    }
    if file.qpos0.len() != file.nq {
        return c.fail(
            "qpos0".into(),
            format!("has {} entries, nq is {}", file.qpos0.len(), file.nq),
        );
    }
    c.finite("qpos0".into(), &file.qpos0)?;
    let nbody = file.bodies.len();
    if nbody < 2 {
        return c.fail("bodies".into(), "needs the world and at least one body");
    }

    let mut bodies = Vec::with_capacity(nbody);
    for (i, b) in file.bodies.iter().enumerate() {
        let field = |name: &str| format!("bodies[{i}].{name}");
        match (i, b.parent) {
            (0, None) => {}
            (0, Some(_)) => return c.fail(field("parent"), "the world (body 0) has no parent"),
            (_, None) => return c.fail(field("parent"), "only the world (body 0) has no parent"),
            (_, Some(p)) if p >= i => {
                return c.fail(
                    field("parent"),
                    format!("parent {p} does not come before body {i}"),
                );
            }
            _ => {}
        }
        if !(b.mass.is_finite() && b.mass >= 0.0) {
            return c.fail(
                field("mass"),
                format!("{} is not a finite non-negative mass", b.mass),
            );
        }
        let inertia = c.vector(field("inertia.diagonal"), b.inertia.diagonal)?;
        if inertia.iter().any(|&v| v < 0.0) {
            return c.fail(
                field("inertia.diagonal"),
                "principal moments must be non-negative",
            );
        }
        bodies.push(Body {
            name: b.name.clone(),
            parent: b.parent,
            pos: c.vector(field("pos"), b.pos)?,
            quat: c.quat(field("quat"), b.quat)?,
            mass: b.mass,
            com: c.vector(field("inertia.com"), b.inertia.com)?,
            inertia_quat: c.quat(field("inertia.quat"), b.inertia.quat)?,
            inertia,
            joints: 0..0,
        });
    }

    let mut joints = Vec::with_capacity(file.joints.len());
    let (mut next_q, mut next_v) = (0, 0);
    for (j, f) in file.joints.iter().enumerate() {
        let field = |name: &str| format!("joints[{j}].{name}");
        let kind = match f.kind.as_str() {
            "free" => JointKind::Free,
            "hinge" => JointKind::Hinge,
            "slide" => JointKind::Slide,
            other => {
                return c.fail(
                    field("type"),
                    format!("joint type {other:?} is not supported (free, hinge, slide)"),
                );
            }
        };
        c.index(field("body"), f.body, nbody, "body")?;
        if f.body == 0 {
            return c.fail(field("body"), "the world cannot have joints");
        }
        if joints.last().is_some_and(|p: &Joint| f.body < p.body) {
            return c.fail(
                field("body"),
                "joints must be grouped by body, in body order",
            );
        }
        if f.qposadr != next_q {
            return c.fail(
                field("qposadr"),
                format!("{} is not the next q address {next_q}", f.qposadr),
            );
        }
        if f.dofadr != next_v {
            return c.fail(
                field("dofadr"),
                format!("{} is not the next dof address {next_v}", f.dofadr),
            );
        }
        next_q += kind.nq();
        next_v += kind.nv();
        let axis = c.vector(field("axis"), f.axis)?;
        if kind != JointKind::Free && axis.norm() < 1e-10 {
            return c.fail(field("axis"), "axis has zero length");
        }
        if kind == JointKind::Free && bodies[f.body].parent != Some(0) {
            return c.fail(
                field("type"),
                "a free joint's body must be a child of the world",
            );
        }
        if let Some([lo, hi]) = f.range {
            c.finite(field("range"), &[lo, hi])?;
            if lo > hi {
                return c.fail(
                    field("range"),
                    format!("lower limit {lo} exceeds upper limit {hi}"),
                );
            }
        }
        joints.push(Joint {
            name: f.name.clone(),
            kind,
            body: f.body,
            pos: c.vector(field("pos"), f.pos)?,
            axis: if kind == JointKind::Free {
                axis
            } else {
                axis.normalize()
            },
            range: f.range,
            qpos_adr: f.qposadr,
            dof_adr: f.dofadr,
        });
    }
    if next_q != file.nq {
        return c.fail(
            "nq".into(),
            format!("{} but the joints take {next_q} q entries", file.nq),
        );
    }
    if next_v != file.nv {
        return c.fail(
            "nv".into(),
            format!("{} but the joints take {next_v} dofs", file.nv),
        );
    }
    for (j, joint) in joints.iter().enumerate() {
        let range = &mut bodies[joint.body].joints;
        if range.start == range.end {
            *range = j..j + 1;
        } else {
            range.end = j + 1;
        }
    }
    for joint in &joints {
        if joint.kind == JointKind::Free && bodies[joint.body].joints.len() != 1 {
            return c.fail(
                format!("bodies[{}]", joint.body),
                "a body with a free joint cannot have other joints",
            );
        }
    }

    let mut sites = Vec::with_capacity(file.sites.len());
    for (i, s) in file.sites.iter().enumerate() {
        let field = |name: &str| format!("sites[{i}].{name}");
        c.index(field("body"), s.body, nbody, "body")?;
        sites.push(Site {
            name: s.name.clone(),
            body: s.body,
            pos: c.vector(field("pos"), s.pos)?,
            quat: c.quat(field("quat"), s.quat)?,
        });
    }
    let mut cameras = Vec::with_capacity(file.cameras.len());
    for (i, cam) in file.cameras.iter().enumerate() {
        let field = |name: &str| format!("cameras[{i}].{name}");
        c.index(field("body"), cam.body, nbody, "body")?;
        if !(cam.fovy_deg > 0.0 && cam.fovy_deg < 180.0) {
            return c.fail(
                field("fovy_deg"),
                format!("{} is not in (0, 180) degrees", cam.fovy_deg),
            );
        }
        if cam.resolution.contains(&0) {
            return c.fail(field("resolution"), "width and height must be positive");
        }
        cameras.push(Camera {
            name: cam.name.clone(),
            body: cam.body,
            pos: c.vector(field("pos"), cam.pos)?,
            quat: c.quat(field("quat"), cam.quat)?,
            fovy: cam.fovy_deg.to_radians(),
            resolution: cam.resolution,
        });
    }

    if file.root_body == 0 || file.root_body >= nbody {
        return c.fail(
            "root_body".into(),
            format!("{} is not a body index in 1..{nbody}", file.root_body),
        );
    }
    if file
        .sole
        .is_some_and(|sole| !sole.iter().all(|v| v.is_finite() && *v > 0.0))
    {
        return c.fail("sole".into(), "length and width must be positive");
    }
    let mut keyframes = Vec::with_capacity(file.keyframes.len());
    for (name, q) in &file.keyframes {
        if q.len() != file.nq {
            return c.fail(
                format!("keyframes.{name}"),
                format!("has {} entries, nq is {}", q.len(), file.nq),
            );
        }
        c.finite(format!("keyframes.{name}"), q)?;
        keyframes.push((name.clone(), DVector::from_column_slice(q)));
    }

    Ok(derive(Model {
        name: file.name,
        nq: file.nq,
        nv: file.nv,
        qpos0: DVector::from_vec(file.qpos0),
        bodies,
        joints,
        sites,
        cameras,
        root_body: file.root_body,
        sole: file.sole,
        keyframes,
        dof_motion: Vec::new(),
        dof_body: Vec::new(),
        dof_parent: Vec::new(),
        body_last_dof: Vec::new(),
        subtree_mass: Vec::new(),
        dof_com_body: Vec::new(),
        dof_com_share: Vec::new(),
    }))
}

/// Fills the dof chains and subtree masses of a validated model.
fn derive(mut m: Model) -> Model {
    let nbody = m.bodies.len();
    m.body_last_dof = vec![None; nbody];
    for b in 1..nbody {
        let parent = m.bodies[b].parent.expect("only the world has no parent");
        let mut last = m.body_last_dof[parent];
        for j in m.bodies[b].joints.clone() {
            let joint = &m.joints[j];
            for k in 0..joint.kind.nv() {
                m.dof_motion.push(match joint.kind {
                    JointKind::Free if k < 3 => DofMotion::WorldLinear(k),
                    JointKind::Free => DofMotion::BodyAngular(k - 3),
                    JointKind::Hinge => DofMotion::Hinge(j),
                    JointKind::Slide => DofMotion::Slide(j),
                });
                m.dof_body.push(b);
                m.dof_parent.push(last);
                last = Some(m.dof_parent.len() - 1);
            }
        }
        m.body_last_dof[b] = last;
    }
    m.subtree_mass = m.bodies.iter().map(|b| b.mass).collect();
    for b in (1..nbody).rev() {
        let parent = m.bodies[b].parent.expect("only the world has no parent");
        m.subtree_mass[parent] += m.subtree_mass[b];
    }
    let descends = |m: &Model, mut body: usize, ancestor: usize| loop {
        if body == ancestor {
            return true;
        }
        match m.bodies[body].parent {
            Some(p) => body = p,
            None => return false,
        }
    };
    m.dof_com_body = (0..m.nv)
        .map(|d| {
            let body = m.dof_body[d];
            if descends(&m, body, m.root_body) {
                Some(body)
            } else if descends(&m, m.root_body, body) {
                Some(m.root_body)
            } else {
                None
            }
        })
        .collect();
    let total = m.subtree_mass[m.root_body];
    m.dof_com_share = m
        .dof_com_body
        .iter()
        .map(|body| body.map_or(0.0, |b| m.subtree_mass[b] / total))
        .collect();
    m
}
