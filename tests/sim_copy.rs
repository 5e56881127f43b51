//! `Sim::try_clone`: a copy mid-run steps exactly as the original, on every plant and with
//! every kind of law that keeps state (observers, integrators, an oscillator, the servo, noisy
//! sensors), and an external law's copy takes its commands from a slot of its own.

use skidpad::scenario;
use skidpad::sim::{Row, Sim};

fn steps(sim: &mut Sim, n: usize) -> Vec<Row> {
    (0..n).map(|_| sim.step().expect("no divergence")).collect()
}

#[test]
fn a_copy_mid_run_steps_exactly_as_the_original() {
    for (name, at) in [
        ("seed000_s0", 1500),         // ideal diff drive, GESO
        ("ellipse_ice_noisy", 3000),  // rapier, noisy sensors, GESO with the traction rule
        ("ssmr_rapier_gamma8", 2000), // rapier skid steer, oscillator through the servo
        ("seed001_gamma8", 2000),     // ideal skid steer, oscillator
        ("lesson_abs", 150),          // rapier, peak law, slip control
    ] {
        let s = scenario::load(name, &[]).unwrap();
        let mut sim = Sim::new(&s);
        steps(&mut sim, at);
        let mut copy = sim.try_clone().unwrap();
        let (a, b) = (steps(&mut sim, 1000), steps(&mut copy, 1000));
        assert_eq!(a, b, "{name}");
        // The copy is not a view of the original: it went on where the original had been.
        assert_eq!(copy.time(), sim.time(), "{name}");
    }
}

#[test]
fn an_external_laws_copy_holds_the_same_command_from_a_slot_of_its_own() {
    let s = scenario::load("ellipse_ice", &[]).unwrap();
    let (mut sim, slot) = Sim::with_external(&s, skidpad::control::signal_of(&s));
    slot.set([0.4, 0.3]);
    steps(&mut sim, 200);
    let mut copy = sim.try_clone().unwrap();
    let copied = copy.command_slot().expect("an external law has a slot");
    assert_eq!(copied.get(), [0.4, 0.3]);
    // A command for the original does not reach the copy.
    slot.set([-0.4, -0.3]);
    let (a, b) = (steps(&mut sim, 100), steps(&mut copy, 100));
    assert_eq!(b.last().unwrap().torque, Some([0.4, 0.3]));
    assert_ne!(a.last().unwrap().torque, b.last().unwrap().torque);
}
