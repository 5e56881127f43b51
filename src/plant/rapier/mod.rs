//! The rapier plant (docs/model.md D): the chassis is a rapier2d rigid body (f64 build) in a
//! top-down world, and every wheel-ground contact is an implicit regularised Coulomb friction
//! impulse computed here, under the law `terrain.law` names ((D4) or the slip law of K).
//! Skidding and slipping come out of the physics. The drive train of docs/model.md H.1–H.3 sits
//! between the command and the wheels: the motor envelope and its lag, rolling resistance, a
//! placed caster and a tilted ground.

mod coast;
mod drive;
mod friction;
pub mod law;
mod layout;

use crate::math;
use coast::{Clearance, coast};
use drive::Drive;
pub use drive::Motors;
pub use friction::{
    Contact, ContactLaw, FrictionSolution, FrictionStep, MAX_CONTACTS, ROLLING_SPIN, SPINS,
};
use law::{ContactMotion, FrictionLaw, SmoothCoulomb, TanhLaw};
pub use layout::{Layout, Wheel};

use glam::DVec2;
use rapier2d_f64::prelude::{
    ColliderBuilder, MassProperties, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, Vector,
};

use super::terrain::Terrain;
use super::{
    POSITION_BOUND, Plant, PlantTruth, SPEED_BOUND, SolverReport, WheelState, YAW_RATE_BOUND,
    first_beyond,
};
use crate::robot::DiffDriveModel;
use crate::robot::{Command, TrueState};
use crate::scenario::{
    ObstacleConfig, RobotConfig, Scenario, Surface, TerrainConfig, WheelMode, WheelsConfig,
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
    /// Friction coefficient under the wheel μ_i (D2).
    pub mu: f64,
    /// The coefficient the step's law worked under, μ_c,i (N5): μ_i except past a peak.
    pub mu_cap: f64,
    /// The surface under the wheel (N1).
    pub surface: Surface,
    /// The reference speed V_i of (K1) at the start of the step [m/s].
    pub reference_speed: f64,
    /// σ_i = s_i⁺ / V_i (K2) in the wheel's axes of the solve: x = −κ, y = tan α.
    pub slip_ratios: DVec2,
}

/// The ground plane's tilt (H5): the in-plane pull of gravity and the factor on normal loads.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Slope {
    /// g sin α along the downhill direction ψ [m/s²].
    pull: DVec2,
    /// cos α.
    load_factor: f64,
}

impl Slope {
    fn of(t: &TerrainConfig) -> Self {
        let (sin, cos) = math::sin_cos(t.slope_angle);
        Self {
            pull: t.g * sin * DVec2::from_angle(t.slope_direction),
            load_factor: cos,
        }
    }
}

/// The contacts of one step (the wheels, and a placed caster) with their world points and
/// their motion at the step's start.
#[derive(Debug, Clone, Copy)]
struct Contacts {
    list: [Contact<SmoothCoulomb>; MAX_CONTACTS],
    points: [DVec2; MAX_CONTACTS],
    motions: [ContactMotion; MAX_CONTACTS],
    len: usize,
}

impl Default for Contacts {
    fn default() -> Self {
        let none = Contact {
            offset: DVec2::ZERO,
            forward: DVec2::X,
            radius: 0.0,
            spin: 0,
            law: SmoothCoulomb {
                capacity: 0.0,
                k: 1.0,
            },
        };
        let still = ContactMotion {
            ground: DVec2::ZERO,
            forward: DVec2::X,
            rim: 0.0,
            capacity: 0.0,
            mu: 0.0,
            surface: Surface::NONE,
        };
        Self {
            list: [none; MAX_CONTACTS],
            points: [DVec2::ZERO; MAX_CONTACTS],
            motions: [still; MAX_CONTACTS],
            len: 0,
        }
    }
}

