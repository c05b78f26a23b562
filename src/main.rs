use clap::Parser;

fn main() {
    let cli = dcone::commands::cli::Cli::parse();
    if let Err(e) = dcone::commands::run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
