//! A running session, independent of any window: the scenario with its edits, the simulation,
//! its history, playback pacing, the timeline (seek and replay) and the side-by-side variant.
//! The window, `skidpad shot` and `skidpad replay` all drive one.

use std::sync::Arc;
use web_time::Instant;

use super::record::{RecordedEdit, SessionRecord};
use super::run_log::RunLog;
use super::{EditEffect, History, Row, SceneView, Sim, SlopeView, Summary};
use crate::control::{self, Knob, UserLaw};
use crate::scenario::{Scenario, ScenarioError};

/// Most steps one frame may run, so that a slow frame cannot snowball (2 s of simulated time at
/// dt = 1 ms).
pub const MAX_STEPS_PER_FRAME: usize = 2000;
/// Wall-clock budget of one frame in "as fast as possible" mode [s].
const FAST_BUDGET: f64 = 0.012;

/// Playback speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// A multiple of real time, 0.1× to 10×.
    Factor(f64),
    /// As many steps as fit in a frame.
    Fastest,
}

/// Speed factors offered by the UI.
pub const SPEED_FACTORS: [f64; 7] = [0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0];

/// What the simulation is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Stepping.
    Running,
    /// Waiting for the user.
    Paused,
    /// Reached `duration`.
    Finished,
    /// Stopped on a divergence; stays until reset.
    Diverged(String),
}

/// One entry of a session's timeline.
#[derive(Debug, Clone, PartialEq)]
enum TimedEdit {
    /// A `key=value` edit of the scenario.
    Key(String),
    /// A knob of the user's law set to a value.
    Knob(String, f64),
}

/// The model behind the window.
pub struct Session {
    /// The scenario with every edit so far (what a save writes and a reset runs).
    pub scenario: Scenario,
    /// The scenario the running simulation started from.
    start: Scenario,
    /// Every live edit since `start`, with the step it applies before. After a seek back the
    /// simulation has applied only a prefix of it, and replays the rest as it passes their
    /// steps, until a new edit rewrites the future.
    timeline: Vec<(u64, TimedEdit)>,
    /// The user's law's knob values at `start`, which a seek back puts back.
    knobs_at_start: Vec<(String, f64)>,
    /// How many entries of `timeline` the simulation has passed.
    replayed: usize,
    sim: Sim,
    track: RunLog,
    /// A second robot running the same scenario with other values, side by side.
    variant: Option<Variant>,
    /// Edits waiting for the next step.
    pending: Vec<String>,
    /// True while edits wait for a reset (they change the robot, plant or start).
    pub reset_needed: bool,
    /// Play or pause.
    pub playing: bool,
    /// Playback speed.
    pub speed: Speed,
    /// What the simulation is doing.
    pub status: Status,
    /// The last edit that was refused, with its reason.
    pub edit_error: Option<String>,
    /// What the last edit left unread or dropped (a switch of kind), for the user to see.
    pub edit_warning: Option<String>,
    /// Real-time factor over the last frames.
    pub measured_rtf: f64,
    owed: f64,
    /// Furthest simulated time reached on the current timeline [s].
    horizon: f64,
    /// The user's own law, which drives the main robot in place of the scenario's.
    user: Option<Arc<dyn UserLaw>>,
}

impl Session {
    /// A session at t = 0, paused, with the first row recorded.
    pub fn new(scenario: Scenario) -> Self {
        Self::with_user_law(scenario, None)
    }

    /// A session whose main robot runs `user` (where given) in place of the scenario's law;
    /// a comparison's variant runs the scenario's own.
    pub fn with_user_law(scenario: Scenario, user: Option<Arc<dyn UserLaw>>) -> Self {
        let track = RunLog::new(&scenario);
        let sim = make_sim(&scenario, user.as_deref());
        let mut session = Self::assemble(scenario, sim, track, user);
        session.sample();
        session
    }

    /// A paused session over a run already under way: `sim`, with what `track` kept of its
    /// rows (an environment's episode, of which a frame is drawn).
    pub fn resume(sim: Sim, track: RunLog) -> Self {
        let scenario = sim.scenario().clone();
        let mut session = Self::assemble(scenario, sim, track, None);
        session.horizon = session.sim.time();
        if session.sim.is_finished() {
            session.status = Status::Finished;
        }
        session
    }

