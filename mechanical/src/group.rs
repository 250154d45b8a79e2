//! Groups of particles and the drivers of rigid ones (walls, tools).
//!
//! A rigid group moves as one body: a [`Driver`] sets its velocity at each
//! half kick from the force the other particles exert on it; a group that
//! turns about its centre is kicked by `solver/turning.rs`.
//! The work a driver does is booked so that the energy balance closes. A
//! [`Ramp`] multiplies the imposed velocity or force by f(t).

use crate::Vec3;
use crate::ramp::Ramp;
use crate::setup::Motion;
use std::fmt::Debug;

/// The ramp's factor at a half kick: `now`, at the kick's time, and
/// `drift`, at the middle of the drift that follows it (the first half kick
/// of a step; at the second, the step's end, both are f(t)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampAt {
    pub now: f64,
    pub drift: f64,
}

impl RampAt {
    pub const NONE: RampAt = RampAt {
        now: 1.0,
        drift: 1.0,
    };
}

/// Sets the velocity of a rigid group at a half kick of velocity Verlet.
pub trait Driver: Send + Sync + Debug {
    /// `force` is the contact and bond force on the group, plus M g when
    /// [`Driver::feels_gravity`]; `mass` the group's total mass; `ramp` the
    /// factor of the imposed value.
    fn kick(&self, velocity: &mut Vec3, force: &Vec3, mass: f64, half_dt: f64, ramp: RampAt);
    fn feels_gravity(&self) -> bool {
        false
    }
    /// Scales the group's velocity by `factor` along the directions the
    /// driver leaves free (dynamic relaxation,
    /// `MechanicalSolver::scale_velocities`); imposed components stay.
    fn scale_free(&self, _velocity: &mut Vec3, _factor: f64) {}
}

/// Held in place (fixed particles).
#[derive(Debug, Clone, Copy)]
pub struct Held;

impl Driver for Held {
    fn kick(&self, velocity: &mut Vec3, _: &Vec3, _: f64, _: f64, _: RampAt) {
        *velocity = Vec3::zeros();
    }
}

/// Imposed velocity v f(t), f taken at the middle of the drift: the
/// displacement of a linear ramp is exact.
#[derive(Debug, Clone, Copy)]
pub struct ImposedVelocity(pub Vec3);

impl Driver for ImposedVelocity {
    fn kick(&self, velocity: &mut Vec3, _: &Vec3, _: f64, _: f64, ramp: RampAt) {
        *velocity = self.0 * ramp.drift;
    }
}

/// Imposed force F f(t) along one axis and free motion along it (normal
/// load), f at each half kick's time (velocity Verlet with a time-dependent
/// force); the other velocity components are imposed (not ramped). Feels
/// gravity.
#[derive(Debug, Clone, Copy)]
pub struct ImposedForce {
    pub axis: usize,
    pub force: f64,
    pub velocity: Vec3,
}

impl Driver for ImposedForce {
    fn kick(&self, velocity: &mut Vec3, force: &Vec3, mass: f64, half_dt: f64, ramp: RampAt) {
        let along =
            velocity[self.axis] + (force[self.axis] + self.force * ramp.now) / mass * half_dt;
        *velocity = self.velocity;
        velocity[self.axis] = along;
    }
    fn feels_gravity(&self) -> bool {
        true
    }
    fn scale_free(&self, velocity: &mut Vec3, factor: f64) {
        velocity[self.axis] *= factor;
    }
}

/// A servo along one axis (LIGGGHTS's `fix wall/servo`, YADE's
/// stress-controlled walls): v_axis = clamp(g (F_axis + F_target f(t)),
/// ±v_max), F the contact and joint force on the group, so that it presses
/// on what it touches with F_target; a first-order loop of time constant
/// 1/(g K) against a contact stiffness K, stable for g K Δt < 2. The other
/// velocity components are imposed.
#[derive(Debug, Clone, Copy)]
pub struct Servo {
    pub axis: usize,
    pub force: f64,
    pub gain: f64,
    pub max_speed: f64,
    pub velocity: Vec3,
}

impl Driver for Servo {
    fn kick(&self, velocity: &mut Vec3, force: &Vec3, _: f64, _: f64, ramp: RampAt) {
        let along = (self.gain * (force[self.axis] + self.force * ramp.now))
            .clamp(-self.max_speed, self.max_speed);
        *velocity = self.velocity;
        velocity[self.axis] = along;
    }
}

/// The driver of `motion` (none for free particles).
fn driver_of(motion: Motion) -> Option<Box<dyn Driver>> {
    match motion {
        Motion::Free => None,
        Motion::Fixed => Some(Box::new(Held)),
        Motion::Velocity(v) => Some(Box::new(ImposedVelocity(v))),
        Motion::Force {
            axis,
            force,
            velocity,
        } => Some(Box::new(ImposedForce {
            axis,
            force,
            velocity,
        })),
        Motion::Servo {
            axis,
            force,
            gain,
            max_speed,
            velocity,
        } => Some(Box::new(Servo {
            axis,
            force,
            gain,
            max_speed,
            velocity,
        })),
    }
}

/// The velocity a driven body has at t = 0, so that its kinetic energy is
/// there from the start (not added unbooked by the first kick): an imposed
/// velocity × f(0), a force-driven or servo body's imposed components.
pub fn initial_velocity(motion: &Motion, ramp: &Ramp) -> Vec3 {
    match *motion {
        Motion::Velocity(v) => v * ramp.at(0.0),
        Motion::Force { velocity, axis, .. } | Motion::Servo { velocity, axis, .. } => {
            let mut v = velocity;
            v[axis] = 0.0;
            v
        }
        Motion::Free | Motion::Fixed => Vec3::zeros(),
    }
}

