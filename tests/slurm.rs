//! The cluster path on a real Slurm (issue 17): `samples/slurm-sweep.sh` on a
//! single-node cluster of Debian's `slurmctld`, `slurmd` and `munge`, run by
//! this test.
//!
//! Where the test runs as root with `apt-get` (CI), it installs `slurmctld`,
//! `slurmd`, `slurm-client` and `munge` unless they are installed already
//! (with a `policy-rc.d` that keeps apt from starting the system's daemons),
//! writes a `slurm.conf` for this machine's CPUs (`slurmd -C`) into a
//! temporary folder, creates a munge key, and starts `munged`, `slurmctld`
//! and `slurmd` as its own child processes on free loopback ports (`SLURM_CONF`
//! points every Slurm command at the file). Then:
//!
//! 1. requests that do not fit the cluster (more CPUs than the node has, a
//!    time over the partition's limit, an unknown partition, a malformed
//!    time) stop with exit 2 and submit nothing;
//! 2. `bash samples/slurm-sweep.sh samples/studies/small.toml OUT 3` with the
//!    default settings: the array and the merge complete, each task ran with
//!    `-j` = its CPUs, and the merged manifest lists every run once as `ok`
//!    with the same peaks as a local `railvti sweep` of the study;
//! 3. the same study with a 20 times finer time step (runs of about 3 s, so
//!    that a task can be caught in the middle of one), one CPU per task,
//!    the partition's whole time limit, and `-- --partition=test
//!    --comment=...` (checked to reach both jobs): task 1 is cancelled (`scancel`: SIGTERM) after its first run and
//!    during its second; the merge reports the interrupted run; the same
//!    command again resumes: the runs finished before keep their logs
//!    (same mtime) and peaks, the tasks report them as already complete, and
//!    the interrupted run is redone. (Their manifest rows' `wall_s` is not
//!    compared: a resumed sweep rebuilds a skipped run's row from its log's
//!    summary, whose wall time is a little shorter than the one the run's
//!    own row had; a local sweep does the same.)
//! 4. the sampling study `samples/studies/sampling-small.toml` (8 samples)
//!    as an array of 2: the merged manifest is a local sweep's, every drawn
//!    value, seed and peak alike.
//!
//! A guard cancels every job and stops every daemon the test started, also
//! when it fails; the test is a child subreaper, so `slurmstepd` and job
//! processes that Slurm detaches are stopped too. Skipped (and passing) where
//! the test is not root, or Slurm is not installed and there is no `apt-get`.

use crate::common::{isolate, needs, run};
use needs::which;

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::net::TcpListener;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

use railvti::sweep::{Manifest, RunState};

const BIN: &str = env!("CARGO_BIN_EXE_railvti");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// The partition's time limit in the test's slurm.conf.
const PARTITION_MAX_TIME: &str = "04:00:00";

/// A line on the real stderr (not captured by the test harness), so a skip
/// and the timings show in a plain `cargo test`.
fn say(text: &str) {
    let _ = writeln!(std::io::stderr(), "slurm test: {text}");
}

const TOOLS: [&str; 9] = [
    "munged",
    "slurmctld",
    "slurmd",
    "sbatch",
    "sinfo",
    "squeue",
    "scancel",
    "scontrol",
    "slurmstepd",
];

fn slurm_installed() -> bool {
    TOOLS.iter().all(|t| which(t).is_some())
}

/// Removes the `policy-rc.d` it created when dropped.
struct PolicyRcD(Option<PathBuf>);

impl Drop for PolicyRcD {
    fn drop(&mut self) {
        if let Some(p) = &self.0 {
            let _ = fs::remove_file(p);
        }
    }
}

/// Installs the Debian packages; returns the seconds it took.
fn apt_install() -> f64 {
    let t0 = Instant::now();
    // Keep the packages' scripts from starting the system's munged and Slurm
    // daemons (which this test would not own): Debian's invoke-rc.d asks
    // policy-rc.d, and exit 101 means "do not start".
    let policy = Path::new("/usr/sbin/policy-rc.d");
    let _policy = if policy.exists() {
        PolicyRcD(None)
    } else {
        fs::write(
            policy,
            "#!/bin/sh\n# written by railvti's tests/slurm.rs during apt-get install\nexit 101\n",
        )
        .expect("write /usr/sbin/policy-rc.d");
        fs::set_permissions(policy, fs::Permissions::from_mode(0o755)).unwrap();
        PolicyRcD(Some(policy.into()))
    };
    needs::apt_install(
        "Slurm and munge",
        &["slurmctld", "slurmd", "slurm-client", "munge"],
    );
    assert!(
        slurm_installed(),
        "apt-get installed the packages, but a tool is missing: {TOOLS:?}"
    );
    t0.elapsed().as_secs_f64()
}

