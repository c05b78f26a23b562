use clap::Parser;

fn main() {
    let cli = dcone::commands::cli::Cli::parse();
    if let Err(e) = dcone::commands::run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

// NOTE: the evaluation loops allocate large scratch vectors on every call;
// mimalloc keeps freed pages for reuse where the system allocator returns
// them to the kernel and faults them in again each time.
// (`--features system-alloc` leaves it out, for heap profilers such as heaptrack)
#[cfg(not(feature = "system-alloc"))]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
