//! Every shell command shown in README.md and docs/*.md runs (docs/testing.md,
//! "The docs' commands"): the commands of each file's ```sh, ```bash and
//! ```console blocks run in order, in one fresh folder per file holding a copy
//! of `samples/`, with `railvti` (and `cargo run --release --`) the built
//! binary. Each must exit 0, or the code its line names (`# exit N`); a line
//! ending in `# long` is not run. Every relative link of these files leads to
//! a file (and a heading) that exists.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::Instant;

use crate::common::run::{temp_dir, utf8};

/// The marker of a command the test does not run: it takes minutes, needs
/// the network, a service or a tool railvti does not install, or a person.
const LONG: &str = "# long";

/// The marker of a command shown failing on purpose: `# exit N` at the end.
const EXIT: &str = "# exit ";

/// `cargo run --release --` in a doc is the built binary.
const CARGO_RUN: &str = "cargo run --release --";

/// The repository's root.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and docs/*.md, relative to the root, in a fixed order.
fn doc_files() -> Vec<PathBuf> {
    let mut docs: Vec<PathBuf> = fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .map(|p| p.strip_prefix(root()).unwrap().to_path_buf())
        .collect();
    docs.sort();
    docs.insert(0, PathBuf::from("README.md"));
    docs
}

/// A command shown in a doc.
#[derive(Debug)]
struct DocCommand {
    /// 1-based line of its first line.
    line: usize,
    /// As shown, continuation lines joined with their backslash-newline.
    text: String,
}

impl DocCommand {
    fn last_line(&self) -> &str {
        self.text.lines().last().unwrap_or("").trim_end()
    }

    fn is_long(&self) -> bool {
        self.last_line().ends_with(LONG)
    }

    /// The exit code the doc expects.
    fn expected_exit(&self) -> i32 {
        let last = self.last_line();
        match last.rfind(EXIT) {
            Some(i) => last[i + EXIT.len()..]
                .trim()
                .parse()
                .unwrap_or_else(|_| panic!("line {}: `{EXIT}N` needs a number", self.line)),
            None => 0,
        }
    }
}

/// Whether a fence's info string opens a shell block (and whether a
/// console one, whose commands are the `$ ` lines).
fn shell_kind(info: &str) -> Option<bool> {
    match info.split_whitespace().next() {
        Some("sh" | "bash" | "shell") => Some(false),
        Some("console") => Some(true),
        _ => None,
    }
}

/// The commands of every shell block of `text`: comment and blank lines
/// left out, a line ending in `\` joined with the next.
fn commands(text: &str) -> Vec<DocCommand> {
    let mut out = Vec::new();
    // None outside a fence; Some(None) in a fence of another language;
    // Some(Some(console)) in a shell block.
    let mut fence: Option<Option<bool>> = None;
    let mut open: Option<DocCommand> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        match fence {
            None => {
                if let Some(info) = line.strip_prefix("```") {
                    fence = Some(shell_kind(info));
                }
                continue;
            }
            Some(kind) => {
                if line.starts_with("```") {
                    assert!(
                        open.is_none(),
                        "line {}: a block ends inside a continued command",
                        i + 1
                    );
                    fence = None;
                    continue;
                }
                let Some(console) = kind else { continue };
                if let Some(cmd) = open.as_mut() {
                    cmd.text.push('\n');
                    cmd.text.push_str(line);
                    if !line.ends_with('\\') {
                        out.push(open.take().unwrap());
                    }
                    continue;
                }
                let line = if console {
                    match line.strip_prefix("$ ") {
                        Some(l) => l,
                        None => continue,
                    }
                } else {
                    line
                };
                if line.is_empty() || line.starts_with('#') {
                    continue;
                }
                let cmd = DocCommand {
                    line: i + 1,
                    text: line.to_string(),
                };
                if line.ends_with('\\') {
                    open = Some(cmd);
                } else {
                    out.push(cmd);
                }
            }
        }
    }
    assert!(fence.is_none(), "a fenced block is not closed");
    out
}

/// Copies the folder `from` into `to`, recursively.
fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// What one doc's commands gave.
struct Outcome {
    ran: usize,
    long: Vec<String>,
    failures: Vec<String>,
    /// Where the outputs of a doc with failures are kept.
    kept: Option<PathBuf>,
}

/// The last `n` lines of `s`.
fn tail(s: &str, n: usize) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

/// Runs the commands of `doc` in order in a fresh folder with a copy of
/// `samples/`, `railvti` first on PATH.
fn run_doc(doc: &Path) -> Outcome {
    let name = doc.to_str().unwrap().replace(['/', '.'], "-");
    let dir = temp_dir("docs_commands", &name);
    copy_dir(&root().join("samples"), &dir.join("samples"));
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_railvti")).parent().unwrap();
    let path = std::env::join_paths(std::iter::once(bin_dir.to_path_buf()).chain(
        std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()),
    ))
    .unwrap();
    let text = fs::read_to_string(root().join(doc)).unwrap();
    let mut outcome = Outcome {
        ran: 0,
        long: Vec::new(),
        failures: Vec::new(),
        kept: None,
    };
    for cmd in commands(&text) {
        let at = format!("{}:{}", doc.display(), cmd.line);
        if cmd.is_long() {
            outcome.long.push(format!("{at}: {}", cmd.text));
            continue;
        }
        let expected = cmd.expected_exit();
        let script = cmd.text.replace(CARGO_RUN, "railvti");
        let out = Command::new("bash")
            .arg("-c")
            .arg(&script)
            .current_dir(&dir)
            .env("PATH", &path)
            .stdin(Stdio::null())
            .output()
            .expect("bash runs");
        outcome.ran += 1;
        if out.status.code() != Some(expected) {
            let got = out
                .status
                .code()
                .map_or_else(|| format!("{}", out.status), |c| format!("exit {c}"));
            outcome.failures.push(format!(
                "{at}: `{}`\n  {got}, the doc expects exit {expected}\n  stderr (last lines):\n{}\n  stdout (last lines):\n{}",
                cmd.text,
                tail(&utf8(&out.stderr), 30),
                tail(&utf8(&out.stdout), 10),
            ));
        }
    }
    if outcome.failures.is_empty() {
        let _ = fs::remove_dir_all(&dir);
    } else {
        outcome.kept = Some(dir);
    }
    outcome
}