/// Two distinct free loopback ports (both bound at once, then released).
fn free_ports() -> (u16, u16) {
    let bind = || TcpListener::bind("127.0.0.1:0").unwrap();
    let (a, b) = (bind(), bind());
    let port = |l: &TcpListener| l.local_addr().unwrap().port();
    (port(&a), port(&b))
}

fn short_hostname() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname NUL-terminates
    // a name that fits.
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    assert_eq!(rc, 0, "gethostname");
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let name = String::from_utf8_lossy(&buf[..end]).into_owned();
    name.split('.').next().unwrap().to_string()
}

use crate::common::run::utf8 as text;

/// Polls `f` every 50 ms until it gives a value. There is no deadline: each
/// `f` checks that what it waits on is alive (the daemons, a job in the queue)
/// and panics with their logs when it is not, so a wait ends on an event, never
/// on the clock.
fn wait_for<T>(mut f: impl FnMut() -> Option<T>) -> T {
    loop {
        if let Some(v) = f() {
            return v;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A single-node Slurm cluster: its folder, its config and its daemons.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    /// The node's CPUs as slurm.conf declares them.
    cpus: usize,
    /// (name, process), in start order.
    daemons: Vec<(&'static str, Child)>,
    /// Set when the test passed: then the folder is removed.
    passed: bool,
}

impl Cluster {
    fn start(dir: PathBuf) -> Cluster {
        let host = short_hostname();
        // This machine's hardware as slurmd sees it: `NodeName=... CPUs=2
        // Boards=1 SocketsPerBoard=1 CoresPerSocket=2 ThreadsPerCore=1
        // RealMemory=...`; declaring exactly it keeps the node from being
        // drained for a mismatch.
        let c = Command::new(which("slurmd").unwrap())
            .arg("-C")
            .output()
            .expect("slurmd -C");
        let hw = text(&c.stdout);
        let hw = hw
            .lines()
            .find(|l| l.starts_with("NodeName="))
            .unwrap_or_else(|| {
                panic!("slurmd -C printed no node line:\n{}", run::text(&c));
            });
        let fields: BTreeMap<&str, &str> = hw
            .split_whitespace()
            .filter_map(|f| f.split_once('='))
            .collect();
        let cpus: usize = fields["CPUs"].parse().unwrap();
        let hardware: Vec<String> = [
            "CPUs",
            "Boards",
            "SocketsPerBoard",
            "CoresPerSocket",
            "ThreadsPerCore",
            "RealMemory",
        ]
        .iter()
        .filter_map(|k| fields.get(k).map(|v| format!("{k}={v}")))
        .collect();

        let munge = dir.join("munge");
        let keys = dir.join("munge-key");
        for d in ["state", "spool", "log"] {
            fs::create_dir_all(dir.join(d)).unwrap();
        }
        fs::create_dir_all(&munge).unwrap();
        fs::create_dir_all(&keys).unwrap();
        fs::set_permissions(&dir, fs::Permissions::from_mode(0o755)).unwrap();
        fs::set_permissions(&munge, fs::Permissions::from_mode(0o755)).unwrap();
        fs::set_permissions(&keys, fs::Permissions::from_mode(0o700)).unwrap();
        let key = keys.join("munge.key");
        let mut random = vec![0u8; 1024];
        std::io::Read::read_exact(&mut fs::File::open("/dev/urandom").unwrap(), &mut random)
            .unwrap();
        fs::write(&key, &random).unwrap();
        fs::set_permissions(&key, fs::Permissions::from_mode(0o400)).unwrap();
        let socket = munge.join("munge.socket");

        let d = dir.display();
        let conf = dir.join("slurm.conf");
        let (ctld_port, slurmd_port) = free_ports();
        let config = format!(
            "# written by railvti's tests/slurm.rs: one node, this machine
ClusterName=railvti-test
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={socket}
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/log/slurmctld.log
SlurmdLogFile={d}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MailProg=/bin/true
KillWait=10
MinJobAge=3600
InactiveLimit=0
NodeName={host} NodeAddr=127.0.0.1 {hw} State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime={PARTITION_MAX_TIME} State=UP
",
            socket = socket.display(),
            hw = hardware.join(" "),
        );
        fs::write(&conf, config).unwrap();

        let mut cluster = Cluster {
            dir: dir.clone(),
            conf: conf.clone(),
            cpus,
            daemons: Vec::new(),
            passed: false,
        };
        let log = |name: &str| fs::File::create(dir.join("log").join(name)).unwrap();
        let spawn = |cluster: &mut Cluster, name: &'static str, cmd: &mut Command| {
            let child = cmd
                .env("SLURM_CONF", &conf)
                .stdin(Stdio::null())
                .stdout(log(&format!("{name}.out")))
                .stderr(log(&format!("{name}.err")))
                .spawn()
                .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
            cluster.daemons.push((name, child));
        };

        let t0 = Instant::now();
        spawn(
            &mut cluster,
            "munged",
            Command::new(which("munged").unwrap())
                .arg("--foreground")
                .arg("--force") // a key below /tmp: accept its folder's permissions
                .arg(format!("--key-file={}", key.display()))
                .arg(format!("--socket={}", socket.display()))
                .arg(format!("--pid-file={d}/munge/munged.pid"))
                .arg(format!("--log-file={d}/log/munged.log"))
                .arg(format!("--seed-file={d}/munge/munged.seed")),
        );
        wait_for(|| {
            cluster.check_alive();
            socket.exists().then_some(())
        });
        spawn(
            &mut cluster,
            "slurmctld",
            Command::new(which("slurmctld").unwrap())
                .args(["-D", "-i", "-f"])
                .arg(&conf),
        );
        wait_for(|| {
            cluster.check_alive();
            let o = cluster.slurm("scontrol").arg("ping").output().unwrap();
            text(&o.stdout).contains("is UP").then_some(())
        });
        spawn(
            &mut cluster,
            "slurmd",
            Command::new(which("slurmd").unwrap())
                .args(["-D", "-N", &host, "-f"])
                .arg(&conf),
        );
        wait_for(|| {
            cluster.check_alive();
            let o = cluster
                .slurm("sinfo")
                .args(["-h", "-N", "-o", "%T"])
                .output()
                .unwrap();
            (text(&o.stdout).trim() == "idle").then_some(())
        });
        say(&format!(
            "munged, slurmctld and slurmd up in {:.1} s; node {host}: {}",
            t0.elapsed().as_secs_f64(),
            hardware.join(" ")
        ));
        cluster
    }

    /// Panics (with the daemons' logs) if a daemon has exited.
    fn check_alive(&mut self) {
        let dead: Vec<String> = self
            .daemons
            .iter_mut()
            .filter_map(|(n, c)| c.try_wait().unwrap().map(|s| format!("{n} ({s})")))
            .collect();
        assert!(
            dead.is_empty(),
            "{} exited\n{}",
            dead.join(", "),
            self.logs()
        );
    }

    /// The tail of every log of the cluster, for a failure message.
    fn logs(&self) -> String {
        let mut s = String::new();
        let Ok(entries) = fs::read_dir(self.dir.join("log")) else {
            return s;
        };
        let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for p in paths {
            let t = fs::read_to_string(&p).unwrap_or_default();
            let lines: Vec<&str> = t.lines().collect();
            let tail = lines[lines.len().saturating_sub(15)..].join("\n");
            s += &format!("--- {}\n{tail}\n", p.display());
        }
        s
    }

    /// A Slurm command for this cluster: `SLURM_CONF` set, no `SLURM_*`,
    /// `SBATCH_*` or `RAILVTI_*` inherited (the test may itself run in a
    /// Slurm job, and the caller's settings would change the script's).
    fn slurm(&self, program: &str) -> Command {
        let mut c = Command::new(which(program).unwrap_or_else(|| program.into()));
        for (k, _) in std::env::vars_os() {
            let k = k.to_string_lossy();
            if k.starts_with("SLURM_") || k.starts_with("SBATCH_") || k.starts_with("RAILVTI_") {
                c.env_remove(&*k);
            }
        }
        c.env("SLURM_CONF", &self.conf).current_dir(&self.dir);
        c
    }

    /// `bash samples/slurm-sweep.sh ARGS` with RAILVTI = the built binary.
    fn submit(&self, env: &[(&str, &str)], args: &[&str]) -> Output {
        let mut c = self.slurm("bash");
        c.arg(Path::new(ROOT).join("samples/slurm-sweep.sh"))
            .args(args)
            .env("RAILVTI", BIN);
        for (k, v) in env {
            c.env(k, v);
        }
        c.output().expect("bash runs")
    }

    /// Job ids in the queue (pending or running).
    fn queue(&self) -> Vec<String> {
        let o = self
            .slurm("squeue")
            .args(["-h", "-o", "%i"])
            .output()
            .unwrap();
        assert!(o.status.success(), "squeue failed:\n{}", run::text(&o));
        text(&o.stdout)
            .split_whitespace()
            .map(str::to_string)
            .collect()
    }

    /// Waits until the queue is empty.
    fn wait_idle(&mut self) {
        wait_for(|| {
            self.check_alive();
            self.queue().is_empty().then_some(())
        });
    }

    /// `Key=Value` fields of `scontrol -o show job ID`, one map per job (an
    /// array gives one per task).
    fn jobs(&self, id: &str) -> Vec<BTreeMap<String, String>> {
        let o = self
            .slurm("scontrol")
            .args(["-o", "show", "job", id])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "scontrol show job {id}:\n{}",
            run::text(&o)
        );
        text(&o.stdout)
            .lines()
            .map(|l| {
                l.split_whitespace()
                    .filter_map(|f| f.split_once('='))
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect()
            })
            .collect()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Jobs first, while slurmd can still end them.
        let ids = self.queue_quietly();
        if !ids.is_empty() {
            let _ = self.slurm("scancel").args(&ids).output();
            let t0 = Instant::now();
            while !self.queue_quietly().is_empty() && t0.elapsed() < Duration::from_secs(20) {
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        // Then the daemons, last started first: SIGTERM, then SIGKILL.
        for (_, child) in self.daemons.iter_mut().rev() {
            // SAFETY: kill(2) on the pid of a child this test spawned and has
            // not yet waited for.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
            let t0 = Instant::now();
            while child.try_wait().ok().flatten().is_none()
                && t0.elapsed() < Duration::from_secs(10)
            {
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        kill_orphans();
        if self.passed {
            let _ = fs::remove_dir_all(&self.dir);
        } else {
            say(&format!(
                "failed; the cluster's folder is kept: {}\n{}",
                self.dir.display(),
                self.logs()
            ));
        }
    }
}

impl Cluster {
    fn queue_quietly(&self) -> Vec<String> {
        self.slurm("squeue")
            .args(["-h", "-o", "%i"])
            .output()
            .map(|o| {
                text(&o.stdout)
                    .split_whitespace()
                    .map(str::to_string)
                    .collect()
            })
            .unwrap_or_default()
    }
}

/// Kills and reaps the processes that were re-parented to this test (it is a
/// child subreaper): `slurmstepd` and job processes Slurm detached.
fn kill_orphans() {
    // SAFETY: plain libc calls on pids read from /proc.
    let me = unsafe { libc::getpid() };
    for _ in 0..3 {
        let mut found = false;
        for e in fs::read_dir("/proc").into_iter().flatten().flatten() {
            let Ok(pid) = e.file_name().to_string_lossy().parse::<libc::pid_t>() else {
                continue;
            };
            let Ok(stat) = fs::read_to_string(e.path().join("stat")) else {
                continue;
            };
            // pid (comm) state ppid ...: comm may hold spaces and parentheses
            let after = &stat[stat.rfind(')').map_or(0, |i| i + 1)..];
            let ppid: libc::pid_t = after
                .split_whitespace()
                .nth(1)
                .and_then(|p| p.parse().ok())
                .unwrap_or(0);
            if ppid == me {
                found = true;
                unsafe {
                    libc::kill(pid, libc::SIGKILL);
                    libc::waitpid(pid, std::ptr::null_mut(), 0);
                }
            }
        }
        if !found {
            break;
        }
    }
}

fn mtime(p: &Path) -> SystemTime {
    fs::metadata(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .modified()
        .unwrap()
}

fn read_manifest(p: &Path) -> Manifest {
    Manifest::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// "submitted array job A (...) and merge job M; ..." -> (A, M).
fn job_ids(o: &Output) -> (String, String) {
    let out = text(&o.stdout);
    let line = out
        .lines()
        .find(|l| l.starts_with("submitted array job "))
        .unwrap_or_else(|| panic!("no `submitted` line:\n{}", run::text(o)));
    let words: Vec<&str> = line.split_whitespace().collect();
    let array = words[3].to_string();
    let merge = words[words.iter().position(|w| *w == "merge").unwrap() + 2]
        .trim_end_matches(';')
        .to_string();
    assert!(
        array.parse::<u64>().is_ok() && merge.parse::<u64>().is_ok(),
        "{line}"
    );
    (array, merge)
}

/// Every run of the plan once, in plan order.
fn assert_each_run_once(m: &Manifest, planned: &Manifest, what: &str) {
    let got: Vec<(usize, &str)> = m.rows.iter().map(|r| (r.index, r.run.as_str())).collect();
    let want: Vec<(usize, &str)> = planned
        .rows
        .iter()
        .map(|r| (r.index, r.run.as_str()))
        .collect();
    assert_eq!(got, want, "{what}: the runs, each once");
}

fn state(cluster: &Cluster, id: &str) -> Vec<(String, String)> {
    cluster
        .jobs(id)
        .into_iter()
        .map(|j| (j["JobState"].clone(), j["ExitCode"].clone()))
        .collect()
}

#[test]
fn slurm_sweep_on_a_single_node_cluster() {
    if needs::skipped("slurm", "slurm_sweep_on_a_single_node_cluster") {
        return;
    }
    // A child subreaper that kills and reaps every orphan: in a process of
    // its own, away from the other tests' children.
    if !isolate::in_own_process("slurm::slurm_sweep_on_a_single_node_cluster") {
        return;
    }
    let t_start = Instant::now();
    assert!(
        needs::is_root(),
        "this test starts munged, slurmctld and slurmd, which needs root: run it as root, \
         or skip it by name (RAILVTI_SKIP=slurm)"
    );
    assert!(
        slurm_installed() || needs::which("apt-get").is_some(),
        "Slurm is not installed and there is no apt-get to install it: install {TOOLS:?}, \
         or skip this test by name (RAILVTI_SKIP=slurm)"
    );
    let install_s = if slurm_installed() {
        None
    } else {
        say("installing slurmctld, slurmd, slurm-client and munge with apt-get ...");
        Some(apt_install())
    };
    if let Some(s) = install_s {
        say(&format!("apt-get install took {s:.1} s"));
    }
    // SAFETY: prctl(PR_SET_CHILD_SUBREAPER) takes an integer flag.
    unsafe { libc::prctl(libc::PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) };
    let dir = run::temp_dir("slurm", "cluster");
    let mut cluster = Cluster::start(dir.clone());
    let cpus = cluster.cpus;
    let v = cluster.slurm("sinfo").arg("-V").output().unwrap();
    let version = text(&v.stdout).trim().to_string(); // "slurm-wlm 22.05.8"
    assert!(
        v.status.success() && !version.is_empty(),
        "sinfo -V:\n{}",
        run::text(&v)
    );
    let study = format!("{ROOT}/samples/studies/small.toml");

    // 1. Requests that do not fit stop before anything is submitted.
    let too_many = (cpus + 1).to_string();
    for (env, args, says) in [
        (
            vec![("RAILVTI_CPUS_PER_TASK", too_many.as_str())],
            vec![],
            "PartitionConfig",
        ),
        (
            vec![],
            vec!["--", "-c", too_many.as_str()],
            "PartitionConfig",
        ),
        (
            vec![("RAILVTI_TIME", "4:00:01")],
            vec![],
            "PartitionTimeLimit",
        ),
        (
            vec![("RAILVTI_MERGE_TIME", "1-0")],
            vec![],
            "PartitionTimeLimit",
        ),
        (vec![("RAILVTI_PARTITION", "nosuch")], vec![], "not found"),
        (
            vec![("RAILVTI_TIME", "two hours")],
            vec![],
            "not a Slurm time",
        ),
    ] {
        let out = dir.join("rejected");
        let mut a = vec![study.as_str(), out.to_str().unwrap(), "3"];
        a.extend(args.iter().copied());
        let o = cluster.submit(&env, &a);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{env:?} {args:?}:\n{}",
            run::text(&o)
        );
        assert!(
            run::stderr(&o).contains(says),
            "{env:?} {args:?}: no `{says}`:\n{}",
            run::text(&o)
        );
        assert!(
            cluster.queue().is_empty(),
            "{env:?}: something was submitted"
        );
    }

    // 2. The small study in 3 shards with the defaults.
    let t1 = Instant::now();
    let out1 = dir.join("small");
    let o = cluster.submit(&[], &[&study, out1.to_str().unwrap(), "3"]);
    assert!(o.status.success(), "submission failed:\n{}", run::text(&o));
    let task_cpus = cpus.min(4);
    if cpus < 4 {
        assert!(
            run::stderr(&o).contains(&format!(
                "note: {task_cpus} CPUs per task, not the default 4"
            )),
            "{}",
            run::text(&o)
        );
    }
    let (array, merge) = job_ids(&o);
    cluster.wait_idle();
    let tasks = cluster.jobs(&array);
    assert_eq!(tasks.len(), 3, "three array tasks: {tasks:?}");
    for t in &tasks {
        assert_eq!(
            (t["JobState"].as_str(), t["ExitCode"].as_str()),
            ("COMPLETED", "0:0"),
            "{t:?}\n{}",
            cluster.logs()
        );
        assert_eq!(t["NumCPUs"], task_cpus.to_string(), "{t:?}");
        assert_eq!(t["TimeLimit"], "02:00:00", "{t:?}");
        let shard: usize = t["ArrayTaskId"].parse().unwrap();
        let log =
            fs::read_to_string(out1.join(format!("railvti-sweep-{array}_{shard}.out"))).unwrap();
        assert!(
            log.contains(&format!("shard {shard}/3 has 2;"))
                && log.contains(&format!("on {task_cpus} thread(s)")),
            "task {shard} did not run its shard with -j {task_cpus}:\n{log}"
        );
    }
    assert_eq!(
        state(&cluster, &merge),
        vec![("COMPLETED".into(), "0:0".into())],
        "the merge job\n{}",
        cluster.logs()
    );
    let merged = read_manifest(&out1.join("manifest.csv"));
    let local_dir = dir.join("local");
    let l = Command::new(BIN)
        .args([
            "sweep",
            &study,
            "--out",
            local_dir.to_str().unwrap(),
            "-j",
            "2",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(l.status.success(), "local sweep:\n{}", run::text(&l));
    let local = read_manifest(&local_dir.join("manifest.csv"));
    assert_eq!(local.rows.len(), 6);
    assert_each_run_once(&merged, &local, "the merged manifest");
    assert_eq!(merged.parameters, local.parameters);
    for (m, l) in merged.rows.iter().zip(&local.rows) {
        assert_eq!(m.status, RunState::Ok, "{m:?}");
        assert!(out1.join(&m.file).is_file(), "{}: no log", m.file);
        assert_eq!((&m.file, &m.params), (&l.file, &l.params), "run {}", m.run);
        assert_eq!(
            m.peaks, l.peaks,
            "run {}: peaks on Slurm and locally",
            m.run
        );
        assert!(
            m.peak("max_rail_deflection_mm").is_some_and(|d| d > 0.0),
            "{m:?}"
        );
    }
    let phase1_s = t1.elapsed().as_secs_f64();
    say(&format!(
        "small study, 3 shards: submitted, run and merged in {phase1_s:.1} s"
    ));

    // 3. Kill a task mid-run, resubmit, resume. The same six runs with a time
    // step of 2.5e-6 s instead of 5e-5 s: about 3 s each.
    let t2 = Instant::now();
    let slow = dir.join("small-slow.toml");
    let base = fs::read_to_string(&study).unwrap();
    fs::write(&slow, format!("{base}\n[scenario.solver]\ndt_s = 2.5e-6\n")).unwrap();
    let slow = slow.to_str().unwrap().to_string();
    let out2 = dir.join("slow");
    let out2_s = out2.to_str().unwrap().to_string();
    // One CPU per task: two tasks at a time, each running its two runs one
    // after the other (not batched, so that one can be caught done and the
    // other mid-run); the partition's full time limit (it fits exactly).
    let env = [
        ("RAILVTI_CPUS_PER_TASK", "1"),
        ("RAILVTI_TIME", PARTITION_MAX_TIME),
        ("RAILVTI_BATCH", "off"),
    ];
    // The partition and another sbatch option passed through after `--`.
    let args = [
        slow.as_str(),
        out2_s.as_str(),
        "3",
        "--",
        "--partition=test",
        "--comment=railvti-slurm-test",
    ];
    let o = cluster.submit(&env, &args);
    assert!(o.status.success(), "submission failed:\n{}", run::text(&o));
    let (array, merge) = job_ids(&o);
    // Shard 1's runs, from the first study's shard manifest (same plan).
    let shard1: Vec<String> = read_manifest(&out1.join("manifest-shard-1-of-3.csv"))
        .rows
        .iter()
        .map(|r| r.file.clone())
        .collect();
    assert_eq!(shard1.len(), 2);
    let shard1_manifest = out2.join("manifest-shard-1-of-3.csv");
    let (done, running) = wait_for(|| {
        cluster.check_alive();
        let task_out = out2.join(format!("railvti-sweep-{array}_1.out"));
        assert!(
            !cluster.queue().is_empty(),
            "every job ended before task 1 could be caught mid-run; its output:\n{}",
            fs::read_to_string(&task_out).unwrap_or_default()
        );
        let m = Manifest::read(&shard1_manifest).ok()?;
        let ok: Vec<&str> = m
            .rows
            .iter()
            .filter(|r| r.status == RunState::Ok)
            .map(|r| r.file.as_str())
            .collect();
        let [done] = ok[..] else { return None };
        let running = shard1.iter().find(|f| *f != done)?;
        out2.join(format!("{running}.partial"))
            .exists()
            .then(|| (done.to_string(), running.clone()))
    });
    let task1 = format!("{array}_1");
    let c = cluster.slurm("scancel").arg(&task1).output().unwrap();
    assert!(c.status.success(), "scancel {task1}:\n{}", run::text(&c));
    say(&format!(
        "cancelled task {task1} after `{done}`, during `{running}`"
    ));
    cluster.wait_idle();
    let t1_state = state(&cluster, &task1);
    assert_eq!(t1_state[0].0, "CANCELLED", "task 1: {t1_state:?}");
    // Slurm's SIGTERM reached railvti, which stopped the run and wrote its manifest.
    let m1 = read_manifest(&shard1_manifest);
    let status =
        |m: &Manifest, file: &str| m.rows.iter().find(|r| r.file == file).map(|r| r.status);
    assert_eq!(status(&m1, &done), Some(RunState::Ok), "{m1:?}");
    assert_eq!(status(&m1, &running), Some(RunState::Interrupted), "{m1:?}");
    // The merge ran after the array (afterany) and reported the interrupted
    // run: exit 1, which Slurm calls FAILED.
    assert_eq!(
        state(&cluster, &merge),
        vec![("FAILED".into(), "1:0".into())],
        "the merge job"
    );
    let before = read_manifest(&out2.join("manifest.csv"));
    assert_each_run_once(&before, &local, "the merged manifest after the cancel");
    assert_eq!(
        before.counts(),
        (5, 0, 1, 0),
        "5 ok and 1 interrupted: {before:?}"
    );
    let finished: Vec<(String, Vec<String>, SystemTime)> = before
        .rows
        .iter()
        .filter(|r| r.status == RunState::Ok)
        .map(|r| (r.file.clone(), r.peaks.clone(), mtime(&out2.join(&r.file))))
        .collect();
    let resubmitted = SystemTime::now();
    assert!(finished.iter().any(|(f, ..)| *f == done));

    // The same command again.
    let o = cluster.submit(&env, &args);
    assert!(
        o.status.success(),
        "resubmission failed:\n{}",
        run::text(&o)
    );
    let (array, merge) = job_ids(&o);
    cluster.wait_idle();
    for job in cluster.jobs(&array).iter().chain(&cluster.jobs(&merge)) {
        let get = |k: &str| job.get(k).map_or("", String::as_str);
        assert_eq!(
            (get("Partition"), get("Comment"), get("TimeLimit")),
            (
                "test",
                "railvti-slurm-test",
                if get("JobName") == "railvti-merge" {
                    "00:10:00"
                } else {
                    "04:00:00"
                }
            ),
            "the options did not reach the job: {job:?}"
        );
    }
    for (s, e) in state(&cluster, &array)
        .into_iter()
        .chain(state(&cluster, &merge))
    {
        assert_eq!(
            (s.as_str(), e.as_str()),
            ("COMPLETED", "0:0"),
            "{}",
            cluster.logs()
        );
    }
    for shard in 0..3 {
        let log =
            fs::read_to_string(out2.join(format!("railvti-sweep-{array}_{shard}.out"))).unwrap();
        let expect = if shard == 1 {
            "(1 already complete, 1 run now)"
        } else {
            "(2 already complete, 0 run now)"
        };
        assert!(
            log.contains(expect),
            "task {shard} of the resubmission: no `{expect}`:\n{log}"
        );
    }
    let after = read_manifest(&out2.join("manifest.csv"));
    assert_each_run_once(&after, &local, "the merged manifest after resuming");
    assert!(
        after.rows.iter().all(|r| r.status == RunState::Ok),
        "{after:?}"
    );
    for (file, peaks, t) in &finished {
        let row = after.rows.iter().find(|r| r.file == *file).unwrap();
        assert_eq!(mtime(&out2.join(file)), *t, "{file}: its log was rewritten");
        assert_eq!(&row.peaks, peaks, "{file}: other peaks after resuming");
    }
    // The interrupted run was redone: a complete log written after the resubmission.
    assert!(!out2.join(format!("{running}.partial")).exists());
    assert!(
        mtime(&out2.join(&running)) > resubmitted,
        "{running} was not redone"
    );
    let phase2_s = t2.elapsed().as_secs_f64();
    say(&format!("kill, resubmit and resume: {phase2_s:.1} s"));

    // 4. A sampling study as an array of 2: the merged manifest is a local sweep's.
    let t3 = Instant::now();
    let sampling = format!("{ROOT}/samples/studies/sampling-small.toml");
    let out3 = dir.join("sampling");
    let o = cluster.submit(&[], &[&sampling, out3.to_str().unwrap(), "2"]);
    assert!(o.status.success(), "submission failed:\n{}", run::text(&o));
    let (array, merge) = job_ids(&o);
    cluster.wait_idle();
    for (s, e) in state(&cluster, &array)
        .into_iter()
        .chain(state(&cluster, &merge))
    {
        assert_eq!(
            (s.as_str(), e.as_str()),
            ("COMPLETED", "0:0"),
            "{}",
            cluster.logs()
        );
    }
    let merged = read_manifest(&out3.join("manifest.csv"));
    let local_dir = dir.join("sampling-local");
    let l = Command::new(BIN)
        .args([
            "sweep",
            &sampling,
            "--out",
            local_dir.to_str().unwrap(),
            "-j",
            "2",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(l.status.success(), "local sweep:\n{}", run::text(&l));
    let local = read_manifest(&local_dir.join("manifest.csv"));
    assert_eq!(local.rows.len(), 8);
    assert_each_run_once(&merged, &local, "the sampling study's merged manifest");
    assert_eq!(merged.parameters, local.parameters);
    for (m, l) in merged.rows.iter().zip(&local.rows) {
        assert_eq!(
            (m.status, &m.params, &m.peaks),
            (RunState::Ok, &l.params, &l.peaks),
            "run {}: values, seeds and peaks on Slurm and locally",
            m.run
        );
    }
    let phase3_s = t3.elapsed().as_secs_f64();
    say(&format!(
        "sampling study, 2 shards: submitted, run and merged in {phase3_s:.1} s"
    ));

    cluster.passed = true;
    drop(cluster);
    say(&format!(
        "passed on {version}, 1 node of {cpus} CPUs, in {:.1} s{}",
        t_start.elapsed().as_secs_f64(),
        install_s.map_or(String::new(), |s| format!(
            " (apt-get install {s:.1} s of it)"
        ))
    ));
}
