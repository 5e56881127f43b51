//! The rapier plant (SPEC D): the chassis is a rapier2d rigid body in a top-down world with no
//! gravity in the plane, and every wheel-ground contact is an implicit regularised Coulomb
//! friction impulse computed here. Skidding and slipping come out of the physics.

mod friction;
mod layout;

pub use friction::{Contact, FrictionSolution, FrictionStep, MAX_CONTACTS, SPINS};
pub use layout::{Layout, Wheel};

use glam::DVec2;
use rapier2d::prelude::{
    ColliderBuilder, MassProperties, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, Vector,
};

use super::terrain::Terrain;
use super::{POSITION_BOUND, Plant, PlantTruth, SPEED_BOUND, WheelState, YAW_RATE_BOUND};
use crate::robot::DiffDriveModel;
use crate::robot::{Command, Measurement};
use crate::scenario::{
    ObstacleConfig, RobotConfig, Scenario, TerrainConfig, WheelMode, WheelsConfig,
};

/// Wheel spin rates beyond this count as diverged [rad/s].
pub const SPIN_BOUND: f64 = 1e6;

/// The friction force of one wheel during the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelForce {
    /// Contact point, world frame [m].
    pub point: DVec2,
    /// Mean friction force on the chassis over the step, P_i / dt [N].
    pub force: DVec2,
    /// The friction circle's radius μ_i N_i [N].
    pub capacity: f64,
    /// Slip velocity s_i⁺ [m/s].
    pub slip: DVec2,
}

/// A robot on the rapier plant.
pub struct RapierPlant {
    world: PhysicsWorld,
    body: RigidBodyHandle,
    layout: Layout,
    terrain: Terrain,
    k_f: f64,
    dt: f64,
    wheels_mode: WheelsConfig,
    spins: [f64; SPINS],
    /// Unwrapped heading θ (rapier's angle is wrapped to (−π, π]).
    heading: f64,
    /// The controllers' nominal model, for the lumped-disturbance truth (D8); diff-drive only.
    nominal: Option<DiffDriveModel>,
    /// Measured z and applied torque at the previous sample, for (D8).
    previous: Option<(DVec2, DVec2)>,
    forces: Vec<WheelForce>,
}

fn v32(v: DVec2) -> Vector {
    Vector::new(v.x as f32, v.y as f32)
}

fn v64(v: Vector) -> DVec2 {
    DVec2::new(f64::from(v.x), f64::from(v.y))
}

