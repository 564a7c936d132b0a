//! `spatula-monitor`: the fleet's live page (see the library's `monitor` module and README.md).

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(spatula_bridge_zenoh::monitor::main_with_args(
        std::env::args_os(),
    ))
}
