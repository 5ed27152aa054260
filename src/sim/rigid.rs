//! The rigid-body attitude model as the simulation flies it (docs/model.md section 13): its
//! state and f(x) beside the paper model's view of it, the jets' body-fixed torque, and the
//! phase gate of the transverse pair (at each control period, or in every evaluation with
//! ideal jets).

use nalgebra::Vector3;

use super::physics::{ControlAt, Physics};
use crate::control::{ThrusterMode, Torque};
use crate::model::{Environment, RigidBody, RigidState, State};
use crate::scenario::Scenario;

/// The orientation and body rates a sample carries when the rigid body flies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyAttitude {
    /// Body to the recording's local frame (x downrange, z up at the capsule), (w, i, j, k).
    pub local_attitude: [f64; 4],
    /// Body angular velocity (ω_x, ω_y, ω_z).
    pub body_rates_rad_s: [f64; 3],
}

/// The rigid-body state of a run and f(x) at it with the control now in force.
#[derive(Clone, Debug)]
pub(super) struct RigidFlight {
    pub body: RigidBody,
    pub x: RigidState,
    pub rates: RigidState,
    pub gate_rad: f64,
}

impl RigidFlight {
    /// Some when the scenario flies `attitude.model = "rigid_body"`.
    pub fn new(scenario: &Scenario) -> Option<Self> {
        (scenario.attitude.model == crate::model::AttitudeModel::RigidBody).then(|| Self {
            body: RigidBody::new(&scenario.model),
            x: RigidState::at_entry(&scenario.entry),
            rates: RigidState::default(),
            gate_rad: scenario.attitude.transverse_gate_rad,
        })
    }

    /// The jets' torque in body axes: the roll pair about x, the transverse pair about y.
    #[inline]
    pub fn body_torque(torque: Torque) -> Vector3<f64> {
        Vector3::new(torque.roll_n_m, torque.transverse_n_m, 0.0)
    }

    /// The jets' torque at `x`: pulse jets, those now firing; ideal jets, the law in command
    /// evaluated on what it sees at `x`, its transverse demand through the phase gate, then
    /// the jets' faults (docs/model.md section 13).
    #[inline]
    pub fn control_at(&self, physics: &Physics, x: &RigidState, env: &Environment) -> ControlAt {
        match physics.thrusters.mode {
            ThrusterMode::Pulse => ControlAt { applied: physics.jet_torque, ..ControlAt::default() },
            ThrusterMode::Ideal => {
                // No law reads θ, so its unwrapping does not matter inside a step.
                let seen = RigidBody::view(x, 0.0);
                let mut commanded = physics.demand(&seen, env);
                commanded.transverse_n_m = self.body.gated_transverse_n_m(
                    x,
                    env.precession_rad_s,
                    commanded.transverse_n_m,
                    self.gate_rad,
                );
                ControlAt { commanded, applied: physics.ideal_torque(&commanded), ..ControlAt::default() }
            }
        }
    }

    /// dx/dt at `x` with the control in force.
    #[inline]
    pub fn rates_at(&self, physics: &Physics, x: &RigidState) -> RigidState {
        let env = RigidBody::environment(&physics.model, x);
        let control = self.control_at(physics, x, &env);
        self.body.rates(x, &env, Self::body_torque(control.applied))
    }

    /// f(x) at the current state; returns the environment and the control there.
    pub fn refresh(&mut self, physics: &Physics) -> (Environment, ControlAt) {
        let env = RigidBody::environment(&physics.model, &self.x);
        let control = self.control_at(physics, &self.x, &env);
        self.rates = self.body.rates(&self.x, &env, Self::body_torque(control.applied));
        (env, control)
    }

    /// What the law sees, θ unwrapped next to the previous view's.
    pub fn view(&self, previous: &State) -> State {
        RigidBody::view(&self.x, previous.phase_rad)
    }

    /// The law's transverse demand through the phase gate.
    pub fn gate(&self, demand_n_m: f64, env: &Environment) -> f64 {
        self.body.gated_transverse_n_m(&self.x, env.precession_rad_s, demand_n_m, self.gate_rad)
    }

    pub fn attitude(&self) -> BodyAttitude {
        let local = crate::model::rigid_body::local_attitude(&self.x);
        let c = local.quaternion().coords;
        BodyAttitude { local_attitude: [c.w, c.x, c.y, c.z], body_rates_rad_s: self.x.body_rates_rad_s }
    }
}
