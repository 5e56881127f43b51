//! Laws from outside: an external law fed a run's own commands reproduces its rows, a user's law
//! that fails stops the run with its words, and the window's session runs a user's law with its
//! knobs (docs/model.md J).

use std::sync::{Arc, Mutex};

use skidpad::control::{
    Command, ControlOutput, Controller, Knob, Measurement, ReferenceSample, UserLaw,
};
use skidpad::scenario::{self, Scenario, Signal};
use skidpad::sim::{Session, Sim, Status};

fn load(name: &str, overrides: &[&str]) -> Scenario {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(name, &overrides).expect("the scenario loads")
}

/// The commands the scenario's own law gave, one per control sample, and its rows.
fn own_run(s: &Scenario) -> (Vec<[f64; 2]>, Vec<skidpad::sim::Row>) {
    let mut sim = Sim::new(s);
    let (mut commands, mut rows) = (Vec::new(), Vec::new());
    while !sim.is_finished() {
        let sample = sim.at_control_sample();
        rows.push(sim.step().expect("no divergence"));
        if sample {
            let out = sim.latest_output();
            commands.push(match (skidpad::control::signal_of(s), out.command) {
                (Signal::Torque, Command::Torque(tau)) => tau,
                _ => out
                    .velocity_command
                    .expect("a velocity law says its command"),
            });
        }
    }
    (commands, rows)
}

#[test]
fn an_external_law_fed_the_runs_commands_reproduces_the_plant_rows() {
    for (name, overrides) in [
        ("seed000_s0", vec!["duration=3"]),
        ("ellipse_ice_noisy", vec!["duration=3"]),
        ("ssmr_rapier_gamma8", vec!["duration=2"]),
    ] {
        let s = load(name, &overrides);
        let (commands, rows) = own_run(&s);
        let (mut sim, slot) = Sim::with_external(&s, skidpad::control::signal_of(&s));
        let mut replay = Vec::new();
        let mut next = commands.iter();
        while !sim.is_finished() {
            if sim.at_control_sample() {
                slot.set(*next.next().expect("one command per sample"));
            }
            replay.push(sim.step().expect("no divergence"));
        }
        assert_eq!(replay.len(), rows.len(), "{name}");
        for (a, b) in rows.iter().zip(&replay) {
            assert_eq!(
                (a.pose, a.v, a.v_lat, a.omega, a.torque, a.wheel_rates),
                (b.pose, b.v, b.v_lat, b.omega, b.torque, b.wheel_rates),
                "{name} at t = {}",
                a.t
            );
            assert_eq!(a.measured_pose, b.measured_pose, "{name}: the same noise");
        }
    }
}

#[test]
fn every_plant_takes_velocities_exactly_or_through_the_servo() {
    // The ideal plants apply a velocity command exactly (docs/model.md B.2, B.9) and integrate
    // torques; rapier takes torques and turns velocities into them through its servo (E).
    for name in [
        "seed000_s0",
        "seed001_gamma8",
        "ellipse_ice",
        "ssmr_rapier_gamma8",
    ] {
        let s = load(name, &[]);
        for signal in [Signal::Velocity, Signal::Torque] {
            assert!(skidpad::control::accepts(&s, signal), "{name} {signal:?}");
        }
    }
    let direct = |name: &str, kind: &str| {
        skidpad::sim::command_signal(&load(name, &[&format!("controller.kind={kind}")]))
    };
    assert_eq!(direct("seed000_s0", "kanayama"), Signal::Velocity);
    assert_eq!(direct("ellipse_ice", "kanayama"), Signal::Torque);
}

/// A user's law: constant torques of its gain [N m].
struct Constant {
    gain: Arc<Mutex<f64>>,
}

impl Controller for Constant {
    fn control(&mut self, _m: &Measurement, _r: &ReferenceSample, _dt: f64) -> ControlOutput {
        let g = *self.gain.lock().unwrap();
        ControlOutput::command(Command::Torque([g, g]))
    }
    fn retune(&mut self, _s: &Scenario) {}
}

/// A law that fails from `fail_at` [s] on, as a Python controller that raises.
struct Failing {
    fail_at: f64,
    now: f64,
}

impl Controller for Failing {
    fn control(&mut self, m: &Measurement, _r: &ReferenceSample, _dt: f64) -> ControlOutput {
        self.now = m.t;
        ControlOutput::command(Command::Torque([1.0, 1.0]))
    }
    fn retune(&mut self, _s: &Scenario) {}
    fn failure(&mut self) -> Option<String> {
        (self.now >= self.fail_at).then(|| "ValueError: boom".to_string())
    }
}

/// The user's law of the window: constant torques, or a failing law where `fail_at` is finite.
struct Law {
    gain: Arc<Mutex<f64>>,
    fail_at: f64,
}

