//! Prints one problem of the scaling family: `cargo run --example scaling -- 8 > s8.spl`,
//! then `spatula plan s8.spl`.

#[path = "support/scaling_family.rs"]
mod scaling_family;

fn main() {
    let n = std::env::args()
        .nth(1)
        .and_then(|a| a.parse::<usize>().ok())
        .unwrap_or(8);
    print!("{}", scaling_family::problem(n));
}