impl RapierPlant {
    /// Builds the world of a validated scenario: the chassis at `initial.pose`, moving at
    /// `initial.v`, `initial.omega` with rolling wheels, and the obstacles as fixed colliders.
    pub fn new(s: &Scenario) -> Self {
        let g = s.terrain.g;
        let (layout, nominal) = match &s.robot {
            RobotConfig::DiffDrive(r) => (
                Layout::diff_drive(r, &s.disturbance, g),
                Some(DiffDriveModel::nominal(r)),
            ),
            RobotConfig::SkidSteer(r) => (Layout::skid_steer(r, g), None),
        };
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = s.dt as f32;
        // One solver pass per 1 ms step is plenty for the chassis against walls; rapier's
        // default of 4 substeps makes a step about 50 % slower.
        world.integration_parameters.num_solver_iterations = 1;
        let [x, y, theta] = s.initial.pose;
        let (v, omega) = (s.initial.v, s.initial.omega);
        let rotation = DVec2::from_angle(theta);
        let com_velocity = rotation.rotate(DVec2::new(v, 0.0) + omega * layout.com.perp());
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(x as f32, y as f32))
            .rotation(theta as f32)
            .linvel(v32(com_velocity))
            .angvel(omega as f32)
            .additional_mass_properties(MassProperties::new(
                v32(layout.com),
                layout.mass as f32,
                layout.inertia as f32,
            ))
            .can_sleep(false);
        let outline = layout.outline;
        let chassis = ColliderBuilder::cuboid(outline.half[0] as f32, outline.half[1] as f32)
            .translation(v32(DVec2::from(outline.center)))
            .density(0.0)
            .friction(0.3)
            .restitution(0.0);
        let (body, _) = world.insert(body, chassis);
        for obstacle in &s.obstacles {
            let collider = match obstacle {
                ObstacleConfig::Box {
                    center,
                    half_extents,
                    angle,
                } => ColliderBuilder::cuboid(half_extents[0] as f32, half_extents[1] as f32)
                    .translation(Vector::new(center[0] as f32, center[1] as f32))
                    .rotation(*angle as f32),
                ObstacleConfig::Circle { center, radius } => ColliderBuilder::ball(*radius as f32)
                    .translation(Vector::new(center[0] as f32, center[1] as f32)),
            };
            world.insert(RigidBodyBuilder::fixed(), collider.friction(0.3));
        }
        // Rolling wheels: each spin turns at the forward speed of its side over r.
        let mut spins = [0.0; SPINS];
        for w in &layout.wheels {
            spins[w.spin] = (v - omega * w.position.y) / layout.radius;
        }
        Self {
            world,
            body,
            k_f: s.terrain.k_f,
            terrain: Terrain::new(&s.terrain),
            dt: s.dt,
            wheels_mode: s.wheels.clone(),
            spins,
            heading: theta,
            nominal,
            previous: None,
            layout,
            forces: Vec::new(),
        }
    }

    /// The robot's layout (wheels, mass properties).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Friction force of each wheel during the last step.
    pub fn wheel_forces(&self) -> &[WheelForce] {
        &self.forces
    }

    /// Spin rates [right, left] [rad/s].
    pub fn spins(&self) -> [f64; SPINS] {
        self.spins
    }

    /// Pose of the body origin (the reference point) and its rotation.
    fn pose(&self) -> (DVec2, DVec2) {
        let body = &self.world.bodies[self.body];
        (v64(body.translation()), DVec2::from_angle(self.heading))
    }

    /// Body-frame [forward, lateral] velocity of the reference point and the yaw rate.
    fn body_velocity(&self) -> (DVec2, f64) {
        let body = &self.world.bodies[self.body];
        let (origin, rotation) = self.pose();
        let world = v64(body.velocity_at_point(v32(origin)));
        let local = DVec2::new(world.dot(rotation), world.dot(rotation.perp()));
        (local, f64::from(body.angvel()))
    }

    /// Spins held by the wheel mode at time `t`: `None` while the torques drive them.
    fn fixed_spins(&self, t: f64) -> Option<[f64; SPINS]> {
        let w = &self.wheels_mode;
        match w.mode {
            WheelMode::Torque => None,
            _ if t < w.from => None,
            WheelMode::Locked => Some([0.0; SPINS]),
            WheelMode::Prescribed => Some(w.rates),
        }
    }

    fn torque(&self, command: &Command) -> DVec2 {
        match command {
            Command::Torque(tau) => DVec2::from(*tau).clamp(
                DVec2::splat(-self.layout.tau_max),
                DVec2::splat(self.layout.tau_max),
            ),
            Command::Velocity(_) => {
                debug_assert!(false, "a servo turns velocity commands into torques");
                DVec2::ZERO
            }
        }
    }
}

impl Plant for RapierPlant {
    fn measure(&self, t: f64) -> Measurement {
        let (origin, _) = self.pose();
        let (velocity, omega) = self.body_velocity();
        Measurement {
            t,
            pose: [origin.x, origin.y, self.heading],
            v: velocity.x,
            omega,
            wheel_rates: self.spins,
        }
    }

    fn truth(&self, _t: f64, command: &Command) -> PlantTruth {
        let (velocity, omega) = self.body_velocity();
        let z = DVec2::new(velocity.x, omega);
        // (D8): f = ż − (B τ_applied + g(z)), ż by backward difference over the last step.
        let lumped = match (&self.nominal, self.previous) {
            (Some(model), Some((z_prev, tau_prev))) => {
                let z_dot = (z - z_prev) / self.dt;
                Some((z_dot - (model.input * tau_prev + model.coupling(z_prev))).to_array())
            }
            _ => None,
        };
        // (D7): ζ_i = w_i − v_body(p_i)_x / r
        let mut slips = [None; 4];
        for (slot, w) in slips.iter_mut().zip(&self.layout.wheels) {
            let rolling = (velocity.x - omega * w.position.y) / self.layout.radius;
            *slot = Some(self.spins[w.spin] - rolling);
        }
        PlantTruth {
            v_lat: velocity.y,
            applied_torque: Some(self.torque(command).to_array()),
            lumped_disturbance: lumped,
            slips,
        }
    }

