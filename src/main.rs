//! The `wsmap` binary: parse flags, call the library, own the exit codes (0 ok, 2 failure).

use clap::Parser;
use std::process::ExitCode;
use wsmap::cli::{Cli, Command};

fn main() -> ExitCode {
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
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("wsmap: {}", first.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    wsmap::io::staging::install_signal_cleanup();
    if let Err(e) = wsmap::threads::configure() {
        eprintln!("wsmap: error: {e}");
        return ExitCode::from(2);
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wsmap: error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> wsmap::Result<()> {
    match cli.command {
        None => wsmap::map::run(&cli.map),
        Some(Command::Map(a)) => wsmap::map::run(&a),
        Some(Command::Eval(a)) => wsmap::eval::run(&a),
        Some(Command::Sweep(a)) => wsmap::sweep::run(&a),
        Some(Command::Merge(a)) => wsmap::sweep::merge(&a),
        Some(Command::Traj(a)) => wsmap::traj::run(&a),
        Some(Command::Paper(a)) => wsmap::paper::run(&a),
        Some(Command::Devices { json }) => wsmap::bench::devices(json),
        Some(Command::Bench(a)) => wsmap::bench::run(&a),
        Some(Command::Config) => {
            print!("{}", wsmap::model::config::default_toml());
            Ok(())
        }
    }
}