    /// Moves a session made by [`Self::resume`] on to where the run it shows is now: `sim`,
    /// with the rows that run logged since (a watch window's next frame, which so copies only
    /// what is new).
    pub fn catch_up(&mut self, sim: Sim, rows: &[Row]) {
        for row in rows {
            self.track.keep(*row);
        }
        self.sim = sim;
        self.horizon = self.sim.time();
        if self.sim.is_finished() {
            self.status = Status::Finished;
        }
    }

    fn assemble(
        scenario: Scenario,
        sim: Sim,
        track: RunLog,
        user: Option<Arc<dyn UserLaw>>,
    ) -> Self {
        Self {
            sim,
            knobs_at_start: knob_values(user.as_deref()),
            user,
            start: scenario.clone(),
            timeline: Vec::new(),
            replayed: 0,
            scenario,
            track,
            variant: None,
            pending: Vec::new(),
            reset_needed: false,
            playing: false,
            speed: Speed::Factor(1.0),
            status: Status::Paused,
            edit_error: None,
            edit_warning: None,
            measured_rtf: 0.0,
            owed: 0.0,
            horizon: 0.0,
        }
    }

    /// The running simulation.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// Every row so far.
    pub fn history(&self) -> &History {
        self.track.history()
    }

    /// Simulated time [s] of the last row.
    pub fn time(&self) -> f64 {
        self.track.history().last().map_or(0.0, |r| r.t)
    }

    /// Restarts from t = 0 with the current scenario (edits kept).
    pub fn reset(&mut self) {
        self.start = self.scenario.clone();
        self.timeline.clear();
        self.knobs_at_start = knob_values(self.user.as_deref());
        self.replayed = 0;
        self.horizon = 0.0;
        self.sim = make_sim(&self.scenario, self.user.as_deref());
        self.track = RunLog::new(&self.scenario);
        self.rebuild_variant();
        self.pending.clear();
        self.reset_needed = false;
        self.status = if self.playing {
            Status::Running
        } else {
            Status::Paused
        };
        self.owed = 0.0;
        self.sample();
    }

    /// Loads another scenario, paused at t = 0; a comparison ends, since its overrides were
    /// meant for the scenario before.
    pub fn load(&mut self, scenario: Scenario) {
        self.variant = None;
        self.scenario = scenario;
        self.playing = false;
        self.reset();
    }

    /// Queues a `key=value` edit for the next step; a refused edit leaves everything as it was
    /// and reports why in `edit_error`.
    pub fn edit(&mut self, edit: String) {
        match self.scenario.with_overrides(std::slice::from_ref(&edit)) {
            Ok(updated) => {
                let warnings = updated.warnings();
                self.edit_warning = (!warnings.is_empty()).then(|| warnings.join("; "));
                self.scenario = updated;
                self.pending.push(edit);
                self.edit_error = None;
            }
            Err(e) => self.edit_error = Some(e.to_string()),
        }
    }

    /// Play or pause.
    pub fn toggle_play(&mut self) {
        self.set_playing(!self.playing);
    }

    /// Starts or stops playback; a finished or diverged run stays stopped.
    pub fn set_playing(&mut self, playing: bool) {
        if matches!(self.status, Status::Finished | Status::Diverged(_)) {
            self.playing = false;
            return;
        }
        self.playing = playing;
        self.owed = 0.0;
        self.status = if playing {
            Status::Running
        } else {
            Status::Paused
        };
    }

    /// One step, whatever the playback state.
    pub fn step_once(&mut self) {
        if !matches!(self.status, Status::Finished | Status::Diverged(_)) {
            self.step();
        }
    }

    /// Time travel: goes back (or forward) to simulated time `t` [s] by replaying the run from
    /// its start, step for step, with the recorded edits. Pressing play continues the recorded
    /// run; a new edit from there on rewrites its future.
    pub fn seek(&mut self, t: f64) {
        let target = (t / self.scenario.dt).round().max(0.0) as u64;
        self.rebuild_from_start();
        self.replay_to(target);
        self.playing = false;
        if !matches!(self.status, Status::Diverged(_) | Status::Finished) {
            self.status = Status::Paused;
        }
    }

