//! `spatula-bridge`: the planner's messages on Zenoh (see the library's docs and README.md).

fn main() -> std::process::ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    std::process::ExitCode::from(spatula_bridge_zenoh::main_with_args(&argv))
}
