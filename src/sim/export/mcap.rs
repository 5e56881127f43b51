//! The telemetry as MCAP, the log format of rosbag2 that Foxglove, PlotJuggler and rerun open:
//! one channel per group of columns (pose, velocity, errors, ICR, torque, command, disturbance,
//! wheels, …), JSON messages with a JSON Schema that gives each field's unit, log time =
//! simulated time in nanoseconds, zstd-compressed chunks, the scenario as an attachment, and the
//! run's metadata.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, McapError, WriteOptions, Writer};

use super::{Selection, Thinning, number};
use crate::scenario::Scenario;
use crate::sim::{Column, Row};

/// One channel: its id and the columns it carries.
struct Channel {
    id: u16,
    columns: Vec<Column>,
    sequence: u32,
}

/// Writes rows as MCAP messages.
pub struct McapWriter<W: Write + Seek> {
    writer: Writer<W>,
    channels: Vec<Channel>,
    thinning: Thinning,
    message: Vec<u8>,
}

/// The channels' topics, in the order of the table.
fn groups(selection: &Selection) -> Vec<(&'static str, Vec<Column>)> {
    let mut groups: Vec<(&'static str, Vec<Column>)> = Vec::new();
    for &column in &selection.columns {
        if column == Column::T {
            continue; // every message carries t
        }
        match groups.iter_mut().find(|(g, _)| *g == column.group()) {
            Some((_, columns)) => columns.push(column),
            None => groups.push((column.group(), vec![column])),
        }
    }
    groups
}

/// The JSON Schema of a channel's messages.
fn schema(columns: &[Column]) -> String {
    let field = |c: Column, kind: &str| {
        format!(
            "\"{}\":{{\"type\":{kind},\"description\":\"{} [{}]\"}}",
            c.name(),
            c.meaning().replace('"', "'"),
            c.unit()
        )
    };
    let mut fields = vec![field(Column::T, "\"number\"")];
    fields.extend(columns.iter().map(|&c| field(c, "[\"number\",\"null\"]")));
    format!(
        "{{\"type\":\"object\",\"properties\":{{{}}},\"required\":[\"t\"]}}",
        fields.join(",")
    )
}

/// zstd-compressed chunks; uncompressed in the web build, which has no zstd (C code).
#[cfg(not(target_arch = "wasm32"))]
const COMPRESSION: Option<Compression> = Some(Compression::Zstd);
#[cfg(target_arch = "wasm32")]
const COMPRESSION: Option<Compression> = None;

impl<W: Write + Seek> McapWriter<W> {
    /// Starts a file on `out` with a channel per group of the selected columns, the scenario
    /// attached and the run's metadata.
    pub fn new(out: W, scenario: &Scenario, selection: &Selection) -> Result<Self, McapError> {
        let mut writer = WriteOptions::new()
            .compression(COMPRESSION)
            .profile("")
            .library(format!("skidpad {}", env!("CARGO_PKG_VERSION")))
            .create(out)?;
        let mut channels = Vec::new();
        for (group, columns) in groups(selection) {
            let schema_id = writer.add_schema(
                &format!("skidpad.{group}"),
                "jsonschema",
                schema(&columns).as_bytes(),
            )?;
            let id =
                writer.add_channel(schema_id, &format!("/{group}"), "json", &BTreeMap::new())?;
            channels.push(Channel {
                id,
                columns,
                sequence: 0,
            });
        }
        let toml = scenario.to_toml().map_err(|e| {
            McapError::Io(std::io::Error::other(format!(
                "cannot attach the scenario: {e}"
            )))
        })?;
        writer.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: "scenario.toml".into(),
            media_type: "application/toml".into(),
            data: toml.into_bytes().into(),
        })?;
        writer.write_metadata(&Metadata {
            name: "skidpad".into(),
            metadata: BTreeMap::from([
                ("scenario".to_string(), scenario.name.clone()),
                (
                    "skidpad_version".to_string(),
                    env!("CARGO_PKG_VERSION").to_string(),
                ),
                (
                    "seed".to_string(),
                    "none: this run draws no random numbers".to_string(),
                ),
                ("dt".to_string(), format!("{}", scenario.dt)),
            ]),
        })?;
        Ok(Self {
            writer,
            channels,
            thinning: Thinning::new(selection.every),
            message: Vec::with_capacity(256),
        })
    }

    /// Writes one row's messages (if `--every` keeps it); a channel whose values are all empty
    /// in this row sends nothing.
    pub fn write(&mut self, row: &Row) -> Result<(), McapError> {
        match self.thinning.offer(row) {
            Some(row) => self.write_messages(row),
            None => Ok(()),
        }
    }

    fn write_messages(&mut self, row: &Row) -> Result<(), McapError> {
        let cells = row.cells();
        let log_time = (row.t * 1e9).round().max(0.0) as u64;
        for channel in &mut self.channels {
            if channel.columns.iter().all(|c| cells[*c as usize].is_none()) {
                continue;
            }
            self.message.clear();
            self.message.extend_from_slice(b"{\"t\":");
            json_number(&mut self.message, row.t);
            for &c in &channel.columns {
                self.message.extend_from_slice(b",\"");
                self.message.extend_from_slice(c.name().as_bytes());
                self.message.extend_from_slice(b"\":");
                match cells[c as usize] {
                    Some(v) => json_number(&mut self.message, v),
                    None => self.message.extend_from_slice(b"null"),
                }
            }
            self.message.push(b'}');
            self.writer.write_to_known_channel(
                &MessageHeader {
                    channel_id: channel.id,
                    sequence: channel.sequence,
                    log_time,
                    publish_time: log_time,
                },
                &self.message,
            )?;
            channel.sequence += 1;
        }
        Ok(())
    }

    /// Writes the last row if `--every` held it back, then the index and summary. Call once.
    pub fn finish(&mut self) -> Result<(), McapError> {
        if let Some(row) = self.thinning.last() {
            self.write_messages(&row)?;
        }
        self.writer.finish().map(|_| ())
    }
}

/// A JSON number: the same text as the CSV (JSON has no NaN or infinity: those are null).
fn json_number(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        number::push(out, v);
    } else {
        out.extend_from_slice(b"null");
    }
}
