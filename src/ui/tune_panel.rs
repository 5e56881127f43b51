//! The Tune panel (docs/model.md L): the live gains as parameters with their boxes, the patch
//! μ values and noise seeds as conditions, the aggregate and the budget. "Start" searches on a
//! background thread while the window runs on (in a browser, which has no threads, in slices
//! between frames), "Stop" ends the search, and "Apply" sets the sliders to the tuned gains as a
//! live edit.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use web_time::{Duration, Instant};

use egui::Ui;

use crate::render::palette;
use crate::scenario::params::{Param, Value};
use crate::scenario::{Kinds, Scenario, SensorKind};
use crate::sim::Session;
use crate::sweep::Metric;
use crate::tune::{
    Aggregate, Conditions, Knob, Objective, Optimiser, Outcome, Over, Progress, Sliced, Space,
    search,
};

/// One live gain as a candidate parameter: whether it is searched, and its box.
#[derive(Debug, Clone, PartialEq)]
struct GainBox {
    key: &'static str,
    label: String,
    unit: &'static str,
    on: bool,
    lo: f64,
    hi: f64,
    log: bool,
}

/// A search on its background thread, or a slice at a time.
struct Job {
    progress: Arc<Mutex<Option<Progress>>>,
    stop: Arc<AtomicBool>,
    work: Work,
    /// The scenario and controller it searches for.
    of: Option<(String, &'static str)>,
}

/// Where a search runs.
enum Work {
    /// On a thread of its own.
    Thread(JoinHandle<Option<(Outcome, Objective)>>),
    /// In slices of [`SLICE`] between frames, where there are no threads (a browser).
    Sliced(Box<Sliced>),
}

/// Whether a search can run on a thread of its own (not in a browser page).
const THREADS: bool = cfg!(not(target_arch = "wasm32"));

/// The time a sliced search takes from each frame.
const SLICE: Duration = Duration::from_millis(30);

/// The optimiser and seed of the panel's search: those `skidpad tune` uses by default.
const OPTIMISER: Optimiser = Optimiser::NelderMead;
const SEED: u64 = 0;

/// What the last search found.
struct Found {
    outcome: Outcome,
    objective: Objective,
    stopped: bool,
}

/// The panel's state between frames.
pub struct TunePanel {
    /// The panel is shown (the top bar's "Tune", or T).
    pub open: bool,
    /// The scenario and controller the boxes were made for.
    for_scenario: Option<(String, &'static str)>,
    gains: Vec<GainBox>,
    /// Per patch, its μ values as text ("0.08, 0.15, 0.3").
    patch_mu: Vec<String>,
    /// Noise seeds as text ("0, 1, 2").
    seeds: String,
    aggregate: Aggregate,
    cvar: f64,
    budget: u32,
    job: Option<Job>,
    found: Option<Found>,
    message: Option<String>,
}

impl Default for TunePanel {
    fn default() -> Self {
        Self {
            open: false,
            for_scenario: None,
            gains: Vec::new(),
            patch_mu: Vec::new(),
            seeds: "0, 1, 2".to_string(),
            aggregate: Aggregate::Mean,
            cvar: 0.25,
            budget: 40,
            job: None,
            found: None,
            message: None,
        }
    }
}

/// The controller gains that can be searched: the live number and vector rows with a slider,
/// whose slider gives the default box.
fn searchable(s: &Scenario) -> Vec<&'static Param> {
    let kinds = Kinds::of(s);
    super::control_rows(s, "controller")
        .into_iter()
        .filter(|p| p.live && p.slider.is_some())
        .filter(|p| matches!(p.default_for(kinds), Value::Number(_) | Value::List(_)))
        .collect()
}

impl TunePanel {
    /// Remakes the boxes when another scenario or controller is shown, and the μ lists when
    /// the patches come or go.
    fn follow(&mut self, s: &Scenario) {
        if self.patch_mu.len() != s.terrain.patches.len() {
            self.patch_mu = s
                .terrain
                .patches
                .iter()
                .map(|p| p.ground().0.map_or_else(String::new, |mu| format!("{mu}")))
                .collect();
        }
        let now = (s.name.clone(), s.controller.kind.name());
        if self.for_scenario.as_ref() == Some(&now) {
            return;
        }
        self.for_scenario = Some(now);
        // A search for the scenario before has nothing to apply here.
        if let Some(job) = &self.job {
            job.stop.store(true, Ordering::Relaxed);
        }
        self.gains = searchable(s)
            .into_iter()
            .filter_map(|p| {
                let slider = p.slider?;
                Some(GainBox {
                    key: p.key,
                    label: p.labels.join(", "),
                    unit: p.unit,
                    on: false,
                    lo: slider.lo.max(p.range.lo),
                    hi: slider.hi,
                    log: slider.log,
                })
            })
            .collect();
        self.found = None;
    }