    fn step(&mut self, t: f64, dt: f64, command: &Command) {
        let tau = self.torque(command);
        let (velocity, omega) = self.body_velocity();
        self.previous = Some((DVec2::new(velocity.x, omega), tau));
        let layout = &self.layout;
        let (origin, rotation) = self.pose();
        let body = &self.world.bodies[self.body];
        let com = v64(body.center_of_mass());
        let fixed = self.fixed_spins(t);
        let mut contacts = [Contact {
            offset: DVec2::ZERO,
            forward: rotation,
            radius: layout.radius,
            spin: 0,
            capacity: 0.0,
        }; MAX_CONTACTS];
        let mut points = [DVec2::ZERO; MAX_CONTACTS];
        for (i, w) in layout.wheels.iter().enumerate() {
            let point = origin + rotation.rotate(w.position);
            points[i] = point;
            let mu = self.terrain.mu_at(point.to_array(), t) * w.mu_factor;
            contacts[i].offset = point - com;
            contacts[i].spin = w.spin;
            contacts[i].capacity = mu * w.normal;
        }
        let contacts = &contacts[..layout.wheels.len()];
        // (D9): u* = u_n + dt M⁻¹ [0, 0, 0, τ_j − β w_j]
        let spin_star: [f64; SPINS] = match fixed {
            Some(rates) => rates,
            None => std::array::from_fn(|j| {
                self.spins[j] + dt * (tau[j] - layout.beta * self.spins[j]) / layout.spin_inertia[j]
            }),
        };
        let linvel = v64(body.linvel());
        let u_star = [
            linvel.x,
            linvel.y,
            f64::from(body.angvel()),
            spin_star[0],
            spin_star[1],
        ];
        let problem = FrictionStep {
            mass: layout.mass,
            inertia: layout.inertia,
            spin_inertia: layout.spin_inertia,
            free: [fixed.is_none(); SPINS],
            k_f: self.k_f,
            dt,
            contacts,
        };
        let guess = [
            u_star[0],
            u_star[1],
            u_star[2],
            self.spins[0],
            self.spins[1],
        ];
        let solution = problem.solve(u_star, guess);
        // (D11): impulses on the chassis at the contact points, and the spins' reaction.
        let body = &mut self.world.bodies[self.body];
        let mut spins = spin_star;
        self.forces.clear();
        for (i, c) in contacts.iter().enumerate() {
            let impulse = solution.impulses[i];
            body.apply_impulse_at_point(v32(impulse), v32(points[i]), true);
            if fixed.is_none() {
                spins[c.spin] -= c.radius * c.forward.dot(impulse) / layout.spin_inertia[c.spin];
            }
            self.forces.push(WheelForce {
                point: points[i],
                force: impulse / dt,
                capacity: c.capacity,
                slip: solution.slips[i],
            });
        }
        self.spins = spins;
        let before = f64::from(self.world.bodies[self.body].rotation().angle());
        self.world.step();
        let after = f64::from(self.world.bodies[self.body].rotation().angle());
        let turn = (after - before + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        self.heading += turn;
    }

    fn state_bounds(&self) -> Vec<(&'static str, f64, f64)> {
        let m = self.measure(0.0);
        let (velocity, _) = self.body_velocity();
        vec![
            ("x", m.pose[0], POSITION_BOUND),
            ("y", m.pose[1], POSITION_BOUND),
            ("theta", m.pose[2], POSITION_BOUND),
            ("v", m.v, SPEED_BOUND),
            ("v_lat", velocity.y, SPEED_BOUND),
            ("omega", m.omega, YAW_RATE_BOUND),
            ("wheel_rate_right", self.spins[0], SPIN_BOUND),
            ("wheel_rate_left", self.spins[1], SPIN_BOUND),
        ]
    }

    fn set_terrain(&mut self, terrain: &TerrainConfig) {
        self.terrain = Terrain::new(terrain);
        self.k_f = terrain.k_f;
    }

    fn wheels(&self) -> Vec<WheelState> {
        let truth = self.truth(0.0, &Command::Torque([0.0, 0.0]));
        self.layout
            .wheels
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let force = self.forces.get(i);
                WheelState {
                    position: w.position.to_array(),
                    slip: truth.slips[i].unwrap_or(0.0),
                    force: force.map(|f| f.force.to_array()),
                    capacity: force.map(|f| f.capacity),
                }
            })
            .collect()
    }
}