    /// Starts the simulation again from `start`, with an empty history; the timeline stays.
    fn rebuild_from_start(&mut self) {
        self.scenario = self.start.clone();
        self.replayed = 0;
        if let Some(user) = &self.user {
            for (name, value) in &self.knobs_at_start {
                // The knob took this value before, so it takes it again.
                let _ = user.set_knob(name, *value);
            }
        }
        self.sim = make_sim(&self.start, self.user.as_deref());
        self.track = RunLog::new(&self.start);
        self.rebuild_variant();
        self.pending.clear();
        self.reset_needed = false;
        self.status = Status::Paused;
        self.owed = 0.0;
        self.sample();
    }

    /// Steps until the sample of step `last` is recorded (or the run ends).
    fn replay_to(&mut self, last: u64) {
        while self.sim.step_index() <= last
            && !matches!(self.status, Status::Finished | Status::Diverged(_))
        {
            self.step();
        }
    }

    /// Simulated time the recorded run reaches [s] (the end of the timeline after a seek back).
    pub fn horizon(&self) -> f64 {
        self.horizon.max(self.time())
    }

    /// What replays this session bit for bit: its start, its edits and how far it ran.
    pub fn record(&self) -> SessionRecord {
        SessionRecord {
            until: self.horizon(),
            scenario: self.start.clone(),
            // A user's law lives in the user's process: only scenario edits replay without it.
            edits: self
                .timeline
                .iter()
                .filter_map(|(step, edit)| match edit {
                    TimedEdit::Key(edit) => Some(RecordedEdit {
                        step: *step,
                        edit: edit.clone(),
                    }),
                    TimedEdit::Knob(..) => None,
                })
                .collect(),
        }
    }

    /// Replays a recorded session: the same rows, bit for bit. An edit that is refused, or
    /// that would need a reset, is an error that names its step and its reason.
    pub fn replay_record(record: &SessionRecord) -> Result<Self, String> {
        let mut session = Self::new(record.scenario.clone());
        session.timeline = record
            .edits
            .iter()
            .map(|e| (e.step, TimedEdit::Key(e.edit.clone())))
            .collect();
        session.edit_error = None;
        session.seek(record.until);
        if let Some(e) = session.edit_error.take() {
            return Err(e);
        }
        if session.reset_needed {
            let needs: Vec<String> = record
                .edits
                .iter()
                .filter(|e| {
                    let key = e.edit.split('=').next().unwrap_or("");
                    !crate::scenario::params::is_live(
                        key,
                        crate::scenario::Kinds::of(&record.scenario),
                    )
                })
                .map(|e| format!("{} at step {}", e.edit, e.step))
                .collect();
            return Err(format!(
                "{} changes the robot, plant or start, which needs a reset: a session replays \
                 live edits only; put it in the scenario instead",
                needs.join(", ")
            ));
        }
        Ok(session)
    }

    /// Steps at full speed until simulated time `t` [s], the end, or a divergence.
    pub fn run_until(&mut self, t: f64) {
        self.replay_to((t / self.scenario.dt).round().max(0.0) as u64);
    }

    /// Advances by `wall` seconds of real time at the playback speed, capped per frame.
    pub fn advance(&mut self, wall: f64) {
        if !self.playing {
            return;
        }
        let dt = self.scenario.dt;
        let started = Instant::now();
        let before = self.time();
        match self.speed {
            Speed::Factor(f) => {
                self.owed =
                    (self.owed + wall.clamp(0.0, 0.25) * f).min(MAX_STEPS_PER_FRAME as f64 * dt);
                let mut steps = 0;
                while self.owed >= dt && steps < MAX_STEPS_PER_FRAME && self.playing {
                    self.step();
                    self.owed -= dt;
                    steps += 1;
                }
            }
            Speed::Fastest => {
                let mut steps = 0;
                while self.playing && steps < 100 * MAX_STEPS_PER_FRAME {
                    self.step();
                    steps += 1;
                    if steps % 64 == 0 && started.elapsed().as_secs_f64() > FAST_BUDGET {
                        break;
                    }
                }
            }
        }
        if wall > 0.0 {
            let rtf = (self.time() - before) / wall;
            self.measured_rtf = 0.9 * self.measured_rtf + 0.1 * rtf;
        }
    }