    /// True while a search runs.
    pub fn running(&self) -> bool {
        self.job.is_some()
    }

    /// The conditions the panel names: one axis per patch with more than one μ, and the noise
    /// seeds where the robot has onboard sensors.
    fn conditions(&self, s: &Scenario) -> Result<Vec<Over>, String> {
        let mut axes = Vec::new();
        for (i, (patch, text)) in s.terrain.patches.iter().zip(&self.patch_mu).enumerate() {
            // A patch that names a surface keeps it: the search varies bare μ only.
            let Some(mu) = patch.ground().0 else {
                continue;
            };
            let over = Over::parse(&format!("terrain.patches.{i}.mu={}", text.trim()))?;
            if over.values.len() > 1 || over.values[0] != format!("{mu}") {
                axes.push(over);
            }
        }
        if s.sensors.kind == SensorKind::Onboard && !self.seeds.trim().is_empty() {
            axes.push(Over::parse(&format!("sensors.seed={}", self.seeds.trim()))?);
        }
        Ok(axes)
    }

    /// Builds the objective from the panel and starts the search on a thread.
    fn start(&mut self, s: &Scenario) -> Result<(), String> {
        let knobs: Vec<Knob> = self
            .gains
            .iter()
            .filter(|g| g.on)
            .map(|g| {
                Knob::parse(&format!(
                    "{}={}:{}{}",
                    g.key,
                    g.lo,
                    g.hi,
                    if g.log { ":log" } else { "" }
                ))
            })
            .collect::<Result<_, _>>()?;
        if knobs.is_empty() {
            return Err("tick at least one gain to search".to_string());
        }
        let space = Space::new(knobs, s).map_err(|e| e.to_string())?;
        let conditions = Conditions::new(self.conditions(s)?)?;
        let aggregate = match self.aggregate {
            Aggregate::Cvar(_) => Aggregate::Cvar(self.cvar),
            other => other,
        };
        let objective = Objective::new(
            s.clone(),
            space,
            conditions.overrides(),
            Metric::RmsEPos,
            aggregate,
        )
        .map_err(|e| e.to_string())?;
        let progress = Arc::new(Mutex::new(None));
        let stop = Arc::new(AtomicBool::new(false));
        let budget = self.budget as usize;
        let work = if THREADS {
            let (shared, halt) = (progress.clone(), stop.clone());
            Work::Thread(std::thread::spawn(move || {
                let report = |p: Progress| {
                    *shared.lock().unwrap_or_else(|e| e.into_inner()) = Some(p);
                };
                let stopped = || halt.load(Ordering::Relaxed);
                let candidates = search(&objective, OPTIMISER, budget, SEED, &report, &stopped);
                Outcome::of(candidates).map(|outcome| (outcome, objective))
            }))
        } else {
            Work::Sliced(Box::new(Sliced::new(objective, OPTIMISER, budget, SEED)))
        };
        self.job = Some(Job {
            progress,
            stop,
            work,
            of: self.for_scenario.clone(),
        });
        self.found = None;
        self.message = None;
        Ok(())
    }

