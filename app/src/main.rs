//! bladesim app (the eframe shell comes with the app issue).

fn main() {
    println!("bladesim app: sim-core {}", env!("CARGO_PKG_VERSION"));
}