    /// Applies the pending edits, then runs one step and records it.
    fn step(&mut self) {
        // Recorded edits that fall on this step (when replaying after a seek).
        // Each entry is passed once, applied or not, so a refused one cannot stall the replay.
        while let Some((step, edit)) = self.timeline.get(self.replayed).cloned()
            && step <= self.sim.step_index()
        {
            self.replayed += 1;
            match edit {
                TimedEdit::Key(edit) => {
                    if let Ok(updated) = self.scenario.with_overrides(std::slice::from_ref(&edit)) {
                        self.scenario = updated;
                    }
                    self.apply(&edit);
                }
                TimedEdit::Knob(name, value) => {
                    if let Some(user) = &self.user {
                        let _ = user.set_knob(&name, value);
                    }
                }
            }
        }
        for edit in std::mem::take(&mut self.pending) {
            // A new edit rewrites the recorded future, even one that does not act live.
            self.timeline.truncate(self.replayed);
            if self.apply(&edit) {
                self.rewrite_future(TimedEdit::Key(edit));
            }
        }
        self.sim_step();
        self.horizon = self.horizon.max(self.time());
        if self.sim.is_finished() && !matches!(self.status, Status::Diverged(_)) {
            self.status = Status::Finished;
            self.playing = false;
        }
    }

    /// Records `edit` at the current step in place of the recorded future.
    fn rewrite_future(&mut self, edit: TimedEdit) {
        self.timeline.truncate(self.replayed);
        self.timeline.push((self.sim.step_index(), edit));
        self.replayed = self.timeline.len();
    }

    /// Applies an edit to the running robots; true if it acts live.
    fn apply(&mut self, edit: &str) -> bool {
        if let Some(v) = self.variant.as_mut() {
            v.apply(edit);
        }
        match self.sim.apply_edit(edit) {
            Ok(EditEffect::Live) => true,
            Ok(EditEffect::NeedsReset) => {
                self.reset_needed = true;
                false
            }
            Err(e) => {
                self.edit_error = Some(format!(
                    "edit {edit} at step {} refused: {e}",
                    self.sim.step_index()
                ));
                false
            }
        }
    }

    /// Records the sample at the current time (the sim advances past it).
    fn sample(&mut self) {
        self.sim_step();
    }

    fn sim_step(&mut self) {
        if let Some(v) = self.variant.as_mut() {
            v.step();
        }
        if self.sim.is_finished() {
            return;
        }
        match self.sim.step() {
            Ok(row) => self.track.keep(row),
            Err(d) => {
                self.status = Status::Diverged(d.to_string());
                self.playing = false;
            }
        }
    }

    /// The robot's trail.
    pub fn trail(&self) -> &[[f64; 2]] {
        self.track.trail()
    }

    /// Running metrics of the robot.
    pub fn summary(&self) -> &Summary {
        self.track.summary()
    }

    /// What the scene shows now.
    pub fn view(&self) -> SceneView {
        let mut view = self.track.view(&self.sim);
        // An edit waits for the next step to reach the simulation, but a patch painted while
        // paused should show at once: the scene draws the session's patches.
        view.patches = self.scenario.terrain.patches.clone();
        view.slope = SlopeView::of(&self.scenario.terrain);
        view
    }

    /// Runs a second robot beside this one with `overrides` (such as
    /// `controller.kind=computed_torque`); both restart from t = 0. The variant lives in its own
    /// world, so the two never collide.
    pub fn compare(&mut self, overrides: Vec<String>) -> Result<(), ScenarioError> {
        let variant = self.scenario.with_overrides(&overrides)?;
        self.variant = Some(Variant {
            overrides,
            sim: Sim::new(&variant),
            track: RunLog::new(&variant),
            diverged: None,
            refused: None,
        });
        self.reset();
        Ok(())
    }

    /// Stops the side-by-side comparison.
    pub fn stop_comparing(&mut self) {
        self.variant = None;
    }

    /// The second robot, while comparing.
    pub fn variant(&self) -> Option<&Variant> {
        self.variant.as_ref()
    }