impl UserLaw for Law {
    fn name(&self) -> String {
        "Law".into()
    }
    fn build(&self, _s: &Scenario, _m: &Measurement) -> Box<dyn Controller> {
        if self.fail_at.is_finite() {
            Box::new(Failing {
                fail_at: self.fail_at,
                now: 0.0,
            })
        } else {
            Box::new(Constant {
                gain: self.gain.clone(),
            })
        }
    }
    fn knobs(&self) -> Vec<Knob> {
        vec![Knob {
            name: "gain".into(),
            low: 0.0,
            high: 10.0,
            value: *self.gain.lock().unwrap(),
        }]
    }
    fn set_knob(&self, name: &str, value: f64) -> Result<(), String> {
        if name != "gain" {
            return Err(format!("no knob {name}"));
        }
        *self.gain.lock().unwrap() = value;
        Ok(())
    }
}

#[test]
fn a_failing_law_stops_the_run_with_its_words() {
    let s = load("seed000_s0", &[]);
    let mut sim = Sim::with_controller(&s, |_| {
        Box::new(Failing {
            fail_at: 0.5,
            now: 0.0,
        })
    });
    let err = loop {
        if let Err(e) = sim.step() {
            break e;
        }
    };
    assert_eq!(err.quantity, "controller");
    assert!((err.t - 0.5).abs() < 1e-9, "{}", err.t);
    assert_eq!(
        err.to_string(),
        "stopped at t = 0.500 s: the controller failed: ValueError: boom"
    );
}

/// A session of `s` driven by the constant law at gain 2, and that gain.
fn constant_law_session(s: &Scenario) -> (Session, Arc<Mutex<f64>>) {
    let gain = Arc::new(Mutex::new(2.0));
    let law = Law {
        gain: gain.clone(),
        fail_at: f64::INFINITY,
    };
    (Session::with_user_law(s.clone(), Some(Arc::new(law))), gain)
}

#[test]
fn the_session_runs_a_users_law_and_its_knobs_are_live() {
    let s = load("seed000_s0", &["duration=2"]);
    let (mut session, gain) = constant_law_session(&s);
    assert_eq!(session.knobs()[0].value, 2.0);
    session.run_until(0.5);
    let torque = |session: &Session| session.history().last().unwrap().torque.unwrap();
    assert_eq!(torque(&session), [2.0, 2.0], "the user's law drives");
    session.set_knob("gain", 7.5);
    session.run_until(1.0);
    assert_eq!(torque(&session), [7.5, 7.5], "the knob acts live");
    assert_eq!(session.knobs()[0].value, 7.5);
    session.set_knob("nope", 1.0);
    assert_eq!(session.edit_error.as_deref(), Some("no knob nope"));

    let failing = Law { gain, fail_at: 0.3 };
    let mut session = Session::with_user_law(s, Some(Arc::new(failing)));
    session.run_until(1.0);
    match &session.status {
        Status::Diverged(why) => assert!(why.contains("ValueError: boom"), "{why}"),
        other => panic!("expected a stop, got {other:?}"),
    }
    assert!(session.time() < 0.31);
}

#[test]
fn a_seek_back_replays_the_users_knob_edits_at_their_steps() {
    let (mut session, gain) = constant_law_session(&load("seed000_s0", &["duration=2"]));
    session.run_until(0.5);
    session.set_knob("gain", 7.5);
    session.run_until(1.0);
    let before: Vec<_> = session.history().rows().collect();
    let torque_at = |rows: &[skidpad::sim::Row], t: f64| {
        rows.iter()
            .find(|r| r.t >= t)
            .and_then(|r| r.torque)
            .unwrap()
    };
    assert_eq!(torque_at(&before, 0.4), [2.0, 2.0]);
    assert_eq!(torque_at(&before, 0.9), [7.5, 7.5]);

    // Back before the edit: the knob has its value of then, and playing on passes the edit.
    session.seek(0.25);
    assert_eq!(
        session.knobs()[0].value,
        2.0,
        "the knob as it was at 0.25 s"
    );
    session.run_until(1.0);
    let replayed: Vec<_> = session.history().rows().collect();
    assert_eq!(replayed, before, "the same run again, bit for bit");
    assert_eq!(session.knobs()[0].value, 7.5);

    // A new knob edit after a seek back rewrites the future, as a scenario edit does.
    session.seek(0.25);
    session.set_knob("gain", 4.0);
    session.run_until(1.0);
    let rewritten: Vec<_> = session.history().rows().collect();
    assert_eq!(torque_at(&rewritten, 0.9), [4.0, 4.0]);
    session.seek(0.6);
    assert_eq!(
        *gain.lock().unwrap(),
        4.0,
        "the 7.5 of the old future is gone"
    );
}
