//! `spatula-bridge`: the planner's messages on Zenoh (see the library's docs and README.md).

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(spatula_bridge_zenoh::main_with_args(std::env::args_os()))
}