impl Contacts {
    /// Adds a contact at world `point` moving as `motion`; a layout has at most
    /// [`MAX_CONTACTS`] (four wheels, or two and a caster).
    fn push(&mut self, contact: Contact<SmoothCoulomb>, point: DVec2, motion: ContactMotion) {
        self.list[self.len] = contact;
        self.points[self.len] = point;
        self.motions[self.len] = motion;
        self.len += 1;
    }

    fn contacts(&self) -> &[Contact<SmoothCoulomb>] {
        &self.list[..self.len]
    }
}

/// A robot on the rapier plant.
#[derive(Clone)]
pub struct RapierPlant {
    world: World,
    body: RigidBodyHandle,
    layout: Layout,
    terrain: Terrain,
    slope: Slope,
    /// The wheels' law (`terrain.law`).
    law: Box<dyn FrictionLaw>,
    /// A placed caster's law: (D4) with (H3b) under either wheel law (H4).
    caster_law: TanhLaw,
    /// v_eps of (K1), for the slip ratios of the telemetry (K8) [m/s].
    v_eps: f64,
    dt: f64,
    wheels_mode: WheelsConfig,
    /// The ground speeds v_px of the last step a slip was held in, for (N9)'s prediction.
    held_ground_speeds: Option<[f64; SPINS]>,
    /// v_static of (N4), the floor of (N9)'s driving speed [m/s].
    v_static: f64,
    motors: Motors,
    spins: [f64; SPINS],
    /// The chassis's heading now.
    heading: Heading,
    /// The heading the last friction solve worked in: the frame its velocity u⁺ belongs to.
    solve_heading: Heading,
    /// Whether a step may move the chassis without rapier's pipeline (D.5).
    clearance: Clearance,
    /// Steps coast where they are clear; the tests turn it off to compare against rapier's
    /// pipeline.
    #[cfg(test)]
    coasting: bool,
    /// The controllers' nominal model, for the lumped-disturbance truth (D8), (O3).
    nominal: Option<DiffDriveModel>,
    /// Measured z and applied torque at the previous sample, for (D8).
    previous: Option<(DVec2, DVec2)>,
    forces: Vec<WheelForce>,
    solver: SolverReport,
}

/// An unwrapped heading θ with its rotation, and rapier's wrapped angle of the same
/// orientation: each is read several times a step, and computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Heading {
    /// θ, unwrapped [rad].
    angle: f64,
    /// (cos θ, sin θ).
    rotation: DVec2,
    /// Rapier's angle of the body's rotation, wrapped to (−π, π] [rad].
    wrapped: f64,
}

impl Heading {
    fn new(angle: f64, wrapped: f64) -> Self {
        Self {
            angle,
            rotation: DVec2::from_angle(angle),
            wrapped,
        }
    }

    /// The heading after the body turned to rapier's `wrapped` angle, by less than π.
    fn turned_to(self, wrapped: f64) -> Self {
        let turn = (wrapped - self.wrapped + std::f64::consts::PI)
            .rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        Self::new(self.angle + turn, wrapped)
    }
}

/// Rapier's world, with a copy that takes its state (bodies, colliders, islands, the broad and
/// narrow phases with their contact impulses) and starts fresh pipelines, which are workspace.
struct World(PhysicsWorld);

impl Clone for World {
    fn clone(&self) -> Self {
        let w = &self.0;
        Self(PhysicsWorld {
            gravity: w.gravity,
            integration_parameters: w.integration_parameters,
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
            ccd_solver: w.ccd_solver.clone(),
            ..PhysicsWorld::new()
        })
    }
}

impl std::ops::Deref for World {
    type Target = PhysicsWorld;
    fn deref(&self) -> &PhysicsWorld {
        &self.0
    }
}

