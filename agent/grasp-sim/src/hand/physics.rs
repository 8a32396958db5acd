//! The hand in the physics world: one rapier multibody per finger, each rooted on a fixed body
//! in the wrist frame, with the hand's joint laws applied every substep.
//!
//! - Matched joints are exact dof couplings (`q_m = ratio q_p + offset`), so a rolling-contact
//!   joint keeps its kinematics.
//! - Joint springs and damping are rapier's implicit per-DoF springs and damping: stiff springs
//!   on gram-scale links would be unstable as explicit forces at 1 ms.
//! - The explicit part of the joint torque (the tendon's `Rᵀ f`) is applied as equal and
//!   opposite torques on the joint's child and parent bodies.
//! - A closed kinematic loop keeps the tree in reduced coordinates: the fingers that a loop
//!   joins share one multibody (so their mimic couplings are exact dof couplings), and each
//!   loop-closing constraint is an impulse joint between two of its links.
//! - The generalised contact torque of joint `j` is `Σ a_j · ((x − p_j) × F)` over the contact
//!   forces `F` at points `x` on the bodies beyond `j` (axis `a_j` through `p_j`): `J_jᵀ f_c`.

use nalgebra::{Isometry3, Vector3};
use rapier3d::dynamics::MultibodyDofCoupling;
use rapier3d::prelude::*;

use crate::colliders::collider_for;
use crate::contacts::{ContactForce, for_each_contact_force};
use crate::convert::{from_pose, to_matrix, to_pose, to_vector};
use crate::error::{Result, SimError};
use crate::hand::model::{HandModel, JointKind};
use crate::world::{HAND_GROUP, SimWorld};
use hand_api::JointRole;

/// rapier's spatial index of a joint's free axis: angular x for revolute joints (the joint frame
/// maps x onto the URDF axis), linear x for prismatic ones.
/// The multibody of the simulated joint `handle`, the joint's link in it and the link's degree
/// of freedom.
fn joint_dof(world: &mut SimWorld, handle: MultibodyJointHandle) -> (&mut Multibody, usize, usize) {
    let (mb, link_id) = world
        .physics
        .multibody_joints
        .get_mut(handle)
        .expect("inserted");
    let dof = mb.link(link_id).expect("link").assembly_id();
    (mb, link_id, dof)
}

fn dof_axis(kind: JointKind) -> usize {
    match kind {
        JointKind::Revolute => 3,
        JointKind::Prismatic => 0,
    }
}

