//! Immersed-boundary physics checks (the `ibsweep verify --suite ib` checks) and the
//! refusal of bad scene input before a run.

use ibsweep::scene::{build, scene};
use ibsweep::verify::ib;

#[test]
fn three_gap_poiseuille_converges_at_first_order() {
    let c = ib::three_gap_poiseuille();
    assert!(c.pass(), "{c}");
}

#[test]
fn rigid_filament_rotates_with_a_jeffery_aspect_ratio() {
    let c = ib::jeffery_rigid_filament(&[32]);
    assert!(c.pass(), "{c}");
}

#[test]
fn tethered_filament_aligns_with_the_flow_by_t_0_6() {
    let c = ib::tethered_aligns();
    assert!(c.pass(), "{c}");
}

fn refused(name: &str, sets: &[&str]) -> ibsweep::error::ConfigError {
    let mut p = scene(name).unwrap().defaults;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match p.apply_text(&sets) {
        Err(e) => e,
        Ok(()) => match build(name, &p) {
            Err(e) => e,
            Ok(_) => panic!("{name} {sets:?} was accepted"),
        },
    }
}

#[test]
fn bad_scene_input_is_refused_naming_the_field() {
    let e = refused("membrane", &["Kbb=1"]);
    assert_eq!(e.field, "Kbb");
    let e = refused("membrane", &["Kb=soft"]);
    assert_eq!(e.field, "Kb");
    let e = refused("membrane", &["Ks=-5"]);
    assert!(e.field.ends_with("Ks"), "{e}");
    let e = refused("membrane", &["Hy=1.5"]);
    assert!(e.field.starts_with("membrane"), "{e}");
    let e = refused("tethered_filament", &["nx=32", "ny=8"]);
    assert!(e.field.ends_with("ds"), "Δs far from the grid spacing: {e}");
    let e = refused("free_filament_shear", &["nx=512", "ny=16"]);
    assert_eq!(
        e.field, "nx",
        "a grid whose cells do not fit the kernel: {e}"
    );
    let e = refused("two_filaments_shear", &["D=0.1"]);
    assert_eq!(e.field, "D", "{e}");
    let e = refused("tethered_filament", &["scheme=semi_magic"]);
    assert_eq!(e.field, "scheme", "{e}");
}