#[test]
fn every_shell_command_in_the_readme_and_docs_runs() {
    let start = Instant::now();
    let docs = doc_files();
    let queue = Mutex::new(docs.iter());
    let outcomes = Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().min(4));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let Some(doc) = queue.lock().unwrap().next() else {
                        break;
                    };
                    let o = run_doc(doc);
                    outcomes.lock().unwrap().push((doc.clone(), o));
                }
            });
        }
    });
    let mut outcomes = outcomes.into_inner().unwrap();
    outcomes.sort_by(|a, b| a.0.cmp(&b.0));
    let ran: usize = outcomes.iter().map(|(_, o)| o.ran).sum();
    let long: Vec<&String> = outcomes.iter().flat_map(|(_, o)| &o.long).collect();
    let failures: Vec<&String> = outcomes.iter().flat_map(|(_, o)| &o.failures).collect();
    println!(
        "docs_commands: {ran} commands of {} files ran in {:.1} s; {} marked long:",
        docs.len(),
        start.elapsed().as_secs_f64(),
        long.len()
    );
    for l in &long {
        println!("  {l}");
    }
    let kept: Vec<String> = outcomes
        .iter()
        .filter_map(|(doc, o)| Some(format!("{}: {}", doc.display(), o.kept.as_ref()?.display())))
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {ran} doc commands failed:\n\n{}\n\noutputs kept in:\n  {}",
        failures.len(),
        failures
            .iter()
            .map(|f| f.as_str())
            .collect::<Vec<_>>()
            .join("\n\n"),
        kept.join("\n  ")
    );
    // The parser found the commands: the README alone shows more than ten.
    assert!(
        ran > 40,
        "only {ran} commands found: is the block parser broken?"
    );
}

#[test]
fn the_block_parser_reads_what_the_docs_show() {
    let text = "intro\n```sh\n# a comment\nrailvti a  # note\n\nrailvti b \\\n  --c\nslow  # long\nbad  # exit 2\n```\n```python\nnot shell\n```\n```console\n$ railvti d\noutput\n```\n  ```bash\n  railvti e\n  ```\n";
    let c = commands(text);
    let shown: Vec<(usize, &str)> = c.iter().map(|c| (c.line, c.text.as_str())).collect();
    assert_eq!(
        shown,
        [
            (4, "railvti a  # note"),
            (6, "railvti b \\\n--c"),
            (8, "slow  # long"),
            (9, "bad  # exit 2"),
            (15, "railvti d"),
            (19, "railvti e"),
        ]
    );
    assert!(c[2].is_long() && !c[0].is_long());
    assert_eq!((c[0].expected_exit(), c[3].expected_exit()), (0, 2));
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces
/// to hyphens.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown file's headings (outside fenced blocks).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut fenced = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.insert(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// The targets of the inline links and images of `text` (outside fenced
/// blocks and code spans), with their lines.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        // code spans hold no links
        let prose: String = line
            .split('`')
            .enumerate()
            .filter(|(k, _)| k % 2 == 0)
            .map(|(_, p)| p)
            .collect::<Vec<_>>()
            .join(" ");
        let mut rest = prose.as_str();
        while let Some(k) = rest.find("](") {
            rest = &rest[k + 2..];
            if let Some(end) = rest.find(')') {
                out.push((i + 1, rest[..end].to_string()));
                rest = &rest[end..];
            }
        }
    }
    out
}

#[test]
fn every_relative_link_in_the_readme_and_docs_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for doc in doc_files() {
        let text = fs::read_to_string(root().join(&doc)).unwrap();
        let base = root().join(&doc).parent().unwrap().to_path_buf();
        for (line, target) in links(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let file = if path.is_empty() {
                root().join(&doc)
            } else {
                base.join(path)
            };
            if !file.exists() {
                broken.push(format!(
                    "{}:{line}: `{target}`: no file {}",
                    doc.display(),
                    file.display()
                ));
                continue;
            }
            if let Some(a) = anchor
                && file.extension().is_some_and(|e| e == "md")
                && !anchors(&fs::read_to_string(&file).unwrap()).contains(a)
            {
                broken.push(format!(
                    "{}:{line}: `{target}`: no heading with the anchor `{a}` in {}",
                    doc.display(),
                    file.display()
                ));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(checked > 50, "only {checked} relative links found");
}

#[test]
fn anchors_are_githubs() {
    assert_eq!(
        slug(" Peaks the run records (`railvti.peaks`)"),
        "peaks-the-run-records-railvtipeaks"
    );
    assert_eq!(slug(" The docs' commands"), "the-docs-commands");
    assert_eq!(
        slug(" Non-uniform track: transitions, hanging sleepers, rail joints"),
        "non-uniform-track-transitions-hanging-sleepers-rail-joints"
    );
}