/// A rotation taking the x axis onto `axis`.
fn x_to_axis(axis: &Vector3<f64>) -> nalgebra::UnitQuaternion<f64> {
    nalgebra::UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

/// Servo of a matched joint that follows a partner in another finger, N·m/rad and N·m·s/rad.
const FOLLOWER_STIFFNESS: f64 = 50.0;
const FOLLOWER_DAMPING: f64 = 1.0;

/// rapier builds a limit constraint for every limited DoF every step, but the constraint only
/// acts (its impulse bounds are non-zero) when the coordinate at the start of the step is beyond
/// a limit (`unit_joint_limit_constraint`: `min_enabled = q < lower`, `max_enabled = upper < q`);
/// inside the range it is solved with bounds [0, 0] and applies nothing. So the limit is set
/// only on the substeps that start beyond it: the same dynamics without an idle constraint (and
/// its mass-matrix solve) per joint per substep.
fn set_limit_if_violated(
    joint: &mut rapier3d::dynamics::MultibodyJoint,
    axis: usize,
    [lower, upper]: [f32; 2],
) {
    let q = joint.coords()[axis];
    let bit = JointAxesMask::from_bits_truncate(1 << axis);
    if q < lower || upper < q {
        joint.data.limit_axes |= bit;
        joint.data.limits[axis].min = lower;
        joint.data.limits[axis].max = upper;
    } else {
        joint.data.limit_axes &= !bit;
    }
}

/// For every body, the finger it belongs to: the first body of its finger (the child of a joint
/// on the base), the same for fingers that a loop joins; the base is its own finger.
fn loop_joined_fingers(model: &HandModel) -> Vec<usize> {
    let first_body = |b: usize| match model.joint_chain(b).last() {
        Some(&j) => model.joints[j]
            .child_body
            .expect("a chain joint is simulated"),
        None => b,
    };
    let mut finger: Vec<usize> = (0..model.bodies.len()).map(first_body).collect();
    for l in &model.loops {
        let (a, b) = (finger[l.body1], finger[l.body2]);
        if a == 0 || b == 0 || a == b {
            continue;
        }
        let (keep, merge) = (a.min(b), a.max(b));
        for f in finger.iter_mut() {
            if *f == merge {
                *f = keep;
            }
        }
    }
    finger
}

/// A contact force on one of the hand's bodies.
#[derive(Clone, Copy, Debug)]
pub struct BodyContact {
    pub body: usize,
    pub contact: ContactForce,
}

pub struct HandPhysics {
    /// Rigid body of each hand body (`[0]` is the fixed base).
    pub bodies: Vec<RigidBodyHandle>,
    /// Multibody joint of each description joint that is simulated.
    joints: Vec<Option<MultibodyJointHandle>>,
    kinds: Vec<JointKind>,
    parent_bodies: Vec<usize>,
    /// The joint frame in its parent body's frame, and the axis in that frame.
    origins: Vec<Isometry3<f64>>,
    axes: Vec<Vector3<f64>>,
    initial: Vec<f64>,
    /// Physical motion per unit of coordinate (2 for a merged rolling-contact pair).
    scales: Vec<f64>,
    /// For the first joint of a merged rolling-contact pair, the second (matched) joint.
    merged: Vec<Option<usize>>,
    colliders: Vec<(ColliderHandle, usize)>,
    /// Matched joints whose partner is in another multibody, with (partner, ratio, offset):
    /// they follow through a stiff implicit position servo.
    followers: Vec<(usize, usize, f64, f64)>,
    /// Simulated joints between each body and the base.
    chains: Vec<Vec<usize>>,
    /// The contact forces of the last substep.
    contacts: Vec<BodyContact>,
    /// World-frame joint points and axes, recomputed every substep.
    joint_points: Vec<Vector3<f64>>,
    joint_axes: Vec<Vector3<f64>>,
    /// Limits of each simulated joint in rapier's coordinate (φ = s q), if it has finite ones.
    limits: Vec<Option<[f32; 2]>>,
}

impl HandPhysics {
    /// Adds the hand to `world` with its mount at the origin of the wrist frame.
    pub fn build(model: &HandModel, world: &mut SimWorld) -> Result<HandPhysics> {
        let description = &model.description;
        let groups = InteractionGroups::new(
            HAND_GROUP,
            Group::ALL.difference(HAND_GROUP),
            InteractionTestMode::And,
        );
        let friction = description.friction as f32;
        let mut bodies = Vec::with_capacity(model.bodies.len());
        let mut colliders = Vec::new();
        for (i, body) in model.bodies.iter().enumerate() {
            let builder = if i == 0 {
                RigidBodyBuilder::fixed()
            } else {
                let m = &body.mass;
                RigidBodyBuilder::dynamic()
                    .additional_mass_properties(MassProperties::with_inertia_matrix(
                        to_vector(&m.com.coords),
                        m.mass as f32,
                        to_matrix(&m.inertia),
                    ))
                    .gravity_scale(if description.gravity_compensation {
                        0.0
                    } else {
                        1.0
                    })
                    .can_sleep(false)
            };
            let handle = world
                .physics
                .bodies
                .insert(builder.pose(to_pose(&body.rest_pose)).build());
            for shape in &body.collision {
                let collider = collider_for(&shape.shape, &shape.pose)
                    .map_err(|reason| SimError::Model {
                        file: description.urdf_source.clone(),
                        element: format!("link '{}' <collision>", body.name),
                        reason: reason.to_string(),
                    })?
                    .density(0.0)
                    .friction(friction)
                    .collision_groups(groups)
                    .build();
                let c = world.physics.colliders.insert_with_parent(
                    collider,
                    handle,
                    &mut world.physics.bodies,
                );
                colliders.push((c, i));
            }
            if i > 0 {
                world.register_inertial_body(handle);
            }
            bodies.push(handle);
        }

        let n = model.joints.len();
        let mut joints = vec![None; n];
        let mut limits = vec![None; n];
        let finger_of = loop_joined_fingers(model);
        let mut finger_roots: Vec<(usize, RigidBodyHandle)> = Vec::new();
        // Joints in body order, so every parent link exists before its children.
        for (b, body) in model.bodies.iter().enumerate().skip(1) {
            let j = body.parent_joint.expect("non-base bodies have a joint");
            let joint = &model.joints[j];
            let frame = x_to_axis(&joint.axis);
            let frame = Isometry3::from_parts(nalgebra::Translation3::identity(), frame);
            let mut builder = GenericJointBuilder::new(match joint.kind {
                JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
                JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            })
            .local_frame1(to_pose(&(joint.origin * frame)))
            .local_frame2(to_pose(&(joint.child_offset.inverse() * frame)))
            .contacts_enabled(false);
            if joint.lower.is_finite() && joint.upper.is_finite() {
                let axis = match joint.kind {
                    JointKind::Revolute => JointAxis::AngX,
                    JointKind::Prismatic => JointAxis::LinX,
                };
                let (lower, upper) = (joint.lower * joint.scale, joint.upper * joint.scale);
                builder = builder.limits(axis, [lower as f32, upper as f32]);
                limits[j] = Some([lower as f32, upper as f32]);
            }
            let parent = if joint.parent_body == 0 {
                // Each finger gets its own fixed root, so that it is its own small multibody;
                // fingers joined by a loop share one.
                let finger = finger_of[b];
                match finger_roots.iter().find(|(f, _)| *f == finger) {
                    Some(&(_, root)) => root,
                    None => {
                        let anchor = RigidBodyBuilder::fixed()
                            .pose(to_pose(&model.bodies[0].rest_pose))
                            .build();
                        let root = world.physics.bodies.insert(anchor);
                        finger_roots.push((finger, root));
                        root
                    }
                }
            } else {
                bodies[joint.parent_body]
            };
            let handle = world
                .physics
                .multibody_joints
                .insert(parent, bodies[b], builder.build(), true)
                .ok_or_else(|| SimError::Model {
                    file: description.urdf_source.clone(),
                    element: format!("joint '{}'", joint.name),
                    reason: "rapier refused the joint (would close a kinematic loop)".into(),
                })?;
            joints[j] = Some(handle);
        }
        for l in &model.loops {
            let mask = if l.hinge {
                JointAxesMask::LOCKED_REVOLUTE_AXES
            } else {
                JointAxesMask::LOCKED_SPHERICAL_AXES
            };
            let constraint = GenericJointBuilder::new(mask)
                .local_frame1(to_pose(&l.frame1))
                .local_frame2(to_pose(&l.frame2))
                .contacts_enabled(false)
                .build();
            world
                .physics
                .impulse_joints
                .insert(bodies[l.body1], bodies[l.body2], constraint, true);
        }

        let mut hand = HandPhysics {
            bodies,
            joints,
            kinds: model.joints.iter().map(|j| j.kind).collect(),
            parent_bodies: model.joints.iter().map(|j| j.parent_body).collect(),
            origins: model.joints.iter().map(|j| j.origin).collect(),
            axes: model.joints.iter().map(|j| j.axis.into_inner()).collect(),
            initial: model.joints.iter().map(|j| j.initial).collect(),
            scales: model.joints.iter().map(|j| j.scale).collect(),
            merged: (0..n)
                .map(|j| model.joints.iter().position(|m| m.merged_into == Some(j)))
                .collect(),
            colliders,
            followers: Vec::new(),
            chains: (0..model.bodies.len())
                .map(|b| model.joint_chain(b))
                .collect(),
            contacts: Vec::new(),
            joint_points: vec![Vector3::zeros(); n],
            joint_axes: vec![Vector3::zeros(); n],
            limits,
        };
        hand.followers = hand.configure_joints(model, world)?;
        Ok(hand)
    }

    /// Armature, initial positions and the matched-joint couplings; returns the matched joints
    /// that must follow a partner in another multibody.
    fn configure_joints(
        &self,
        model: &HandModel,
        world: &mut SimWorld,
    ) -> Result<Vec<(usize, usize, f64, f64)>> {
        let mut followers = Vec::new();
        let description = &model.description;
        for (j, joint) in model.joints.iter().enumerate() {
            let Some(handle) = self.joints[j] else {
                continue;
            };
            let (mb, _, dof) = joint_dof(world, handle);
            // A merged pair's coordinate carries both joints' armature, divided by the square
            // of the scale (φ = s q).
            let armature = description.joints[j].armature
                + self.merged[j].map_or(0.0, |m| description.joints[m].armature);
            mb.armature_mut()[dof] = (armature / (joint.scale * joint.scale)) as f32;
            if joint.initial != 0.0 {
                let mut displacement = vec![0.0; mb.ndofs()];
                displacement[dof] = (joint.initial * joint.scale) as f32;
                mb.apply_displacements(&displacement);
            }
            if let JointRole::Matched {
                partner,
                ratio,
                offset,
            } = &joint.role
            {
                let p = description
                    .joint_index(partner)
                    .expect("validated description");
                let partner_handle = self.joints[p].expect("a partner is simulated");
                let partner_link = world
                    .physics
                    .multibody_joints
                    .get(partner_handle)
                    .expect("inserted")
                    .1;
                let (mb, link_id) = world
                    .physics
                    .multibody_joints
                    .get_mut(handle)
                    .expect("inserted");
                let partner_body = self.bodies[model.joints[p].child_body.expect("simulated")];
                let same_tree =
                    mb.link(partner_link).map(|l| l.rigid_body_handle()) == Some(partner_body);
                if !same_tree {
                    // rapier couples DoFs within one multibody only: across fingers (e.g. a
                    // scissor spreading two fingers) the joint follows through a servo.
                    followers.push((j, p, *ratio, *offset));
                    continue;
                }
                mb.add_dof_coupling(MultibodyDofCoupling {
                    link1: partner_link,
                    dof1: 0,
                    axis1: dof_axis(model.joints[p].kind),
                    link2: link_id,
                    dof2: 0,
                    axis2: dof_axis(joint.kind),
                    coeff: *ratio as f32,
                    offset: *offset as f32,
                });
            }
        }
        Ok(followers)
    }

    /// Joint positions and velocities in description order; joints that are not simulated
    /// report their initial position.
    pub fn read_state(&self, world: &SimWorld, q: &mut [f64], qd: &mut [f64]) {
        for j in 0..self.joints.len() {
            match self.joints[j] {
                Some(handle) => {
                    let (mb, link_id) = world
                        .physics
                        .multibody_joints
                        .get(handle)
                        .expect("inserted");
                    let link = mb.link(link_id).expect("link");
                    q[j] = link.joint.coords()[dof_axis(self.kinds[j])] as f64 / self.scales[j];
                    qd[j] = mb.joint_velocity(link)[0] as f64 / self.scales[j];
                }
                None => {
                    q[j] = self.initial[j];
                    qd[j] = 0.0;
                }
            }
        }
        for (p, m) in self.merged_pairs() {
            q[m] = q[p];
            qd[m] = qd[p];
        }
    }

    /// (first, second) joints of every merged rolling-contact pair.
    fn merged_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.merged
            .iter()
            .enumerate()
            .filter_map(|(p, m)| m.map(|m| (p, m)))
    }

    /// Pose of a hand body in the simulation (wrist) frame.
    pub fn body_pose(&self, world: &SimWorld, body: usize) -> Isometry3<f64> {
        from_pose(world.physics.bodies[self.bodies[body]].position())
    }

    /// Reads the contact forces of the last physics step and the joints' world frames.
    pub fn harvest_contacts(&mut self, world: &SimWorld) {
        let inv_dt = 1.0 / world.config.substep;
        self.contacts.clear();
        for &(collider, body) in &self.colliders {
            for_each_contact_force(
                &world.physics.narrow_phase,
                &world.physics.colliders,
                collider,
                inv_dt,
                |contact| self.contacts.push(BodyContact { body, contact }),
            );
        }
        for j in 0..self.joints.len() {
            if self.joints[j].is_none() {
                continue;
            }
            let frame = self.body_pose(world, self.parent_bodies[j]) * self.origins[j];
            self.joint_points[j] = frame.translation.vector;
            self.joint_axes[j] = frame.rotation * self.axes[j];
        }
    }

    /// The contact forces read by the last [`Self::harvest_contacts`].
    pub fn contacts(&self) -> &[BodyContact] {
        &self.contacts
    }

    /// Generalised contact torque on every joint, `J_jᵀ f_c` (0 for joints not simulated).
    pub fn contact_torques(&self, tau: &mut [f64]) {
        tau.fill(0.0);
        for c in &self.contacts {
            for &j in &self.chains[c.body] {
                let a = &self.joint_axes[j];
                tau[j] += match self.kinds[j] {
                    JointKind::Revolute => {
                        a.dot(&(c.contact.point - self.joint_points[j]).cross(&c.contact.force))
                    }
                    JointKind::Prismatic => a.dot(&c.contact.force),
                };
            }
        }
        // A merged pair: the torque about its midpoint axis is on φ = 2q; each of the two
        // axes carries half of the generalised force on q, which is 2 τ_φ.
        for (p, m) in self.merged_pairs() {
            let on_q = tau[p] * self.scales[p];
            tau[p] = on_q / 2.0;
            tau[m] = on_q / 2.0;
        }
    }

    /// Applies the hand's joint law `τ = torque − stiffness (q − target) − damping q̇`: springs
    /// and damping implicitly, the torque explicitly. Call after `SimWorld::begin_substep`.
    pub fn apply(
        &self,
        world: &mut SimWorld,
        q: &[f64],
        torque: &[f64],
        stiffness: &[f64],
        target: &[f64],
        damping: &[f64],
    ) {
        for j in 0..self.joints.len() {
            let Some(handle) = self.joints[j] else {
                continue;
            };
            // Both joints of a merged pair act on its coordinate q (the springs add up);
            // mapped to the simulated φ = s q: τ/s, k/s², s·target, d/s².
            let (mut tau, mut k, mut d) = (torque[j], stiffness[j], damping[j]);
            let mut spring_target = target[j];
            if let Some(m) = self.merged[j] {
                tau += torque[m];
                d += damping[m];
                if stiffness[m] > 0.0 {
                    spring_target = (k * target[j] + stiffness[m] * target[m]) / (k + stiffness[m]);
                    k += stiffness[m];
                }
            }
            if let Some(&(_, p, ratio, offset)) = self.followers.iter().find(|f| f.0 == j) {
                (k, d, spring_target) =
                    (FOLLOWER_STIFFNESS, FOLLOWER_DAMPING, ratio * q[p] + offset);
            }
            let s = self.scales[j];
            let (tau, k, d, spring_target) = (tau / s, k / (s * s), d / (s * s), spring_target * s);
            let (mb, link_id, dof) = joint_dof(world, handle);
            mb.damping_mut()[dof] = d as f32;
            let link = mb.link_mut(link_id).expect("link");
            let axis = dof_axis(self.kinds[j]);
            link.joint.set_spring(axis, k as f32, spring_target as f32);
            if let Some(limits) = self.limits[j] {
                set_limit_if_violated(&mut link.joint, axis, limits);
            }
            if tau == 0.0 {
                continue;
            }
            let child = link.rigid_body_handle();
            let a = self.joint_axes[j];
            let parent_body = self.parent_bodies[j];
            match self.kinds[j] {
                JointKind::Revolute => {
                    let t = to_vector(&(a * tau));
                    world.physics.bodies[child].add_torque(t, false);
                    if parent_body != 0 {
                        world.physics.bodies[self.bodies[parent_body]].add_torque(-t, false);
                    }
                }
                JointKind::Prismatic => {
                    let f = to_vector(&(a * tau));
                    let p = to_vector(&self.joint_points[j]);
                    world.physics.bodies[child].add_force_at_point(f, p, false);
                    if parent_body != 0 {
                        world.physics.bodies[self.bodies[parent_body]]
                            .add_force_at_point(-f, p, false);
                    }
                }
            }
        }
    }
}