/// A group's motion and its state.
#[derive(Debug)]
pub struct Group {
    pub name: String,
    /// None for free particles.
    pub driver: Option<Box<dyn Driver>>,
    /// The factor of the driver's imposed value.
    pub ramp: Ramp,
    /// Member indices in particle order.
    pub members: Vec<u32>,
    pub mass: f64,
    pub velocity: Vec3,
    /// Contact and bond force on the group at the last step (rigid groups; free
    /// groups compute it on demand).
    pub force: Vec3,
    /// Work done on the scene by the driver since the start.
    pub driver_work: f64,
    /// Displacement since the start.
    pub displacement: Vec3,
    /// How it turns about `centre` (`solver/turning.rs`).
    pub rotation: crate::setup::Rotation,
    /// The point it turns about, now.
    pub centre: Vec3,
    pub angular_velocity: Vec3,
    /// L about the centre (free rotation).
    pub angular_momentum: Vec3,
    /// Torque about the centre of the contact and joint forces on it (and
    /// of gravity, under free rotation) at the last step.
    pub torque: Vec3,
}

impl Group {
    pub fn new(name: String, motion: Motion, ramp: Ramp) -> Group {
        let driver = driver_of(motion);
        Group {
            name,
            driver,
            ramp,
            members: Vec::new(),
            mass: 0.0,
            velocity: Vec3::zeros(),
            force: Vec3::zeros(),
            driver_work: 0.0,
            displacement: Vec3::zeros(),
            rotation: crate::setup::Rotation::None,
            centre: Vec3::zeros(),
            angular_velocity: Vec3::zeros(),
            angular_momentum: Vec3::zeros(),
            torque: Vec3::zeros(),
        }
    }

    /// Whether it turns (its members' velocities are then set by
    /// `solver/turning.rs`).
    pub fn turns(&self) -> bool {
        self.rotation != crate::setup::Rotation::None
    }

    pub fn is_rigid(&self) -> bool {
        self.driver.is_some()
    }

    /// Replaces the driver and its ramp (a stage's motion): the velocity,
    /// force and booked work carry on.
    pub fn set_motion(&mut self, motion: Motion, ramp: Ramp) {
        self.driver = driver_of(motion);
        self.ramp = ramp;
    }

    /// Half kick of a rigid group at time `t` (`first`: the kick that
    /// starts a step, before its drift): the driver sets the velocity; the
    /// impulse it adds beyond what `force` gives is booked as driver work J·v̄.
    pub fn kick(&mut self, gravity: &Vec3, half_dt: f64, t: f64, first: bool) {
        if let Some((before, load)) = self.drive(gravity, half_dt, t, first) {
            let impulse = (self.velocity - before) * self.mass - load * half_dt;
            self.driver_work += impulse.dot(&(0.5 * (before + self.velocity)));
        }
    }

    /// The driver's half kick of the group's velocity, not booked: the
    /// velocity before and the load the driver saw.
    pub fn drive(
        &mut self,
        gravity: &Vec3,
        half_dt: f64,
        t: f64,
        first: bool,
    ) -> Option<(Vec3, Vec3)> {
        // f = 1 exactly without a ramp
        let ramp = self.ramp_at(t, half_dt, first);
        let driver = self.driver.as_ref()?;
        let mut load = self.force;
        if driver.feels_gravity() {
            load += gravity * self.mass;
        }
        let before = self.velocity;
        driver.kick(&mut self.velocity, &load, self.mass, half_dt, ramp);
        Some((before, load))
    }

    /// The ramp's factor for a half kick at `t` (see [`RampAt`]).
    pub fn ramp_at(&self, t: f64, half_dt: f64, first: bool) -> RampAt {
        let now = self.ramp.at(t);
        RampAt {
            now,
            drift: if first {
                self.ramp.at(t + half_dt)
            } else {
                now
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn imposed_force_moves_along_its_axis_only() {
        let d = ImposedForce {
            axis: 2,
            force: -10.0,
            velocity: Vec3::new(1.0, 0.0, 0.0),
        };
        let mut v = Vec3::zeros();
        d.kick(&mut v, &Vec3::new(5.0, 5.0, 4.0), 2.0, 0.5, RampAt::NONE);
        assert_eq!(v, Vec3::new(1.0, 0.0, -1.5));
        // half the force at half the ramp
        let mut v = Vec3::zeros();
        let half = RampAt {
            now: 0.5,
            drift: 0.5,
        };
        d.kick(&mut v, &Vec3::new(5.0, 5.0, 4.0), 2.0, 0.5, half);
        assert_eq!(v, Vec3::new(1.0, 0.0, -0.25));
    }

    #[test]
    fn imposed_velocity_driver_work_balances_the_load() {
        let mut g = Group::new(
            "tool".into(),
            Motion::Velocity(Vec3::new(2.0, 0.0, 0.0)),
            Ramp::default(),
        );
        g.mass = 1.0;
        g.velocity = Vec3::new(2.0, 0.0, 0.0);
        g.force = Vec3::new(-3.0, 0.0, 0.0);
        g.kick(&Vec3::zeros(), 0.5, 0.0, true);
        g.kick(&Vec3::zeros(), 0.5, 0.5, false);
        // the driver pushes with +3 over a distance of 2 in one unit of time
        assert!((g.driver_work - 6.0).abs() < 1e-14);
    }
}