    /// Restarts the variant from the scenario the main robot starts from, plus its overrides.
    fn rebuild_variant(&mut self) {
        if let Some(v) = self.variant.as_mut() {
            let start = self
                .start
                .with_overrides(&v.overrides)
                .unwrap_or_else(|_| self.start.clone());
            v.sim = Sim::new(&start);
            v.track = RunLog::new(&start);
            v.diverged = None;
        }
    }

    /// The user's law driving the main robot, if any.
    pub fn user_law(&self) -> Option<&dyn UserLaw> {
        self.user.as_deref()
    }

    /// The user's law's sliders, with their values now (none without a user's law).
    pub fn knobs(&self) -> Vec<Knob> {
        self.user.as_ref().map(|u| u.knobs()).unwrap_or_default()
    }

    /// Sets a number of the user's law, live, from the next step on; a refusal goes to
    /// `edit_error`. It joins the timeline as an edit does, so that a seek back replays it
    /// at its step.
    pub fn set_knob(&mut self, name: &str, value: f64) {
        let Some(user) = &self.user else { return };
        self.edit_error = user.set_knob(name, value).err();
        if self.edit_error.is_none() {
            self.rewrite_future(TimedEdit::Knob(name.to_string(), value));
        }
    }

    /// The current scenario as TOML, for saving.
    pub fn scenario_toml(&self) -> Result<String, ScenarioError> {
        self.scenario.to_toml()
    }
}

/// The second robot of a side-by-side comparison.
pub struct Variant {
    /// What differs from the main robot, as `key=value` overrides.
    pub overrides: Vec<String>,
    sim: Sim,
    track: RunLog,
    /// Why it stopped, if it diverged.
    pub diverged: Option<String>,
    /// The last edit it refused, with the reason (the main robot may have taken it).
    pub refused: Option<String>,
}

impl Variant {
    /// "key=value, …" for legends.
    pub fn label(&self) -> String {
        self.overrides.join(", ")
    }

    /// Its history.
    pub fn history(&self) -> &History {
        self.track.history()
    }

    /// Its trail.
    pub fn trail(&self) -> &[[f64; 2]] {
        self.track.trail()
    }

    /// Its running metrics.
    pub fn summary(&self) -> &Summary {
        self.track.summary()
    }

    /// What the scene shows of it now.
    pub fn view(&self) -> SceneView {
        self.track.view(&self.sim)
    }

    fn step(&mut self) {
        if self.diverged.is_some() || self.sim.is_finished() {
            return;
        }
        match self.sim.step() {
            Ok(row) => self.track.keep(row),
            Err(d) => self.diverged = Some(d.to_string()),
        }
    }

    /// A user edit reaches the variant too, unless it sets a key the variant overrides.
    fn apply(&mut self, edit: &str) {
        let key = |kv: &str| kv.split('=').next().unwrap_or("").trim().to_string();
        if self.overrides.iter().any(|o| key(o) == key(edit)) {
            return;
        }
        // A refused edit leaves the variant as it is, and says so.
        self.refused = self
            .sim
            .apply_edit(edit)
            .err()
            .map(|e| format!("refused {edit}: {e}"));
    }
}

/// The values of the user's law's knobs now (none without one).
fn knob_values(user: Option<&dyn UserLaw>) -> Vec<(String, f64)> {
    user.map(|u| u.knobs().into_iter().map(|k| (k.name, k.value)).collect())
        .unwrap_or_default()
}

