//! Same seed, same output, byte for byte, whatever the thread count.

use dynadog::output::exr::write_exr;
use dynadog::render::{RenderOptions, render};
use dynadog::scene::{LoadOptions, load_file};
use std::path::Path;

#[test]
fn image_is_identical_for_any_thread_count() {
    let scene = load_file(Path::new("tests/data/furnace.xml"), &LoadOptions::default()).expect("load");
    let opts = |threads| RenderOptions { spp: Some(8), seed: Some(3), threads: Some(threads), ..Default::default() };
    let a = render(&scene, &opts(1)).unwrap();
    let b = render(&scene, &opts(2)).unwrap();
    let c = render(&scene, &opts(5)).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    let d = render(&scene, &RenderOptions { seed: Some(4), ..opts(2) }).unwrap();
    assert_ne!(a, d, "a different seed must give a different image");

    let dir = std::env::temp_dir().join(format!("dynadog-det-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_exr(&a, &dir.join("a.exr")).unwrap();
    write_exr(&c, &dir.join("c.exr")).unwrap();
    assert_eq!(std::fs::read(dir.join("a.exr")).unwrap(), std::fs::read(dir.join("c.exr")).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}
