//! Telemetry out: the CSV's time column and cells, `--columns` and `--every`, and MCAP read back
//! with the `mcap` crate against the CSV of the same run.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::{Command, Output};

fn skidpad(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn temp_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

fn run_ok(args: &[&str]) {
    let out = skidpad(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Header and rows of a CSV file, cells as text.
fn read_csv(path: &PathBuf) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// `t` is the step's time as a person writes it, for every row of a 20 s run, and no cell
/// anywhere is `-0`.
#[test]
fn the_time_column_is_exact_and_no_cell_is_negative_zero() {
    let csv = temp_path("telemetry_time.csv");
    run_ok(&["run", "seed000_s1", "--csv", csv.to_str().unwrap()]);
    let (header, rows) = read_csv(&csv);
    assert_eq!(header[0], "t");
    assert_eq!(rows.len(), 20_001);
    for (k, row) in rows.iter().enumerate() {
        let expected = format!("{}", k as f64 / 1000.0);
        assert_eq!(row[0], expected, "row {k}");
        assert!(row.iter().all(|c| c != "-0"), "row {k} holds -0: {row:?}");
    }
    assert_eq!(rows[9][0], "0.009");
    assert_eq!(rows[5000][0], "5");
}

#[test]
fn columns_and_every_keep_what_they_say() {
    let csv = temp_path("telemetry_select.csv");
    run_ok(&[
        "run",
        "seed000_s1",
        "--duration",
        "1",
        "--csv",
        csv.to_str().unwrap(),
        "--columns",
        "e_pos,t,omega",
        "--every",
        "300",
    ]);
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header,
        ["t", "e_pos", "omega"],
        "table order, not the order given"
    );
    let times: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    // 1 s at 1 ms: rows 0 to 1000; every 300th, and the last.
    assert_eq!(times, ["0", "0.3", "0.6", "0.9", "1"]);
    assert!(rows.iter().all(|r| r.len() == 3));
}

#[test]
fn a_bad_column_is_refused_with_the_list() {
    let out = skidpad(&["run", "seed000_s1", "--columns", "t,e_poss"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("e_poss") && err.contains("gamma_used"),
        "{err}"
    );
    let out = skidpad(&["run", "seed000_s1", "--every", "0"]);
    assert_eq!(out.status.code(), Some(2));
}

/// One MCAP message: its log time and its JSON fields.
type Message = (u64, serde_json::Map<String, serde_json::Value>);

/// Every channel and every step of the MCAP file hold the CSV's values; the attachment is the
/// scenario that reproduces the run, and the metadata names it.
#[test]
fn mcap_round_trips_against_the_csv() {
    let (csv, mcap) = (
        temp_path("telemetry_rt.csv"),
        temp_path("telemetry_rt.mcap"),
    );
    run_ok(&[
        "run",
        "ellipse_ice",
        "--duration",
        "2",
        "--csv",
        csv.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
    ]);
    let (header, rows) = read_csv(&csv);
    let bytes = std::fs::read(&mcap).unwrap();
    // Per topic: the messages in order, as JSON objects.
    let mut topics: BTreeMap<String, Vec<Message>> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        assert_eq!(message.channel.message_encoding, "json");
        let schema = message.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let value: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        topics
            .entry(message.channel.topic.clone())
            .or_default()
            .push((message.log_time, value.as_object().unwrap().clone()));
    }
    for topic in [
        "/pose",
        "/velocity",
        "/errors",
        "/torque",
        "/disturbance",
        "/wheels",
        "/slip",
    ] {
        assert!(
            topics.contains_key(topic),
            "no {topic} channel: {:?}",
            topics.keys()
        );
    }
    let mut compared = 0;
    for messages in topics.values() {
        // Each channel sends one message per row in which any of its values applies; here the
        // chosen channels apply at every step.
        for (log_time, fields) in messages {
            let t = fields["t"].as_f64().unwrap();
            let k = (t * 1000.0).round() as usize;
            assert_eq!(*log_time, k as u64 * 1_000_000, "log time = t in ns");
            let row = &rows[k];
            for (name, value) in fields {
                let i = header.iter().position(|h| h == name).unwrap();
                match value.as_f64() {
                    Some(v) => assert_eq!(row[i].parse::<f64>().unwrap(), v, "{name} at t = {t}"),
                    None => assert_eq!(row[i], "", "{name} at t = {t} is null"),
                }
                compared += 1;
            }
        }
    }
    assert!(
        compared > rows.len() * 20,
        "only {compared} values compared"
    );
    assert_eq!(topics["/pose"].len(), rows.len(), "a pose for every step");
    // The attachment reruns to the same table.
    let mut scenario_text = None;
    let mut metadata = None;
    for record in mcap::read::LinearReader::new(&bytes).unwrap() {
        match record.unwrap() {
            mcap::records::Record::Attachment { header, data, .. } => {
                assert_eq!(header.name, "scenario.toml");
                scenario_text = Some(String::from_utf8(data.into_owned()).unwrap());
            }
            mcap::records::Record::Metadata(m) => metadata = Some(m),
            _ => {}
        }
    }
    let attached = temp_path("telemetry_rt_attached.toml");
    std::fs::write(&attached, scenario_text.expect("the scenario is attached")).unwrap();
    let again = temp_path("telemetry_rt_again.csv");
    run_ok(&[
        "run",
        attached.to_str().unwrap(),
        "--csv",
        again.to_str().unwrap(),
    ]);
    assert_eq!(std::fs::read(&again).unwrap(), std::fs::read(&csv).unwrap());
    let metadata = metadata.expect("the run's metadata");
    assert_eq!(metadata.metadata["scenario"], "ellipse_ice");
    assert_eq!(
        metadata.metadata["skidpad_version"],
        env!("CARGO_PKG_VERSION")
    );
}
