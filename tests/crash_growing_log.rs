//! A log read while it is written: `railvti analyze` (the record path and
//! `--from-channels`) on the `.partial` of a running `simulate`, again and
//! again as it grows, gives partial results (exit 0 with a damage note) or
//! refuses it as bad input (exit 2), and never crashes (exit 101 or a signal).
//! (A read in the instant between the writer finishing the file and renaming
//! it finds a whole log: exit 0, and the runs table says `complete`.)

use std::fs;
use std::process::{Command, Stdio};

use crate::common::run;
use run::{railvti, s, temp_dir, text};

#[test]
fn analyze_on_a_growing_partial_gives_partial_results_never_a_crash() {
    /// Reads (twice each: records and `--from-channels`) while the log grows.
    const READS: usize = 12;
    let dir = temp_dir("crash", "growing");
    let path = dir.join("run.mcap");
    let partial = dir.join("run.mcap.partial");
    let mut writer = Command::new(env!("CARGO_BIN_EXE_railvti"))
        .args(["simulate", "-q", "-o", s(&path)])
        // Slow and sparsely logged: a run long in steps whose log stays small
        // enough to be read many times while it grows, in chunks of 16 KiB
        // so that it grows in many steps however fast the machine.
        .args(["--set", "vehicle.speed_kmh=12"])
        .args(["--set", "output.chunk_size_kib=16"])
        .args(["--set", "output.vehicle_every_n_steps=10"])
        .args(["--set", "output.contact_every_n_steps=10"])
        .args(["--set", "output.probes_every_n_steps=10"])
        .args(["--set", "output.solver_every_n_steps=10"])
        .args(["--set", "output.deflection_rate_hz=50"])
        .args(["--set", "output.scene_rate_hz=10"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (mut partial_results, mut finished_reads, mut refused, mut sizes) = (0, 0, 0, Vec::new());
    let mut last_size = 0;
    // Each time the partial has grown, the writer is stopped (SIGSTOP) while
    // analyze reads it twice, then continued: the reads are synchronised on
    // the bytes written, not on the clock, and a fast machine cannot outrun them.
    while sizes.len() < READS {
        let grown = || fs::metadata(&partial).ok().filter(|m| m.len() > last_size);
        let Ok(_) = run::wait_for_event(&mut writer, grown) else {
            break;
        };
        run::signal(&writer, libc::SIGSTOP);
        let Ok(m) = fs::metadata(&partial) else {
            // finished and renamed between the look and the stop
            run::signal(&writer, libc::SIGCONT);
            break;
        };
        for extra in [&[][..], &["--from-channels"][..]] {
            let mut args = vec!["analyze", s(&partial)];
            args.extend(extra);
            let o = railvti(&args);
            let code = o.status.code();
            assert!(
                code.is_some(),
                "analyze {extra:?} of a {}-byte partial was killed by a signal: {}",
                m.len(),
                text(&o)
            );
            match code {
                Some(0) => {
                    let err = run::stderr(&o);
                    if err.contains("truncated") || err.contains("damaged") {
                        // Written on: the file read had no end yet, and says so.
                        partial_results += 1;
                    } else {
                        // Or it had: the writer finishes the file (summary
                        // section, footer) before it renames it, so a read
                        // just then finds a whole log under the .partial
                        // name, and the runs table says it is one.
                        let stdout = String::from_utf8_lossy(&o.stdout);
                        let row = stdout
                            .lines()
                            .find(|l| l.trim_start().starts_with("run.mcap.partial "));
                        assert!(
                            row.is_some_and(|r| {
                                let cells: Vec<&str> = r.split_whitespace().collect();
                                cells.get(2) == Some(&"complete") && cells.get(3) == Some(&"true")
                            }),
                            "analyze {extra:?} of a {}-byte partial: exit 0 without a damage note, yet not a complete log: {}",
                            m.len(),
                            text(&o)
                        );
                        finished_reads += 1;
                    }
                }
                Some(2) => {
                    assert!(
                        run::stderr(&o).contains(s(&partial)),
                        "exit 2 names the file: {}",
                        text(&o)
                    );
                    refused += 1;
                }
                _ => panic!(
                    "analyze {extra:?} of a {}-byte partial: {}",
                    m.len(),
                    text(&o)
                ),
            }
        }
        run::signal(&writer, libc::SIGCONT);
        last_size = m.len();
        sizes.push(m.len());
    }
    let o = writer.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    eprintln!(
        "{} reads of the growing partial ({} to {} bytes): {partial_results} partial results, {finished_reads} of the file just finished, {refused} refused",
        2 * sizes.len(),
        sizes.first().unwrap_or(&0),
        sizes.last().unwrap_or(&0)
    );
    assert_eq!(
        sizes.len(),
        READS,
        "the run ended before the partial had been read {READS} times while it grew"
    );
    assert!(
        sizes.first() < sizes.last(),
        "the partial grew between the reads: {sizes:?}"
    );
    assert!(partial_results > 0, "no read gave partial results");
    // And the finished log reads whole.
    let o = railvti(&["analyze", s(&path)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(!run::stderr(&o).contains("truncated"), "{}", text(&o));
    fs::remove_dir_all(&dir).unwrap();
}
