fn main() {
    println!("dynadog: under construction");
}