/// The run of `scenario`, with the user's law in place of its own where there is one.
fn make_sim(scenario: &Scenario, user: Option<&dyn UserLaw>) -> Sim {
    match user {
        Some(user) => Sim::with_controller(scenario, |m| {
            control::drive(scenario, user.build(scenario, m), m)
        }),
        None => Sim::new(scenario),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario;

    /// A session resumed early and caught up with the rows since shows what one resumed late
    /// with the whole episode shows: the same rows, trail, summary and state.
    #[test]
    fn a_session_caught_up_shows_what_one_resumed_now_shows() {
        let s = scenario::load("ellipse_ice", &[]).unwrap();
        let mut sim = Sim::new(&s);
        let mut track = RunLog::new(&s);
        let mut rows = Vec::new();
        for _ in 0..300 {
            let row = sim.step().unwrap();
            track.keep(row);
            rows.push(row);
        }
        let mut early = Session::resume(sim.try_clone().unwrap(), track.clone());
        for _ in 0..700 {
            let row = sim.step().unwrap();
            track.keep(row);
            rows.push(row);
        }
        early.catch_up(sim.try_clone().unwrap(), &rows[300..]);
        let late = Session::resume(sim, track);
        assert_eq!(early.history().len(), 1000);
        let all = |s: &Session| s.history().rows().collect::<Vec<_>>();
        assert_eq!(all(&early), all(&late));
        assert_eq!(early.trail(), late.trail());
        assert_eq!(early.time(), late.time());
        assert_eq!(early.view().robot.pose, late.view().robot.pose);
        assert_eq!(early.horizon(), late.horizon());
    }

    fn open_loop() -> Session {
        let s = scenario::load(
            "brake_test",
            &[
                "wheels.mode=torque".into(),
                "initial.v=0".into(),
                "controller.value=[1, 1]".into(),
            ],
        )
        .unwrap();
        Session::new(s)
    }

    #[test]
    fn an_edit_takes_effect_at_the_next_step() {
        let mut session = open_loop();
        session.step_once();
        assert_eq!(session.history().last().unwrap().torque, Some([1.0, 1.0]));
        session.edit("controller.value=[7, -3]".into());
        assert_eq!(
            session.sim().scenario().controller.value,
            [1.0, 1.0],
            "queued, not applied yet"
        );
        assert_eq!(
            session.scenario.controller.value,
            [7.0, -3.0],
            "kept for saving"
        );
        session.step_once();
        assert_eq!(session.history().last().unwrap().torque, Some([7.0, -3.0]));
        assert_eq!(session.sim().edits().len(), 1);
    }

    #[test]
    fn a_bad_edit_is_refused_with_a_reason_and_changes_nothing() {
        let mut session = open_loop();
        let before = session.scenario.clone();
        session.edit("terrain.mu=-1".into());
        assert_eq!(session.scenario, before);
        let error = session.edit_error.clone().unwrap();
        assert!(
            error.contains("terrain.mu") && error.contains("allowed"),
            "{error}"
        );
        session.edit("controller.k=NaN".into());
        assert!(session.edit_error.is_some());
    }

    #[test]
    fn playback_runs_fixed_steps_with_a_cap_per_frame() {
        let mut session = open_loop();
        session.set_playing(true);
        session.advance(0.1); // 100 steps at 1×
        assert!(
            (session.time() - 0.1).abs() < 1.5e-3,
            "t = {}",
            session.time()
        );
        session.speed = Speed::Factor(10.0);
        session.advance(10.0); // clamped to 0.25 s × 10 = 2.5 s, capped at 2000 steps
        assert!(session.time() <= 0.1 + 2.0 + 1e-9, "t = {}", session.time());
        session.set_playing(false);
        let t = session.time();
        session.advance(1.0);
        assert_eq!(session.time(), t, "paused");
    }

    #[test]
    fn seeking_back_replays_the_run_and_a_new_edit_rewrites_its_future() {
        let mut session = open_loop();
        session.run_until(0.2);
        session.edit("controller.value=[5, 5]".into());
        session.run_until(0.5);
        session.edit("controller.value=[-2, 2]".into());
        session.run_until(1.0);
        let before: Vec<_> = session.history().rows().collect();
        session.seek(0.6);
        assert!((session.time() - 0.6).abs() < 1e-9);
        let after: Vec<_> = session.history().rows().collect();
        assert_eq!(
            &before[..after.len()],
            &after[..],
            "the replay is the same run"
        );
        assert_eq!(
            session.sim().edits().len(),
            2,
            "both edits were before 0.6 s"
        );
        session.seek(0.3);
        assert_eq!(
            session.sim().edits().len(),
            1,
            "the edit at 0.5 s is not reached yet"
        );
        assert_eq!(session.scenario.controller.value, [5.0, 5.0]);
        // Playing on replays the recorded future …
        session.run_until(1.0);
        let replayed: Vec<_> = session.history().rows().collect();
        assert_eq!(replayed, before, "the same run again");
        // … until a new edit rewrites it.
        session.seek(0.3);
        session.edit("controller.value=[1, 1]".into());
        session.run_until(1.0);
        assert_eq!(session.sim().edits().len(), 2);
        assert_eq!(session.history().last().unwrap().torque, Some([1.0, 1.0]));
    }

    /// The downhill arrow follows a slope edit at once, paused, as a painted patch does, and
    /// level ground has none.
    #[test]
    fn a_slope_edit_shows_in_the_view_while_paused() {
        let mut session = Session::new(scenario::load("hillside", &[]).unwrap());
        let slope = session.view().slope.expect("hillside is tilted");
        assert!((slope.angle.sin() - 0.25).abs() < 1e-12, "sin α = 0.25");
        session.edit("terrain.slope_direction=1.0".into());
        assert_eq!(session.view().slope.map(|s| s.downhill), Some(1.0));
        session.edit("terrain.slope_angle=0".into());
        assert_eq!(session.view().slope, None);
        assert_eq!(open_loop().view().slope, None);
    }

    #[test]
    fn a_saved_session_replays_bit_for_bit() {
        let mut session = open_loop();
        session.run_until(0.25);
        session.edit("controller.value=[9, 1]".into());
        session.edit("terrain.mu=0.3".into());
        session.run_until(0.7);
        let text = session.record().to_toml().unwrap();
        let record = SessionRecord::from_toml("test", &text).unwrap();
        let replay = Session::replay_record(&record).unwrap();
        let a: Vec<_> = session.history().rows().collect();
        let b: Vec<_> = replay.history().rows().collect();
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(
                x.cells().map(|c| c.map(f64::to_bits)),
                y.cells().map(|c| c.map(f64::to_bits))
            );
        }
    }

    #[test]
    fn a_variant_that_refuses_an_edit_says_so_and_a_new_scenario_ends_it() {
        let mut session = open_loop();
        session.compare(vec!["dt=0.01".into()]).unwrap();
        // ω_o·dt = 2 is refused by the variant (dt = 10 ms), accepted at dt = 1 ms.
        session.edit("controller.kind=geso".into());
        session.edit("controller.omega_o=200".into());
        session.run_until(0.1);
        let refused = session
            .variant()
            .unwrap()
            .refused
            .clone()
            .unwrap_or_default();
        assert!(refused.contains("omega_o"), "{refused}");
        session.load(scenario::load("seed000_s1", &[]).unwrap());
        assert!(
            session.variant().is_none(),
            "the comparison ends with its scenario"
        );
    }

    #[test]
    fn a_variant_runs_beside_in_its_own_world_and_shares_edits() {
        let mut session = open_loop();
        session
            .compare(vec!["controller.value=[3, 3]".into()])
            .unwrap();
        session.run_until(0.5);
        let v = session.variant().unwrap();
        assert_eq!(v.history().len(), session.history().len(), "lockstep");
        assert_eq!(v.history().last().unwrap().torque, Some([3.0, 3.0]));
        assert_eq!(session.history().last().unwrap().torque, Some([1.0, 1.0]));
        // Both robots start at the same pose: in one world they would collide.
        assert!(v.history().last().unwrap().pose[0] > session.history().last().unwrap().pose[0]);
        // A terrain edit reaches both; an edit of the variant's own key only the main robot.
        session.edit("terrain.mu=0.2".into());
        session.edit("controller.value=[2, 2]".into());
        session.run_until(0.6);
        assert_eq!(
            session.variant().unwrap().history().last().unwrap().torque,
            Some([3.0, 3.0])
        );
        assert_eq!(session.history().last().unwrap().torque, Some([2.0, 2.0]));
        assert!(session.compare(vec!["robot.mc=-1".into()]).is_err());
        session.stop_comparing();
        assert!(session.variant().is_none());
    }

    #[test]
    fn a_robot_edit_waits_for_a_reset() {
        let mut session = open_loop();
        session.edit("robot.mc=40".into());
        session.step_once();
        assert!(session.reset_needed);
        session.reset();
        assert!(!session.reset_needed);
        let crate::scenario::RobotConfig::DiffDrive(r) = &session.sim().scenario().robot else {
            panic!()
        };
        assert_eq!(r.mc, 40.0);
    }
}