    /// Runs a sliced search for a slice, and collects a finished search.
    fn poll(&mut self) {
        let finished = match self.job.as_mut() {
            None => return,
            Some(Job {
                work: Work::Thread(handle),
                ..
            }) => handle.is_finished(),
            Some(Job {
                work: Work::Sliced(search),
                progress,
                stop,
                ..
            }) => {
                let until = Instant::now() + SLICE;
                while !search.finished() && !stop.load(Ordering::Relaxed) && Instant::now() < until
                {
                    let p = search.slice(1);
                    *progress.lock().unwrap_or_else(|e| e.into_inner()) = Some(p);
                }
                search.finished() || stop.load(Ordering::Relaxed)
            }
        };
        if !finished {
            return;
        }
        let Some(job) = self.job.take() else { return };
        let stopped = job.stop.load(Ordering::Relaxed);
        if job.of != self.for_scenario {
            self.message = Some("another scenario or controller: the search was dropped".into());
            return;
        }
        let result = match job.work {
            Work::Thread(handle) => handle.join(),
            Work::Sliced(search) => {
                let (objective, candidates) = search.into_parts();
                Ok(Outcome::of(candidates).map(|outcome| (outcome, objective)))
            }
        };
        match result {
            Ok(Some((outcome, objective))) => {
                self.found = Some(Found {
                    outcome,
                    objective,
                    stopped,
                });
            }
            Ok(None) => {
                self.message = Some("every candidate diverged: widen or move the box".into())
            }
            Err(_) => self.message = Some("the search failed (a bug): see the log".into()),
        }
    }

