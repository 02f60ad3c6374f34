//! `cognav serve`: ACT-R 7's remote interface, so ACT-R's own clients (the
//! tutorial's `actr.py` and the other languages' examples) run their
//! experiments on cognav. The protocol and the commands live in the
//! `actr-remote` crate; this only parses arguments, writes the discovery
//! files and serves until stopped.

use std::net::Ipv4Addr;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Args;

#[derive(Args)]
pub struct ServeArgs {
    /// The first port tried (the next free one is used when it is taken).
    #[arg(long, default_value_t = 2650)]
    port: u16,
    /// The IPv4 address to listen on. Anything but a loopback address lets
    /// other machines drive the engine.
    #[arg(long, default_value_t = Ipv4Addr::LOCALHOST)]
    host: Ipv4Addr,
    /// Where model file names without a directory are looked for (the
    /// reference resolves them against its working directory).
    #[arg(long, value_name = "DIR", default_value = ".")]
    model_dir: PathBuf,
    /// Where `act-r-address.txt` and `act-r-port-num.txt` are written
    /// (clients read them from the home directory).
    #[arg(long, value_name = "DIR")]
    discovery_dir: Option<PathBuf>,
    /// No log of connections and faults, no echo of unmonitored output.
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(args: ServeArgs) -> anyhow::Result<ExitCode> {
    if !args.host.is_loopback() {
        eprintln!(
            "cognav serve: warning: listening on {}, not on loopback: every machine that can \
             reach this address can load and run models here",
            args.host
        );
    }
    let options = actr_remote::ServerOptions {
        host: args.host,
        port: args.port,
        next_free_port: true,
        model_dir: args.model_dir,
        log: !args.quiet,
        ..actr_remote::ServerOptions::default()
    };
    let server = actr_remote::Server::bind(&options).map_err(crate::exit::bad_input)?;
    let addr = server.local_addr();
    let dir = match args.discovery_dir {
        Some(d) => d,
        None => std::env::var_os("HOME").map(PathBuf::from).context(
            "HOME is not set: name the folder for the discovery files with --discovery-dir",
        )?,
    };
    let files = actr_remote::DiscoveryFiles::write(&dir, addr)?;
    eprintln!(
        "Server started on port {} (address {})",
        addr.port(),
        addr.ip()
    );
    // Ctrl-C and kill remove the discovery files before the process ends:
    // a client must not find a server that is gone.
    let mut signals = signal_hook::iterator::Signals::new([
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ])
    .context("cannot install the signal handler")?;
    std::thread::spawn(move || {
        if signals.forever().next().is_some() {
            drop(files);
            std::process::exit(0);
        }
    });
    server.serve()?;
    Ok(ExitCode::SUCCESS)
}
