//! The `wsmap` binary: parse flags, call the library, own the exit codes (0 ok, 2 failure).

use clap::Parser;
use std::process::ExitCode;
use wsmap::cli::{Cli, Command};

/// glibc's allocator hands blocks over 128 KiB (rising with use) to fresh `mmap`s and returns
/// freed memory to the system at once, so a sweep, which builds and drops a table of every
/// task point per L_s, spends a third of its time in page faults. Keep blocks up to 32 MiB in
/// the heap and freed memory for reuse (the process is short-lived; the map streams anyway).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn keep_freed_memory() {
    // SAFETY: mallopt only sets allocator parameters; called before any other thread starts.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TOP_PAD, 256 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn keep_freed_memory() {}

fn main() -> ExitCode {
    keep_freed_memory();
    // Mesa's Vulkan drivers print "XDG_RUNTIME_DIR is invalid" when it is unset; point it at
    // the temporary folder before any thread starts.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    // Usage errors print one line (clap's first line, without the usage block) and exit 2.
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind::*;
            if matches!(
                e.kind(),
                DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            eprintln!("wsmap: {}", controls_escaped(&one_line(&e)));
            return ExitCode::from(2);
        }
    };
    wsmap::io::staging::install_signal_cleanup();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of our stdout stopped reading (`| head`): nothing left to do or to say.
        Err(wsmap::Error::StdoutClosed) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wsmap: error: {}", controls_escaped(&e.to_string()));
            ExitCode::from(2)
        }
    }
}

/// clap's message in one line: the error and its details (the missing arguments, the valid
/// values) without the usage block; a negative number taken for a flag gets the `=` hint.
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut parts: Vec<String> = Vec::new();
    let mut negative = None;
    for l in text.lines().map(str::trim) {
        if l.is_empty() {
            continue;
        }
        if l.starts_with("Usage:") || l.starts_with("For more information") {
            break;
        }
        if let Some(tip) = l.strip_prefix("tip: to pass '") {
            negative = tip.split('\'').next().map(str::to_string);
            continue;
        }
        parts.push(l.trim_start_matches("error: ").to_string());
    }
    let mut line = parts.join(" ");
    // "unexpected argument '-1' found": a negative number taken for a flag, tip or not.
    if negative.is_none() {
        negative = line
            .strip_prefix("unexpected argument '")
            .and_then(|r| r.split('\'').next())
            .filter(|v| v.parse::<f64>().is_ok())
            .map(str::to_string);
    }
    if let Some(v) = negative.filter(|v| v.starts_with('-')) {
        // The flag the value was meant for: the argument before it.
        let args: Vec<String> = std::env::args().collect();
        let flag = args
            .iter()
            .position(|a| *a == v)
            .and_then(|i| i.checked_sub(1))
            .map(|i| args[i].clone())
            .filter(|f| f.starts_with("--"))
            .unwrap_or_else(|| "--fmin".into());
        line.push_str(&format!(
            " (a negative value for {flag}? write it with `=`: {flag}={v})"
        ));
    }
    line
}

/// The error as one line, whatever it quotes: a newline or other control character in a path
/// or a value is shown escaped (`\n`), never as a second line.
fn controls_escaped(text: &str) -> String {
    text.chars()
        .flat_map(|c| match c {
            '\n' => "\\n".chars().collect::<Vec<_>>(),
            '\r' => "\\r".chars().collect(),
            '\t' => "\\t".chars().collect(),
            c if c.is_control() => format!("\\u{{{:x}}}", c as u32).chars().collect(),
            c => vec![c],
        })
        .collect()
}

fn run(cli: Cli) -> wsmap::Result<()> {
    // The environment, checked before any work: WGPU_BACKEND names, the thread count.
    wsmap::backend::gpu::context::check_backend_env()?;
    wsmap::threads::configure()?;
    match cli.command {
        None => wsmap::map::run(&cli.map.plan()?),
        Some(Command::Map(a)) => wsmap::map::run(&a.plan()?),
        Some(Command::Eval(a)) => wsmap::eval::run(&a.plan()?),
        Some(Command::Sweep(a)) => wsmap::sweep::run(&a.plan()?),
        Some(Command::Merge(a)) => wsmap::sweep::merge(&a.plan()),
        Some(Command::Traj(a)) => wsmap::traj::run(&a.plan()?),
        Some(Command::Paper(a)) => wsmap::paper::run(&a.plan()?),
        Some(Command::Devices { json }) => wsmap::bench::devices(json),
        Some(Command::Bench(a)) => wsmap::bench::run(&a.plan()?),
        Some(Command::Config) => {
            wsmap::ui::stdout(wsmap::model::config::default_toml().trim_end_matches('\n'))
        }
    }
}
