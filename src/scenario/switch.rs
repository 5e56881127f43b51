//! A switch of kind (`controller.kind`, `reference.kind`, `robot.kind`, `plant.kind`): what
//! happens to the keys that the old kinds read and the new ones do not.
//!
//! - A key that the scenario's file or built-in wrote, and the new kinds do not read, leaves the
//!   scenario without a word: it moves to a stash, and comes back if a later switch returns to
//!   kinds that read it (the window's controller menu, there and back, keeps a lesson's gains).
//! - A key that the user set (`--set`, the window, Python), and the new kinds do not read, is
//!   named in a warning: a gain of another controller stays (the switch back finds it), a field
//!   that the new robot, reference or plant has no place for is dropped.
//!
//! Without a switch the rules of [`super::params::check_explicit`] hold unchanged: a file's key
//! that the plant ignores is an error, a gain that the controller does not read a warning.

use std::collections::BTreeSet;

use super::kinds::Kinds;
use super::params::{self, Applies, PARAMS};
use super::schema::Edits;

impl Edits {
    /// Records that the user set `key`.
    pub fn set_by_user(&mut self, key: &str) {
        self.user.insert(params::base_key(key).to_string());
    }

    /// True if the user set `key` (or an element of it).
    pub fn is_user(&self, key: &str) -> bool {
        self.user.contains(params::base_key(key))
    }

    /// Applies the switch from `before` to the kinds that `source` now names: the file's unread
    /// keys go to the stash, the stash's keys that the new kinds read come back, and the user's
    /// keys with no place under the new kinds are dropped and recorded.
    pub fn switch(&mut self, source: &mut toml::Table, before: Kinds) {
        self.dropped.clear();
        self.written_controller.get_or_insert(before.controller);
        let after = params::kinds_of(source);
        if after == before {
            return;
        }
        let mut seen = BTreeSet::new();
        for row in PARAMS {
            if !seen.insert(row.key) {
                continue;
            }
            let Some(value) = params::lookup(source, row.key).cloned() else {
                continue;
            };
            let read = params::find(row.key, after)
                .filter(|p| p.belongs(after))
                .map(|p| p.applies(after));
            match (self.is_user(row.key), read) {
                (_, Some(Applies::Used)) => {}
                (false, _) => {
                    remove(source, row.key);
                    insert(&mut self.stash, row.key, value);
                }
                (true, Some(Applies::UnusedByController)) => {}
                (true, Some(Applies::Ignored(why))) => {
                    remove(source, row.key);
                    self.dropped
                        .push(format!("{} was set but is dropped: {why}", row.key));
                }
                (true, None) => {
                    remove(source, row.key);
                    self.dropped.push(format!(
                        "{} was set but is dropped: {} has no such key",
                        row.key,
                        owner(row.key, after)
                    ));
                }
            }
        }
        for (key, modelled) in params::STRUCTURE {
            let Some(value) = params::lookup(source, key).cloned() else {
                continue;
            };
            if modelled(after.plant_uses()) {
                continue;
            }
            remove(source, key);
            if self.is_user(key) {
                self.dropped.push(format!(
                    "{key} was set but is dropped: plant.kind = {} does not model it",
                    after.plant.name()
                ));
            } else {
                insert(&mut self.stash, key, value);
            }
        }
        self.restore(source, after);
    }

    /// Moves back the stashed keys that `kinds` read and `source` does not set.
    fn restore(&mut self, source: &mut toml::Table, kinds: Kinds) {
        let mut seen = BTreeSet::new();
        for row in PARAMS {
            if !seen.insert(row.key) || params::lookup(source, row.key).is_some() {
                continue;
            }
            let reads = params::find(row.key, kinds)
                .is_some_and(|p| p.belongs(kinds) && p.applies(kinds) == Applies::Used);
            if let (true, Some(value)) = (reads, params::lookup(&self.stash, row.key).cloned()) {
                remove(&mut self.stash, row.key);
                insert(source, row.key, value);
            }
        }
        for (key, modelled) in params::STRUCTURE {
            let back = params::lookup(&self.stash, key).cloned();
            if let (true, Some(value)) = (modelled(kinds.plant_uses()), back) {
                remove(&mut self.stash, key);
                if params::lookup(source, key).is_none() {
                    insert(source, key, value);
                }
            }
        }
    }
}

/// The kind whose section lacks `key`, as `robot.kind = skid_steer`.
fn owner(key: &str, kinds: Kinds) -> String {
    match key.split('.').next() {
        Some("robot") => format!("robot.kind = {}", kinds.robot.name()),
        Some("reference") => format!("reference.kind = {}", kinds.reference.name()),
        Some(section) => format!("[{section}]"),
        None => key.to_string(),
    }
}

/// Removes `key` (`section.field`) from `table`, and its section if that leaves it empty.
fn remove(table: &mut toml::Table, key: &str) {
    let Some((section, field)) = key.split_once('.') else {
        table.remove(key);
        return;
    };
    if let Some(toml::Value::Table(body)) = table.get_mut(section) {
        body.remove(field);
        if body.is_empty() {
            table.remove(section);
        }
    }
}

/// Writes `value` at `key` (`section.field`) in `table`.
fn insert(table: &mut toml::Table, key: &str, value: toml::Value) {
    match key.split_once('.') {
        None => {
            table.insert(key.to_string(), value);
        }
        Some((section, field)) => {
            let body = table
                .entry(section.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(body) = body {
                body.insert(field.to_string(), value);
            }
        }
    }
}
