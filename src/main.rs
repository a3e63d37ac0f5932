fn main() {
    println!("ibsweep");
}