impl std::ops::DerefMut for World {
    fn deref_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.0
    }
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
            RobotConfig::SkidSteer(r) => (
                Layout::skid_steer(r, &s.disturbance, g),
                Some(DiffDriveModel::of_scenario(s)),
            ),
        };
        let mut world = World(PhysicsWorld::new());
        // Gravity's in-plane pull on a slope is an impulse of this plant's (H5), so that the
        // friction solve sees it.
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = s.dt;
        // One solver pass per 1 ms step is plenty for the chassis against walls; rapier's
        // default of 4 substeps makes a step about 50 % slower.
        world.integration_parameters.num_solver_iterations = 1;
        let [x, y, theta] = s.initial.pose;
        let (v, omega) = (s.initial.v, s.initial.omega);
        let rotation = DVec2::from_angle(theta);
        let com_velocity = rotation.rotate(DVec2::new(v, 0.0) + omega * layout.com.perp());
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(x, y))
            .rotation(theta)
            .linvel(com_velocity)
            .angvel(omega)
            .additional_mass_properties(MassProperties::new(
                layout.com,
                layout.mass,
                layout.inertia,
            ))
            .can_sleep(false);
        let outline = layout.outline;
        let chassis = ColliderBuilder::cuboid(outline.half[0], outline.half[1])
            .translation(DVec2::from(outline.center))
            .density(0.0)
            .friction(0.3)
            .restitution(0.0);
        let (body, _) = world.insert(body, chassis);
        // A new body has the collider's centre as its centre of mass and no mass until rapier's
        // first step; the first friction impulse must see the true ones.
        let w = &mut world.0;
        w.bodies[body].recompute_mass_properties_from_colliders(&w.colliders);
        let heading = Heading::new(theta, w.bodies[body].rotation().angle());
        for obstacle in &s.obstacles {
            let collider = match obstacle {
                ObstacleConfig::Box {
                    center,
                    half_extents,
                    angle,
                } => ColliderBuilder::cuboid(half_extents[0], half_extents[1])
                    .translation(DVec2::from(*center))
                    .rotation(*angle),
                ObstacleConfig::Circle { center, radius } => {
                    ColliderBuilder::ball(*radius).translation(DVec2::from(*center))
                }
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
            law: law::of(&s.terrain),
            caster_law: law::caster(&s.terrain),
            v_eps: s.terrain.v_eps,
            terrain: Terrain::new(&s.terrain),
            slope: Slope::of(&s.terrain),
            dt: s.dt,
            wheels_mode: s.wheels.clone(),
            held_ground_speeds: None,
            v_static: s.terrain.v_static,
            motors: Motors::new(&layout, s.dt),
            spins,
            heading,
            solve_heading: heading,
            clearance: Clearance::new(&layout.outline, &s.obstacles),
            #[cfg(test)]
            coasting: true,
            nominal,
            previous: None,
            layout,
            forces: Vec::new(),
            solver: SolverReport::default(),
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

    /// Linear momentum of the chassis, m v_com, world frame [kg m/s].
    pub fn momentum(&self) -> DVec2 {
        self.layout.mass * self.world.bodies[self.body].linvel()
    }

    /// Spin rates [right, left] [rad/s].
    pub fn spins(&self) -> [f64; SPINS] {
        self.spins
    }

    /// Pose of the body origin (the reference point) and its rotation.
    fn pose(&self) -> (DVec2, DVec2) {
        let body = &self.world.bodies[self.body];
        (body.translation(), self.heading.rotation)
    }

    /// Body-frame [forward, lateral] velocity of the reference point and the yaw rate.
    ///
    /// The velocity is the implicit step's u⁺ (D10), solved in the body frame at the step's
    /// start; it is read in that same frame. Read in the frame a step later, after the chassis
    /// turned by ω dt, its forward velocity would leak into the lateral one (v_lat off by
    /// −v ω dt, x_ICR by +v dt).
    fn body_velocity(&self) -> (DVec2, f64) {
        let body = &self.world.bodies[self.body];
        let (origin, _) = self.pose();
        let rotation = self.solve_heading.rotation;
        let world = body.velocity_at_point(origin);
        let local = DVec2::new(world.dot(rotation), world.dot(rotation.perp()));
        (local, body.angvel())
    }

    /// Spins held by the wheel mode at time `t`: `None` while the torques drive them.
    fn fixed_spins(&self, t: f64) -> Option<[f64; SPINS]> {
        let w = &self.wheels_mode;
        match w.mode {
            WheelMode::Torque => None,
            _ if t < w.from => None,
            WheelMode::Locked => Some([0.0; SPINS]),
            WheelMode::Prescribed => Some(w.rates),
            WheelMode::Slip => Some(self.slip_holding_spins()),
        }
    }

    /// Each spin state's ground speed along the rolling direction now, v_px: the mean over the
    /// wheels it turns [m/s].
    fn ground_speeds(&self) -> [f64; SPINS] {
        let (origin, rotation) = self.pose();
        let body = &self.world.bodies[self.body];
        let (mut sum, mut count) = ([0.0f64; SPINS], [0.0f64; SPINS]);
        for w in &self.layout.wheels {
            let point = origin + rotation.rotate(w.position);
            sum[w.spin] += body.velocity_at_point(point).dot(rotation);
            count[w.spin] += 1.0;
        }
        std::array::from_fn(|j| sum[j] / count[j].max(1.0))
    }

    /// (N9): the spins that give each side the slip ratio κ of `wheels.slip_ratio` if the ground
    /// speed changes as in the last step: braking r w = max(v̂ + κ v, 0), driving
    /// r w = b / (1 − κ) − (b − v̂), b = max(v̂, v_static), with v̂ = 2 v_n − v_(n−1).
    fn slip_holding_spins(&self) -> [f64; SPINS] {
        let now = self.ground_speeds();
        let before = self.held_ground_speeds.unwrap_or(now);
        let v_static = self.v_static;
        std::array::from_fn(|j| {
            let kappa = self.wheels_mode.slip_ratio[j];
            let (v, predicted) = (now[j], 2.0 * now[j] - before[j]);
            let rim = if kappa < 0.0 {
                (predicted + kappa * v).max(0.0)
            } else {
                let b = predicted.max(v_static);
                b / (1.0 - kappa) - (b - predicted)
            };
            rim / self.layout.radius
        })
    }

    fn commanded(command: &Command) -> [f64; SPINS] {
        match command {
            Command::Torque(tau) => *tau,
            Command::Velocity(_) => {
                debug_assert!(false, "a servo turns velocity commands into torques");
                [0.0; SPINS]
            }
        }
    }

    /// The wheel contacts (and a placed caster) at the start of a step at time `t`, with their
    /// world points: capacity μ_i N_i cos α (D2), (H5), and each one's law over the step,
    /// frozen from its motion now (K5). On the stack: this runs every step.
    fn contacts(&self, t: f64) -> Contacts {
        let layout = &self.layout;
        let (origin, rotation) = self.pose();
        let body = &self.world.bodies[self.body];
        let com = body.center_of_mass();
        let load = self.slope.load_factor;
        // (N4): a held spin enters with the rate the step holds it at.
        let spins = self.fixed_spins(t).unwrap_or(self.spins);
        let mut out = Contacts::default();
        for w in &layout.wheels {
            let point = origin + rotation.rotate(w.position);
            let surface = self
                .terrain
                .surface_at(point.to_array(), t)
                .scaled(w.mu_factor);
            let mu = surface.mu_peak;
            let motion = ContactMotion {
                ground: body.velocity_at_point(point),
                forward: rotation,
                rim: layout.radius * spins[w.spin],
                capacity: mu * w.normal * load,
                mu,
                surface,
            };
            let contact = Contact {
                offset: point - com,
                forward: rotation,
                radius: layout.radius,
                spin: w.spin,
                law: self.law.freeze(&motion),
            };
            out.push(contact, point, motion);
        }
        // (H4): the caster swivels, so its rolling resistance C_rr N_c opposes its point's motion
        // in any direction: a contact of that capacity with no spin.
        if let Some((at, normal)) = layout.caster {
            let point = origin + rotation.rotate(at);
            let motion = ContactMotion {
                ground: body.velocity_at_point(point),
                forward: rotation,
                rim: 0.0,
                capacity: layout.drive.rolling_resistance * normal * load,
                mu: 0.0,
                surface: Surface::NONE,
            };
            let contact = Contact {
                offset: point - com,
                forward: rotation,
                radius: 0.0,
                spin: 0,
                law: self.caster_law.freeze(&motion),
            };
            out.push(contact, point, motion);
        }
        out
    }

    /// Moves rapier's world one step: the chassis coasts where no obstacle is near (D.5), and
    /// rapier's pipeline runs otherwise.
    fn advance_world(&mut self) {
        let body = &self.world.bodies[self.body];
        let (origin, _) = self.pose();
        #[cfg(test)]
        let may_coast = self.coasting;
        #[cfg(not(test))]
        let may_coast = true;
        let clear = may_coast
            && self.clearance.is_clear(
                origin,
                body.linvel().length(),
                body.angvel(),
                self.world.integration_parameters.dt,
            );
        if clear {
            let w = &mut self.world.0;
            coast(&mut w.bodies[self.body], &w.integration_parameters);
        } else {
            self.world.step();
        }
    }

    /// Applies half of each (linear, angular about the centre of mass) impulse to the chassis;
    /// the arms are those at the start of the step, so both halves add up to (D11).
    fn apply_halves(&mut self, impulses: &[(DVec2, f64)]) {
        let body = &mut self.world.bodies[self.body];
        for &(linear, angular) in impulses {
            body.apply_impulse(0.5 * linear, true);
            body.apply_torque_impulse(0.5 * angular, true);
        }
    }

    /// Rolling-resistance torque amplitude of each spin state, C_rr Σ N_i r cos α (H3).
    fn rolling(&self) -> [f64; SPINS] {
        let layout = &self.layout;
        let mut rolling = [0.0; SPINS];
        for w in &layout.wheels {
            rolling[w.spin] +=
                layout.drive.rolling_resistance * w.normal * self.slope.load_factor * layout.radius;
        }
        rolling
    }

    /// Wheel slip rates ζ_i = w_i − v_body(p_i)_x / r now (D7).
    fn slips(&self) -> [Option<f64>; 4] {
        let (velocity, omega) = self.body_velocity();
        let mut slips = [None; 4];
        for (slot, w) in slips.iter_mut().zip(&self.layout.wheels) {
            let rolling = (velocity.x - omega * w.position.y) / self.layout.radius;
            *slot = Some(self.spins[w.spin] - rolling);
        }
        slips
    }

    /// The truth at the start of a step, from the step's own `drive` and contacts.
    fn truth(&self, drive: &Drive, contacts: &Contacts) -> PlantTruth {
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
        let mut wheel_rates = [None; 4];
        let mut mu = [None; 4];
        let mut slip_ratio = [None; 4];
        let mut tan_alpha = [None; 4];
        let mut mu_caps = [None; 4];
        for (i, w) in self.layout.wheels.iter().enumerate() {
            let motion = &contacts.motions[i];
            wheel_rates[i] = Some(self.spins[w.spin]);
            mu[i] = Some(motion.mu);
            mu_caps[i] = Some(mu_cap(&contacts.list[i], motion));
            // (K8): κ = −σ_x, tan α = σ_y. The slip now is the last solve's s⁺ in that solve's
            // axes, the slip its law acted on (read in the axes a step later it would be off by
            // ω dt, as v_lat would); before the first step, the state's own.
            let sigma = self
                .forces
                .get(i)
                .map_or_else(|| motion.slip_ratios(self.v_eps), |f| f.slip_ratios);
            slip_ratio[i] = Some(-sigma.x);
            tan_alpha[i] = Some(sigma.y);
        }
        PlantTruth {
            applied_torque: Some(drive.applied),
            torque_limited: Some(drive.limited),
            lumped_disturbance: lumped,
            slips: self.slips(),
            wheel_rates,
            mu,
            slip_ratio,
            tan_alpha,
            mu_cap: mu_caps,
        }
    }
}

/// μ_c of a contact's law over the step (N5): μ × (the frozen capacity / μN), μ itself unless a
/// peak fell.
fn mu_cap(contact: &Contact<SmoothCoulomb>, motion: &ContactMotion) -> f64 {
    if contact.law.capacity == motion.capacity {
        motion.mu
    } else {
        motion.mu * (contact.law.capacity / motion.capacity)
    }
}

impl Plant for RapierPlant {
    fn boxed_clone(&self) -> Box<dyn Plant> {
        Box::new(self.clone())
    }

    fn state(&self, _t: f64) -> TrueState {
        let (origin, _) = self.pose();
        let (velocity, omega) = self.body_velocity();
        TrueState {
            pose: [origin.x, origin.y, self.heading.angle],
            v: velocity.x,
            v_lat: velocity.y,
            omega,
            spins: self.spins,
        }
    }

    fn step(&mut self, t: f64, dt: f64, command: &Command) -> PlantTruth {
        let drive = self.motors.apply(Self::commanded(command), self.spins);
        let tau = drive.applied;
        let found = self.contacts(t);
        // The truth at t, before this step changes what it reads.
        let truth = self.truth(&drive, &found);
        let (velocity, omega) = self.body_velocity();
        self.previous = Some((DVec2::new(velocity.x, omega), DVec2::from(tau)));
        let fixed = self.fixed_spins(t);
        if fixed.is_some() && self.wheels_mode.mode == WheelMode::Slip {
            self.held_ground_speeds = Some(self.ground_speeds());
        }
        let contacts = found.contacts();
        let layout = &self.layout;
        // (D9): u* = u_n + dt M⁻¹ [m g sin α ψ̂ (H5), 0, τ_j − β w_j]
        let spin_star: [f64; SPINS] = match fixed {
            Some(rates) => rates,
            None => std::array::from_fn(|j| {
                self.spins[j] + dt * (tau[j] - layout.beta * self.spins[j]) / layout.spin_inertia[j]
            }),
        };
        let body = &self.world.bodies[self.body];
        let linvel = body.linvel() + dt * self.slope.pull;
        let u_star = [
            linvel.x,
            linvel.y,
            body.angvel(),
            spin_star[0],
            spin_star[1],
        ];
        let problem = FrictionStep {
            mass: layout.mass,
            inertia: layout.inertia,
            spin_inertia: layout.spin_inertia,
            free: [fixed.is_none(); SPINS],
            rolling: self.rolling(),
            dt,
            contacts,
        };
        // Warm start from the last step's velocities (D10).
        let guess = [
            u_star[0],
            u_star[1],
            u_star[2],
            self.spins[0],
            self.spins[1],
        ];
        let solution = problem.solve(u_star, guess);
        self.solver.record(solution.iterations);
        if !solution.converged {
            self.solver.record_failure(t, solution.iterations);
        }
        // (D11): impulses on the chassis at the contact points, and the spins' reaction. Half of
        // each acts before rapier integrates the pose and half after, so that the pose moves with
        // the mean velocity over the step (exact for a constant deceleration: a brake stops after
        // v0²/(2μg), not v0·dt/2 short of it), while the velocity is the backward-Euler u⁺.
        // [linear, angular about the centre of mass]: gravity's pull (H5), then each contact's.
        let mut impulses = [(DVec2::ZERO, 0.0); MAX_CONTACTS + 1];
        impulses[0] = (layout.mass * dt * self.slope.pull, 0.0);
        let mut spins = spin_star;
        self.forces.clear();
        for (i, c) in contacts.iter().enumerate() {
            let impulse = solution.impulses[i];
            let (point, motion) = (found.points[i], &found.motions[i]);
            impulses[i + 1] = (impulse, c.offset.perp_dot(impulse));
            if fixed.is_none() {
                spins[c.spin] -= c.radius * c.forward.dot(impulse) / layout.spin_inertia[c.spin];
            }
            if i < layout.wheels.len() {
                let slip = solution.slips[i];
                let reference_speed = motion.reference_speed(self.v_eps);
                let mu_cap = mu_cap(c, motion);
                self.forces.push(WheelForce {
                    point,
                    force: impulse / dt,
                    capacity: motion.capacity,
                    slip,
                    mu: motion.mu,
                    mu_cap,
                    surface: motion.surface,
                    reference_speed,
                    slip_ratios: DVec2::new(slip.dot(c.forward), slip.dot(c.forward.perp()))
                        / reference_speed,
                });
            }
        }
        for (spin, (impulse, inertia)) in spins.iter_mut().zip(
            solution
                .rolling_impulses
                .iter()
                .zip(layout.spin_inertia.iter()),
        ) {
            *spin += impulse / inertia;
        }
        self.spins = spins;
        let impulses = &impulses[..=contacts.len()];
        self.apply_halves(impulses);
        self.advance_world();
        self.apply_halves(impulses);
        let after = self.world.bodies[self.body].rotation().angle();
        self.solve_heading = self.heading;
        self.heading = self.heading.turned_to(after);
        truth
    }

    fn beyond_bounds(&self) -> Option<(&'static str, f64, f64)> {
        let s = self.state(0.0);
        first_beyond([
            ("x", s.pose[0], POSITION_BOUND),
            ("y", s.pose[1], POSITION_BOUND),
            ("theta", s.pose[2], POSITION_BOUND),
            ("v", s.v, SPEED_BOUND),
            ("v_lat", s.v_lat, SPEED_BOUND),
            ("omega", s.omega, YAW_RATE_BOUND),
            ("wheel_rate_right", self.spins[0], SPIN_BOUND),
            ("wheel_rate_left", self.spins[1], SPIN_BOUND),
        ])
    }

    fn set_terrain(&mut self, terrain: &TerrainConfig) {
        self.terrain = Terrain::new(terrain);
        self.slope = Slope::of(terrain);
        self.law = law::of(terrain);
        self.caster_law = law::caster(terrain);
        self.v_eps = terrain.v_eps;
        self.v_static = terrain.v_static;
    }

    fn wheels(&self) -> Vec<WheelState> {
        let slips = self.slips();
        self.layout
            .wheels
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let force = self.forces.get(i);
                WheelState {
                    position: w.position.to_array(),
                    slip: slips[i].unwrap_or(0.0),
                    force: force.map(|f| f.force.to_array()),
                    capacity: force.map(|f| f.capacity),
                    slip_velocity: force.map(|f| f.slip.to_array()),
                    reference_speed: force.map(|f| f.reference_speed),
                    mu: force.map(|f| f.mu),
                    mu_cap: force.map(|f| f.mu_cap),
                    surface: force.map(|f| f.surface),
                    at_free_speed: self.motors.at_free_speed(self.spins[w.spin]),
                }
            })
            .collect()
    }

    fn solver_report(&self) -> SolverReport {
        self.solver
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{self, BUILTIN, PlantKind};

    /// The bits of what a step leaves: rapier's pose and velocity of the body, the heading and
    /// the spins.
    fn bits(p: &RapierPlant) -> Vec<u64> {
        let body = &p.world.bodies[p.body];
        let pose = body.position();
        [
            pose.translation.x,
            pose.translation.y,
            pose.rotation.re,
            pose.rotation.im,
            body.linvel().x,
            body.linvel().y,
            body.angvel(),
            body.center_of_mass().x,
            body.center_of_mass().y,
            p.heading.angle,
            p.spins[0],
            p.spins[1],
        ]
        .map(f64::to_bits)
        .to_vec()
    }

    /// Steps `s` twice under the same torques, coasting where clear and always through rapier's
    /// pipeline, asserts both give the same bits at every step, and returns the steps that
    /// coasted.
    fn coasted_steps(s: &Scenario, steps: usize, torque: impl Fn(usize) -> [f64; SPINS]) -> usize {
        let mut coasting = RapierPlant::new(s);
        let mut piped = RapierPlant::new(s);
        piped.coasting = false;
        let mut coasted = 0;
        for n in 0..steps {
            let t = n as f64 * s.dt;
            let body = &coasting.world.bodies[coasting.body];
            let clear = coasting.clearance.is_clear(
                coasting.pose().0,
                body.linvel().length(),
                body.angvel(),
                s.dt,
            );
            coasted += usize::from(clear);
            let command = Command::Torque(torque(n));
            coasting.step(t, s.dt, &command);
            piped.step(t, s.dt, &command);
            assert_eq!(
                bits(&coasting),
                bits(&piped),
                "{}: step {n} (coasted: {clear})",
                s.name
            );
        }
        coasted
    }

    /// A torque pair that wanders over ±`amplitude` N m, the same for a given step.
    fn wandering(amplitude: f64) -> impl Fn(usize) -> [f64; SPINS] {
        move |n| {
            let t = n as f64 * 1e-3;
            [
                amplitude * (1.3 * t).sin() + 0.3 * amplitude * (17.0 * t).cos(),
                amplitude * (0.7 * t + 1.0).sin() - 0.2 * amplitude * (23.0 * t).sin(),
            ]
        }
    }

    #[test]
    fn a_coasting_step_is_rapiers_step_bit_for_bit() {
        let mut tried = 0;
        for (name, _) in BUILTIN {
            let Ok(s) = scenario::load(name, &[]) else {
                continue;
            };
            if s.plant.kind != PlantKind::Rapier {
                continue;
            }
            assert!(
                s.obstacles.is_empty(),
                "{name} has obstacles: pick another set"
            );
            let steps = coasted_steps(&s, 1500, wandering(2.0));
            assert_eq!(steps, 1500, "{name}: with no obstacle every step coasts");
            tried += 1;
        }
        assert!(
            tried >= 10,
            "only {tried} built-in scenarios are on the rapier plant"
        );
    }

    #[test]
    fn near_a_wall_rapiers_pipeline_runs_and_the_run_stays_at_round_off() {
        // Full torque at a wall whose face is at x = 1.5 m, then back off: the chassis coasts,
        // meets the wall in rapier's pipeline, and coasts again once clear. Rapier's narrow
        // phase keeps solver bookkeeping of its own across steps, so once a contact pushes, a
        // run that coasted before it differs from one that never did at round-off.
        let s = scenario::load(
            "brake_test",
            &[
                "wheels.mode=torque".into(),
                "initial.v=0".into(),
                "obstacles=[{shape = \"box\", center = [2.0, 0.0], half_extents = [0.5, 5.0]}]"
                    .into(),
            ],
        )
        .unwrap();
        let mut coasting = RapierPlant::new(&s);
        let mut piped = RapierPlant::new(&s);
        piped.coasting = false;
        let (mut coasted, mut touched, mut gap) = ([0, 0], false, 0.0f64);
        for n in 0..5000 {
            let t = n as f64 * s.dt;
            let body = &coasting.world.bodies[coasting.body];
            let (speed, yaw_rate) = (body.linvel().length(), body.angvel());
            if coasting
                .clearance
                .is_clear(coasting.pose().0, speed, yaw_rate, s.dt)
            {
                coasted[usize::from(touched)] += 1;
            }
            let command = Command::Torque(if n < 2500 { [3.0, 3.0] } else { [-3.0, -2.6] });
            coasting.step(t, s.dt, &command);
            piped.step(t, s.dt, &command);
            touched |= piped.state(t).pose[0] > 1.3;
            if !touched {
                assert_eq!(bits(&coasting), bits(&piped), "step {n}, before the wall");
            }
            let (a, b) = (coasting.state(t).pose, piped.state(t).pose);
            gap = gap.max((a[0] - b[0]).abs().max((a[1] - b[1]).abs()));
        }
        assert!(touched, "the chassis reached the wall");
        assert!(
            coasted[0] > 500 && coasted[1] > 500,
            "coasted {coasted:?} steps before and after"
        );
        // Measured: 3.9e-8 m.
        assert!(gap < 2e-7, "the runs are {gap} m apart");
    }
}