    /// The live edits that set the tuned gains.
    pub fn tuned_edits(&self) -> Option<Vec<String>> {
        let found = self.found.as_ref()?;
        Some(found.objective.space.overrides(&found.outcome.tuned().y))
    }
}

/// Where the panel sits: beside the controls, over the scene's top left corner [points].
const PLACE: [f32; 2] = [310.0, 40.0];
/// The panel's width [points].
const WIDTH: f32 = 400.0;

/// Draws the panel as a window of its own while it is open; a search runs on whether it is
/// shown or not.
pub fn show(ctx: &egui::Context, panel: &mut TunePanel, session: &mut Session) {
    panel.follow(&session.scenario);
    panel.poll();
    if panel.running() {
        ctx.request_repaint_after(Duration::from_millis(if THREADS { 100 } else { 0 }));
    }
    let mut open = panel.open;
    egui::Window::new("Tune")
        .open(&mut open)
        .anchor(egui::Align2::LEFT_TOP, PLACE)
        .auto_sized()
        .collapsible(false)
        .show(ctx, |ui| {
            // Text wraps at the panel's width; the height follows the contents.
            ui.set_max_width(WIDTH);
            body(ui, panel, session);
        });
    panel.open = open;
}

fn body(ui: &mut Ui, panel: &mut TunePanel, session: &mut Session) {
    let s = session.scenario.clone();
    let idle = !panel.running();
    ui.label(
        egui::RichText::new(
            "Gains that hold across conditions: every candidate runs every condition with the \
             same seeds, scored by RMS e_pos (model.md L).",
        )
        .size(12.0),
    );
    if panel.gains.is_empty() {
        ui.label("this controller has no live gains to search");
        return;
    }
    ui.add_enabled_ui(idle, |ui| {
        egui::Grid::new("tune gains").num_columns(4).show(ui, |ui| {
            for g in &mut panel.gains {
                ui.checkbox(&mut g.on, &g.label)
                    .on_hover_text(format!("search {} in this box", g.key));
                let speed = (g.hi - g.lo) / 200.0;
                ui.add(egui::DragValue::new(&mut g.lo).speed(speed).prefix("from "));
                ui.add(
                    egui::DragValue::new(&mut g.hi)
                        .speed(speed)
                        .prefix("to ")
                        .suffix(format!(" {}", g.unit)),
                );
                ui.checkbox(&mut g.log, "log");
                ui.end_row();
            }
        });
        for (i, (text, patch)) in panel
            .patch_mu
            .iter_mut()
            .zip(&s.terrain.patches)
            .enumerate()
        {
            if let (_, Some(surface)) = patch.ground() {
                ui.label(format!("patch {}: {surface}, kept", i + 1));
                continue;
            }
            ui.horizontal(|ui| {
                ui.label(format!("μ patch {}", i + 1));
                ui.text_edit_singleline(text)
                    .on_hover_text("the patch's friction values to run, comma-separated");
            });
        }
        if s.sensors.kind == SensorKind::Onboard {
            ui.horizontal(|ui| {
                ui.label("noise seeds");
                ui.text_edit_singleline(&mut panel.seeds)
                    .on_hover_text("sensors.seed values to run, comma-separated");
            });
        }
        ui.horizontal(|ui| {
            ui.label("aggregate");
            ui.selectable_value(&mut panel.aggregate, Aggregate::Mean, "mean");
            ui.selectable_value(&mut panel.aggregate, Aggregate::Max, "worst case");
            let is_cvar = matches!(panel.aggregate, Aggregate::Cvar(_));
            if ui.selectable_label(is_cvar, "CVaR").clicked() {
                panel.aggregate = Aggregate::Cvar(panel.cvar);
            }
            if is_cvar {
                ui.add(
                    egui::DragValue::new(&mut panel.cvar)
                        .range(0.01..=1.0)
                        .speed(0.01)
                        .prefix("worst "),
                );
            }
        });
        ui.add(
            egui::Slider::new(&mut panel.budget, 5..=500)
                .logarithmic(true)
                .text("budget (candidates)"),
        );
    });
    ui.horizontal(|ui| {
        if idle {
            if ui
                .button("Start")
                .on_hover_text(if THREADS {
                    "search on background threads"
                } else {
                    "search between frames (a page has no threads)"
                })
                .clicked()
                && let Err(e) = panel.start(&s)
            {
                panel.message = Some(e);
            }
        } else if ui.button("Stop").clicked()
            && let Some(job) = &panel.job
        {
            job.stop.store(true, Ordering::Relaxed);
        }
        let can_apply = idle && panel.found.is_some();
        if ui
            .add_enabled(can_apply, egui::Button::new("Apply"))
            .on_hover_text("set the sliders to the tuned gains")
            .clicked()
            && let Some(edits) = panel.tuned_edits()
        {
            for edit in edits {
                session.edit(edit);
            }
        }
    });
    if let Some(job) = &panel.job {
        let progress = *job.progress.lock().unwrap_or_else(|e| e.into_inner());
        let (done, best) = progress.map_or((0, f64::INFINITY), |p| (p.evaluations, p.best));
        let text = if best.is_finite() {
            format!("{done} / {} candidates, best {best:.5} m", panel.budget)
        } else {
            format!("{done} / {} candidates", panel.budget)
        };
        ui.add(egui::ProgressBar::new(done as f32 / panel.budget.max(1) as f32).text(text));
    }
    if let Some(found) = &panel.found {
        let o = &found.outcome;
        let tuned = Outcome::describe(&found.objective, o.tuned());
        let note = if o.chosen == o.best {
            "the best".to_string()
        } else {
            format!(
                "the least aggressive of the {} within 2 % of the best ({:.5} m)",
                o.near_best(),
                o.candidates[o.best].score
            )
        };
        let stopped = if found.stopped {
            " (stopped early)"
        } else {
            ""
        };
        ui.label(format!(
            "{} of {} conditions: {:.5} m, start {:.5} m, after {} candidates{stopped}",
            found.objective.aggregate,
            found.objective.conditions.len(),
            o.tuned().score,
            o.start().score,
            o.candidates.len()
        ));
        ui.label(egui::RichText::new(format!("{tuned}: {note}")).size(12.0));
    }
    if let Some(message) = &panel.message {
        ui.colored_label(palette::VERMILLION, message);
    }
}
